/**
 * Shared machinery of the hard-case suite: the builder x triangle-test matrix every case runs on, and
 * helpers that run the core on a ray set and collect the float64 reference's objections by name.
 */
import { anyHit, buildBVH, closestHit, computeMetrics, type Hit, type QueryOptions } from '../../src/core/index';
import { judgeAnyHit, judgeClosestHit, type RefRay, type Tolerance, F32_TOLERANCE } from '../../src/core/testing';
import type { BuildOptions, BVH, Mesh, Strategy, TriangleTest } from '../../src/core/types';

export const STRATEGIES: Strategy[] = ['median', 'sah-sweep', 'sah-binned', 'lbvh'];
export const TRIANGLE_TESTS: TriangleTest[] = ['watertight', 'moller'];

export interface Config {
  strategy: Strategy;
  triangle: TriangleTest;
  /** "strategy/triangle", the tail of every case name. */
  name: string;
}

export const CONFIGS: Config[] = STRATEGIES.flatMap((strategy) =>
  TRIANGLE_TESTS.map((triangle) => ({ strategy, triangle, name: `${strategy}/${triangle}` })),
);

/** One tree per (mesh, strategy, leaf size), built once and shared by the triangle tests. */
const treeCache = new WeakMap<Mesh, Map<string, BVH>>();
export function treeFor(mesh: Mesh, strategy: Strategy, extra: BuildOptions = {}): BVH {
  let m = treeCache.get(mesh);
  if (!m) treeCache.set(mesh, (m = new Map()));
  const key = `${strategy}:${JSON.stringify(extra)}`;
  let bvh = m.get(key);
  if (!bvh) m.set(key, (bvh = buildBVH(mesh, { strategy, ...extra })));
  return bvh;
}

export const newHit = (): Hit => ({ t: Infinity, prim: -1, u: 0, v: 0 });

/** Run closestHit on each ray; return the judge's objections as "ray i: ..." lines (empty = all correct). */
export function closestHitFailures(
  mesh: Mesh,
  bvh: BVH,
  rays: readonly RefRay[],
  triangle: TriangleTest,
  tol: Tolerance = F32_TOLERANCE,
  max = 5,
): string[] {
  const failures: string[] = [];
  const hit = newHit();
  const opts: QueryOptions = { triangle };
  for (let i = 0; i < rays.length && failures.length < max; i++) {
    const r = rays[i];
    const ok = closestHit(bvh, mesh, r, hit, opts);
    const why = judgeClosestHit(mesh, r, { hit: ok, t: hit.t, prim: hit.prim }, tol);
    if (why) failures.push(`ray ${i} (${fmtRay(r)}): ${why}`);
    if (ok !== hit.prim >= 0) failures.push(`ray ${i}: closestHit returned ${ok} but hit.prim = ${hit.prim}`);
  }
  return failures;
}

/** Run anyHit on each ray; return the judge's objections. */
export function anyHitFailures(
  mesh: Mesh,
  bvh: BVH,
  rays: readonly RefRay[],
  triangle: TriangleTest,
  tol: Tolerance = F32_TOLERANCE,
  max = 5,
): string[] {
  const failures: string[] = [];
  for (let i = 0; i < rays.length && failures.length < max; i++) {
    const why = judgeAnyHit(mesh, rays[i], anyHit(bvh, mesh, rays[i], { triangle }), tol);
    if (why) failures.push(`ray ${i} (${fmtRay(rays[i])}): anyHit: ${why}`);
  }
  return failures;
}

export function fmtRay(r: RefRay): string {
  return `o=(${r.ox}, ${r.oy}, ${r.oz}) d=(${r.dx}, ${r.dy}, ${r.dz}) t=[${r.tMin}, ${r.tMax}]`;
}

export const ray = (
  ox: number,
  oy: number,
  oz: number,
  dx: number,
  dy: number,
  dz: number,
  tMin = 0,
  tMax = Infinity,
): RefRay => ({ ox, oy, oz, dx, dy, dz, tMin, tMax });

export { computeMetrics };
