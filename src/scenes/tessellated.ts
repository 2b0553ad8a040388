/**
 * Scale scenes: three.js parametric geometries (a torus knot, the Utah teapot) tessellated to a chosen
 * triangle count, so build time and SAH cost can be watched as the mesh grows from 1k to 2M triangles.
 * This module is the segment planning, pure arithmetic used by the registry and the URL parser on the page;
 * ./tessellated-mesh.ts builds the geometry with three.js (in the worker).
 */
export type TessellatedShape = 'torus-knot' | 'teapot';

export const TESSELLATED_SHAPES: readonly TessellatedShape[] = ['torus-knot', 'teapot'];

/** Allowed triangle counts for the scale scenes (requests outside are clamped, with a message). */
export const MIN_TESSELLATED_TRIANGLES = 1_000;
export const MAX_TESSELLATED_TRIANGLES = 2_000_000;

export interface TorusKnotPlan {
  tubularSegments: number;
  radialSegments: number;
  triangles: number;
}

/**
 * TorusKnotGeometry makes 2 * tubular * radial triangles. Radial segments grow as the cube root of the target
 * (round cross-sections at every size); among nearby radial counts we prefer one that divides target / 2
 * exactly, so round targets (1k, 10k, 1M) give exactly that many triangles.
 */
export function planTorusKnot(target: number): TorusKnotPlan {
  const half = Math.max(1, Math.round(target / 2));
  const r0 = Math.max(3, Math.round(Math.cbrt(target)));
  let radial = r0;
  for (let d = 0; d <= r0 / 2; d++) {
    if (half % (r0 - d) === 0) {
      radial = r0 - d;
      break;
    }
    if (half % (r0 + d) === 0) {
      radial = r0 + d;
      break;
    }
  }
  const tubular = Math.max(3, Math.round(half / radial));
  return { tubularSegments: tubular, radialSegments: radial, triangles: 2 * tubular * radial };
}

/** TeapotGeometry (bottom, lid and body, 32 patches) makes 64 s^2 - 8 s triangles for s segments per patch edge. */
export function teapotTriangles(segments: number): number {
  return 64 * segments * segments - 8 * segments;
}

/** The segment count whose teapot triangle count is nearest to `target` (at least 2, three's minimum). */
export function planTeapot(target: number): { segments: number; triangles: number } {
  // Solve 64 s^2 - 8 s = target for s, then check the two neighbouring integers.
  const s = (8 + Math.sqrt(64 + 256 * target)) / 128;
  const lo = Math.max(2, Math.floor(s));
  const best = Math.abs(teapotTriangles(lo + 1) - target) < Math.abs(teapotTriangles(lo) - target) ? lo + 1 : lo;
  return { segments: best, triangles: teapotTriangles(best) };
}

/** The exact triangle count the generator will produce for a requested count. */
export function tessellatedTriangles(shape: TessellatedShape, target: number): number {
  return shape === 'torus-knot' ? planTorusKnot(target).triangles : planTeapot(target).triangles;
}
