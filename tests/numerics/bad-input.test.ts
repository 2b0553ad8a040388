/**
 * Hard cases: bad input. NaN and infinite coordinates and out-of-range indices must give a clear MeshError
 * naming the first bad vertex or index (from validateMesh / buildBVH, never from deep inside a builder);
 * NaN, infinite or zero ray directions and NaN or inverted t intervals are a defined miss. Never a hang:
 * every query here returns within the suite's timeout.
 */
import { describe, expect, it } from 'vitest';
import { MeshError, anyHit, buildBVH, closestHit, traceClosestBatch, validateMesh } from '../../src/core/index';
import { F64_TOLERANCE, judgeClosestHit, meshFrom, referenceOutcome } from '../../src/core/testing';
import type { Mesh } from '../../src/core/types';
import { CONFIGS, STRATEGIES, newHit, ray, treeFor } from './harness';

const good = [0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1];

function expectMeshError(mesh: Mesh, kind: string, index: number, mentions: RegExp): void {
  for (const build of [() => validateMesh(mesh), ...STRATEGIES.map((strategy) => () => buildBVH(mesh, { strategy }))]) {
    let caught: unknown = null;
    try {
      build();
    } catch (e) {
      caught = e;
    }
    expect(caught).toBeInstanceOf(MeshError);
    const err = caught as MeshError;
    expect(err.kind).toBe(kind);
    expect(err.index).toBe(index);
    expect(err.message).toMatch(mentions);
  }
}

describe('bad-input/mesh', () => {
  it('bad-input/NaN coordinate names the vertex', () => {
    const p = good.slice();
    p[3 * 4 + 1] = NaN;
    expectMeshError(meshFrom(p, [0, 1, 2, 3, 4, 5]), 'nan-vertex', 4, /vertex 4/);
  });
  it('bad-input/+Infinity coordinate names the vertex', () => {
    const p = good.slice();
    p[3 * 2 + 2] = Infinity;
    expectMeshError(meshFrom(p, null), 'infinite-vertex', 2, /vertex 2/);
  });
  it('bad-input/-Infinity coordinate names the vertex', () => {
    const p = good.slice();
    p[0] = -Infinity;
    expectMeshError(meshFrom(p, null), 'infinite-vertex', 0, /vertex 0/);
  });
  it('bad-input/f32 overflow (1e39 rounds to Infinity) names the vertex', () => {
    const p = good.slice();
    p[3 * 5] = 1e39;
    expectMeshError(meshFrom(p, null), 'infinite-vertex', 5, /vertex 5/);
  });
  it('bad-input/out-of-range index names the index position', () => {
    expectMeshError(meshFrom(good, [0, 1, 2, 3, 4, 6]), 'index-out-of-range', 5, /index 5/);
  });
  it('bad-input/huge index (2^32-1) names the index position', () => {
    expectMeshError(meshFrom(good, [0, 1, 2, 0xffffffff, 4, 5]), 'index-out-of-range', 3, /index 3/);
  });
  it('bad-input/index count not a multiple of 3', () => {
    expectMeshError(meshFrom(good, [0, 1, 2, 3]), 'index-count', 4, /4/);
  });
  it('bad-input/non-indexed vertex count not a multiple of 3', () => {
    expectMeshError(meshFrom(good.slice(0, 12), null), 'vertex-count', 4, /4 vertices/);
  });
  it('bad-input/empty mesh builds an empty tree and every query misses', () => {
    for (const strategy of STRATEGIES) {
      const empty = meshFrom([], null);
      const bvh = buildBVH(empty, { strategy });
      expect(bvh.nodeCount).toBe(0);
      expect(closestHit(bvh, empty, ray(0, 0, 0, 0, 0, 1), newHit())).toBe(false);
      expect(anyHit(bvh, empty, ray(0, 0, 0, 0, 0, 1))).toBe(false);
    }
  });
});

// The fuzz counterexample for "tiny direction 1e-307": triangle (0,16,0), (0,-16,-16), (-16,0,16) seen from the origin.
const tinyMesh = meshFrom([0, 16, 0, 0, -16, -16, -16, 0, 16], null);

describe('bad-input/rays', () => {
  const mesh = meshFrom(good, null);
  const bad: [string, ReturnType<typeof ray>][] = [
    ['NaN direction x', ray(0.25, 0.25, -1, NaN, 0, 1)],
    ['NaN direction (all)', ray(0.25, 0.25, -1, NaN, NaN, NaN)],
    ['zero direction', ray(0.25, 0.25, -1, 0, 0, 0)],
    ['-0 zero direction', ray(0.25, 0.25, -1, -0, -0, -0)],
    ['infinite direction', ray(0.25, 0.25, -1, 0, 0, Infinity)],
    ['NaN origin', ray(NaN, 0.25, -1, 0, 0, 1)],
    ['infinite origin', ray(0.25, -Infinity, -1, 0, 0, 1)],
    ['NaN tMin', ray(0.25, 0.25, -1, 0, 0, 1, NaN)],
    ['NaN tMax', ray(0.25, 0.25, -1, 0, 0, 1, 0, NaN)],
    ['tMin > tMax', ray(0.25, 0.25, -1, 0, 0, 1, 5, 1)],
    ['tMax -Infinity', ray(0.25, 0.25, -1, 0, 0, 1, 0, -Infinity)],
    // Starts inside the root box (a ray from outside is already rejected by the slab test).
    ['subnormal direction', ray(0.25, 0.25, 0.5, 0, 0, -5e-324)],
    ['tiny direction 1e-300', ray(0.25, 0.25, -1, 0, 0, 1e-300)],
    // Found by the fuzz: t = 16 / 1.1366e-307 = 4.69e307 is finite, but the watertight test's T = sz (U az + ...)
    // scales as L^3 / |d| and overflowed to Infinity, so the hit was dropped (fixed: the test divides first then).
    ['tiny direction 1e-307', ray(0, 0, 0, -1.1366168736917388e-307, 0, 0)],
  ];
  for (const cfg of CONFIGS)
    for (const [name, r] of bad)
      it(`bad-input/${name} is a defined result/${cfg.name}`, () => {
        const bvh = treeFor(mesh, cfg.strategy);
        const hit = { t: 123, prim: 7, u: 9, v: 9 };
        const ok = closestHit(bvh, mesh, r, hit, cfg);
        if (name === 'tiny direction 1e-300') {
          // Not bad input: a valid tiny direction; the hit is at t = 1e300 (1/d overflows nowhere).
          expect(ok).toBe(true);
          expect(hit.prim).toBe(0);
          expect(Math.abs(hit.t - 1e300) / 1e300).toBeLessThan(1e-12);
          return;
        }
        if (name === 'tiny direction 1e-307') {
          // Not bad input either: the float64 reference finds a definite hit on triangle 0 at
          // t = 4.692287662429851e307 (tinyMesh, above).
          const okTiny = closestHit(treeFor(tinyMesh, cfg.strategy), tinyMesh, r, hit, cfg);
          expect(judgeClosestHit(tinyMesh, r, { hit: okTiny, t: hit.t, prim: hit.prim }, F64_TOLERANCE)).toBeNull();
          expect(okTiny).toBe(true);
          return;
        }
        if (name === 'subnormal direction') {
          // Regression test (bug found by the fuzz, fixed in the core): the true
          // t = 1 / 5e-324 overflows the double range, and the core used to report a hit with t = Infinity, its own
          // miss sentinel ("prim -1, t Infinity on a miss"). A query must never return true with a non-finite t:
          // the defined result here is a miss (a finite t does not exist for this ray).
          expect(ok, `hit prim ${hit.prim} at t=${hit.t}`).toBe(false);
          expect(hit.prim).toBe(-1);
          return;
        }
        expect(ok).toBe(false);
        expect(hit.prim).toBe(-1);
        expect(hit.t).toBe(Infinity);
        expect(anyHit(bvh, mesh, r, cfg)).toBe(false);
      });
  for (const cfg of CONFIGS)
    it(`bad-input/batch with NaN, zero and infinite rays/${cfg.name}`, () => {
      const bvh = treeFor(mesh, cfg.strategy);
      const rays = Float64Array.from([
        ...[0.25, 0.25, -1, NaN, 0, 1],
        ...[0.25, 0.25, -1, 0, 0, 0],
        ...[0.25, 0.25, -1, 0, 0, Infinity],
        ...[0.25, 0.25, -1, 0, 0, 1], // the one good ray: hits triangle 0 at t = 1
      ]);
      const outT = new Float64Array(4);
      const outPrim = new Int32Array(4);
      expect(traceClosestBatch(bvh, mesh, rays, outT, outPrim, cfg)).toBe(1);
      expect(Array.from(outPrim)).toEqual([-1, -1, -1, 0]);
      expect(Array.from(outT)).toEqual([Infinity, Infinity, Infinity, 1]);
      expect(() => traceClosestBatch(bvh, mesh, rays, new Float64Array(3), outPrim, cfg)).toThrow(RangeError);
    });
});

// Found by the fuzz once it kept subnormal directions: det = e1 . (d x e2) is 7e-310 here, 1 / det overflows to
// Infinity, and Moller-Trumbore's u = num * (1 / det) was NaN or infinite: the definite hit was dropped.
describe('bad-input/Moller-Trumbore with a subnormal det', () => {
  const m = meshFrom([0, 0, 0.25, 0, 0.25, 0, -0.25, -0.25, -0.25], null);
  const r = ray(0, 0, 0, -1.112536929253557e-308, 0, 0);
  for (const cfg of CONFIGS)
    it(`bad-input/direction -1.1e-308: the hit the float64 reference finds/${cfg.name}`, () => {
      const hit = { t: 0, prim: -1, u: 0, v: 0 };
      const ok = closestHit(treeFor(m, cfg.strategy), m, r, hit, cfg);
      expect(referenceOutcome(m, r, F64_TOLERANCE).kind).toBe('hit');
      expect(ok).toBe(true);
      expect(judgeClosestHit(m, r, { hit: ok, t: hit.t, prim: hit.prim }, F64_TOLERANCE)).toBeNull();
    });
});
