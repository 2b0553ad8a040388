/**
 * Property-based fuzzing (fast-check) of random meshes with random degenerate triangles mixed in (repeated
 * vertices, exactly collinear vertices, duplicates), against the float64 reference. Vertices sit on an integer
 * grid times a power-of-two scale, so "collinear" and "duplicate" are exact in f32. Rays have random origins
 * and directions, with zero and -0 components mixed in. Each property runs on every strategy and both tests.
 */
import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { anyHit, buildBVH, closestHit, traceClosestBatch } from '../../src/core/index';
import { F64_TOLERANCE, countPiercedNodes, judgeAnyHit, judgeClosestHit, type RefRay } from '../../src/core/testing';
import type { Mesh } from '../../src/core/types';
import { CONFIGS, fmtRay, newHit } from './harness';

const coord = fc.integer({ min: -16, max: 16 });
const point = fc.tuple(coord, coord, coord);
type Tri = [[number, number, number], [number, number, number], [number, number, number]];

/** A triangle: random (most), repeated vertex, exactly collinear (c = 2b - a), or a copy of an earlier one. */
const triangleKind = fc.constantFrom('random', 'random', 'random', 'random', 'repeated', 'collinear', 'duplicate');
const meshArb = fc
  .record({
    tris: fc.array(fc.tuple(triangleKind, point, point, point), { minLength: 1, maxLength: 40 }),
    scaleExp: fc.integer({ min: -60, max: 60 }),
    indexed: fc.boolean(),
  })
  .map(({ tris, scaleExp, indexed }) => {
    const out: Tri[] = [];
    for (const [kind, a, b, c] of tris) {
      if (kind === 'repeated') out.push([a, a, b]);
      else if (kind === 'collinear') out.push([a, b, [2 * b[0] - a[0], 2 * b[1] - a[1], 2 * b[2] - a[2]]]);
      else if (kind === 'duplicate' && out.length > 0) out.push(out[(a[0] + 16) % out.length]);
      else out.push([a, b, c]);
    }
    const s = 2 ** scaleExp;
    const flat = out.flatMap((t) => t.flatMap((p) => p.map((x) => x * s)));
    const mesh: Mesh = indexed
      ? {
          positions: Float32Array.from(flat),
          indices: Uint32Array.from(
            flat
              .map((_, i) => i)
              .filter((i) => i % 3 === 0)
              .map((i) => i / 3),
          ),
        }
      : { positions: Float32Array.from(flat), indices: null };
    return { mesh, s };
  });

/**
 * A direction component: often exactly 0 or -0, else a grid value, else any double in [-1, 1], subnormals included
 * (this fuzz found the "subnormal direction" and "tiny direction 1e-307" cases of bad-input.test.ts). The node-visit
 * bound below grows the oracle's boxes by the core's documented padding, which such rays would otherwise reach past.
 *
 * `tiny`: false flushes components below 1e-100 to 0, for Moller-Trumbore only. Its det = e1 . (d x e2) scales as
 * |d| |e|^2, and the fuzz meshes' edges reach 2^-62: with |d| below about 1e-270 det is subnormal, has lost bits,
 * and t = (e2 . q) / det is off by more than any bound a judge can grant (t = 3.9e288 on a ray of 1.9e-297, the
 * fuzz's counterexample). That is the test's arithmetic, not a bug to fix: the watertight test (the default) has no
 * such product and takes every direction; the overflow of 1 / det itself is fixed (bad-input.test.ts).
 */
const dirComp = (tiny: boolean) =>
  fc.oneof(
    fc.constant(0),
    fc.constant(-0),
    fc.integer({ min: -8, max: 8 }),
    fc.double({ min: -1, max: 1, noNaN: true }).map((x) => (tiny || Math.abs(x) >= 1e-100 ? x : 0)),
  );
const rayArb = (tiny: boolean) =>
  fc.record({
    o: fc.tuple(
      fc.double({ min: -20, max: 20, noNaN: true }),
      fc.double({ min: -20, max: 20, noNaN: true }),
      fc.double({ min: -20, max: 20, noNaN: true }),
    ),
    // Aim at a random grid point so that rays often pass through vertices and edges.
    target: fc.option(point, { freq: 2 }),
    d: fc.tuple(dirComp(tiny), dirComp(tiny), dirComp(tiny)),
  });

function rayFor(
  r: { o: [number, number, number]; target: [number, number, number] | null; d: [number, number, number] },
  s: number,
): RefRay {
  const [ox, oy, oz] = r.o.map((x) => x * s);
  const [dx, dy, dz] = r.target
    ? [r.target[0] * s - ox, r.target[1] * s - oy, r.target[2] * s - oz]
    : r.d.map((x) => x * s);
  return { ox, oy, oz, dx, dy, dz, tMin: 0, tMax: Infinity };
}

/** Largest vertex coordinate magnitude: the scene scale of the core's box padding (the root box's, the same). */
function scaleOf(mesh: Mesh): number {
  let m = 0;
  for (const x of mesh.positions) m = Math.max(m, Math.abs(x));
  return m;
}

describe('fuzz', () => {
  for (const cfg of CONFIGS) {
    it(`fuzz/random meshes with degenerate triangles vs float64 reference/${cfg.name}`, () => {
      fc.assert(
        fc.property(
          meshArb,
          fc.array(rayArb(cfg.triangle === 'watertight'), { minLength: 1, maxLength: 12 }),
          fc.integer({ min: 1, max: 6 }),
          ({ mesh, s }, rs, leaf) => {
            const bvh = buildBVH(mesh, { strategy: cfg.strategy, maxLeafSize: leaf });
            const hit = newHit();
            const rays = rs.map((r) => rayFor(r, s));
            const flat = new Float64Array(rays.length * 6);
            for (let i = 0; i < rays.length; i++) {
              const r = rays[i];
              const counters = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
              const ok = closestHit(bvh, mesh, r, hit, { triangle: cfg.triangle, counters });
              const why = judgeClosestHit(mesh, r, { hit: ok, t: hit.t, prim: hit.prim }, F64_TOLERANCE);
              expect(why, fmtRay(r)).toBeNull();
              expect(judgeAnyHit(mesh, r, anyHit(bvh, mesh, r, cfg), F64_TOLERANCE), fmtRay(r)).toBeNull();
              const pad = (Math.max(Math.abs(r.ox), Math.abs(r.oy), Math.abs(r.oz)) + scaleOf(mesh)) * 2 ** -40;
              expect(counters.nodesVisited).toBeLessThanOrEqual(
                countPiercedNodes(bvh.f32, bvh.nodeCount, r, 2 ** -20, pad),
              );
              flat.set([r.ox, r.oy, r.oz, r.dx, r.dy, r.dz], i * 6);
            }
            // The batch API on the same f64 rays agrees with closestHit, t bit for bit.
            const outT = new Float64Array(rays.length);
            const outPrim = new Int32Array(rays.length);
            traceClosestBatch(bvh, mesh, flat, outT, outPrim, cfg);
            for (let i = 0; i < rays.length; i++) {
              const f = flat.subarray(i * 6, i * 6 + 6);
              const ok = closestHit(
                bvh,
                mesh,
                { ox: f[0], oy: f[1], oz: f[2], dx: f[3], dy: f[4], dz: f[5], tMin: 0, tMax: Infinity },
                hit,
                cfg,
              );
              expect(outPrim[i]).toBe(ok ? hit.prim : -1);
              expect(outT[i]).toBe(ok ? hit.t : Infinity);
            }
          },
        ),
        { numRuns: 150, seed: 0x5eed + cfg.name.length },
      );
    });
  }
});
