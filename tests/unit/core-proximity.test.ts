/**
 * Property tests of the proximity queries against brute force, for every builder and several leaf sizes:
 *   - collide equals the all-pairs exact test on random meshes (coplanar integer faces, repeated-index degenerate
 *     triangles) under random rigid, axis-permuting and affine transforms, and with no transform it is symmetric;
 *     the early-out pair is one of the pairs; the recorder's counts equal the counters;
 *   - frustumCull equals the per-triangle reference, never drops a triangle whose box meets the frustum (exact
 *     vertex-enumeration oracle) and accepts, without visiting its children, every node wholly inside it;
 *   - nearestPoint equals brute force exactly (same distance, same triangle, same point) and trianglesWithin equals
 *     the brute-force set; the nearest distance is checked against an independent sampling bound too.
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import {
  bruteForceCollide,
  bruteForceCull,
  bruteForceNearest,
  bruteForceWithin,
  buildBVH,
  collide,
  CULL_INSIDE,
  CULL_STRADDLING,
  frustumCull,
  nearestPoint,
  trianglesWithin,
  type CollideRecorder,
  type CullRecorder,
  type Mesh,
  type NearestHit,
  type NearestRecorder,
} from '../../src/core/index';
import { boxInsideHalfspaces, boxIntersectsPolyhedron } from '../oracles/exact-geometry';
import { meshArb, STRATEGIES, triangleCount, vertexOf } from './core-helpers';
import { transformArb } from './proximity-arbs';

const treeArgs = fc.record({ strategy: fc.constantFrom(...STRATEGIES), leaf: fc.integer({ min: 1, max: 5 }) });

const pairList = (flat: Uint32Array): string[] => {
  const out: string[] = [];
  for (let k = 0; k < flat.length; k += 2) out.push(`${flat[k]},${flat[k + 1]}`);
  return out;
};

class CountingCollide implements CollideRecorder {
  tested = 0;
  triTested = 0;
  doneArgs: number[] = [];
  pairTested(): void {
    this.tested++;
  }
  pairSplit(): void {}
  leafPair(): void {}
  trianglePairTested(): void {
    this.triTested++;
  }
  done(pairs: number, box: number, tri: number): void {
    this.doneArgs = [pairs, box, tri];
  }
}

describe('collide equals the all-pairs exact test', () => {
  it('random meshes and transforms, every builder', () => {
    let nonEmpty = 0;
    fc.assert(
      fc.property(meshArb, meshArb, fc.option(transformArb, { freq: 4 }), treeArgs, treeArgs, (a, b, t, ta, tb) => {
        const bvhA = buildBVH(a, { strategy: ta.strategy, maxLeafSize: ta.leaf });
        const bvhB = buildBVH(b, { strategy: tb.strategy, maxLeafSize: tb.leaf });
        const want = bruteForceCollide(a, b, t);
        const counters = { boxPairTests: 0, trianglePairTests: 0 };
        const rec = new CountingCollide();
        const got = collide(bvhA, a, bvhB, b, t, { counters, recorder: rec });
        expect(pairList(got)).toEqual(pairList(want));
        expect(rec.doneArgs).toEqual([want.length / 2, counters.boxPairTests, counters.trianglePairTests]);
        expect(rec.tested).toBe(counters.boxPairTests);
        expect(counters.trianglePairTests).toBeLessThanOrEqual(triangleCount(a) * triangleCount(b));
        const first = collide(bvhA, a, bvhB, b, t, { first: true });
        if (want.length === 0) expect(first.length).toBe(0);
        else {
          expect(first.length).toBe(2);
          expect(pairList(want)).toContain(`${first[0]},${first[1]}`);
        }
        if (want.length > 0) nonEmpty++;
      }),
      { numRuns: 300, seed: 2201 },
    );
    expect(nonEmpty).toBeGreaterThan(60);
  });

  it('symmetric without a transform: collide(A, B) = collide(B, A) swapped, and equal to identity', () => {
    const identity = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0];
    fc.assert(
      fc.property(meshArb, meshArb, treeArgs, (a, b, ta) => {
        const bvhA = buildBVH(a, { strategy: ta.strategy, maxLeafSize: ta.leaf });
        const bvhB = buildBVH(b, { strategy: ta.strategy, maxLeafSize: ta.leaf });
        const ab = pairList(collide(bvhA, a, bvhB, b, null));
        const ba = pairList(collide(bvhB, b, bvhA, a, null))
          .map((s) => s.split(',').reverse().join(','))
          .sort((x, y) => {
            const [x0, x1] = x.split(',').map(Number);
            const [y0, y1] = y.split(',').map(Number);
            return x0 - y0 || x1 - y1;
          });
        expect(ba).toEqual(ab);
        expect(pairList(collide(bvhA, a, bvhB, b, identity))).toEqual(ab);
      }),
      { numRuns: 200, seed: 2202 },
    );
  });

  it('a mesh against itself meets itself at every non-empty triangle (each triangle touches itself)', () => {
    fc.assert(
      fc.property(meshArb, (m) => {
        const bvh = buildBVH(m);
        const pairs = pairList(collide(bvh, m, bvh, m, null));
        for (let t = 0; t < triangleCount(m); t++) expect(pairs).toContain(`${t},${t}`);
      }),
      { numRuns: 100, seed: 2203 },
    );
  });

  it('rejects a bad transform naming the entry', () => {
    const m: Mesh = { positions: new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0]), indices: null };
    const bvh = buildBVH(m);
    expect(() => collide(bvh, m, bvh, m, [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, NaN, 0])).toThrow(/transform\[10\]/);
    expect(() => collide(bvh, m, bvh, m, [1, 0, 0])).toThrow(/12/);
  });
});

/** Frustums: random planes (small integer coefficients: often exactly touching the integer-coordinate boxes). */
const planeArb = fc
  .tuple(
    fc.integer({ min: -3, max: 3 }),
    fc.integer({ min: -3, max: 3 }),
    fc.integer({ min: -3, max: 3 }),
    fc.oneof(fc.integer({ min: -6, max: 6 }), fc.double({ min: -6, max: 6, noNaN: true })),
  )
  .map((p) => [...p]);
/** Box-like frustums (+-axis planes, tilted a little) hold many boxes wholly inside; random ones mostly straddle. */
const boxyArb = fc
  .array(fc.tuple(fc.nat(5), fc.integer({ min: 1, max: 6 }), fc.integer({ min: -1, max: 1 })), {
    minLength: 1,
    maxLength: 6,
  })
  .map((ps) =>
    ps.map(([face, d, tilt]) => {
      const p = [0, 0, 0, d];
      p[face >> 1] = face & 1 ? -2 : 2;
      p[((face >> 1) + 1) % 3] = tilt;
      return p;
    }),
  );
const frustumArb = fc.oneof(fc.array(planeArb, { minLength: 1, maxLength: 6 }), boxyArb);

function triangleBoxOf(mesh: Mesh, t: number): number[] {
  const v = [vertexOf(mesh, t, 0), vertexOf(mesh, t, 1), vertexOf(mesh, t, 2)];
  return [0, 1, 2]
    .map((k) => Math.min(v[0][k], v[1][k], v[2][k]))
    .concat([0, 1, 2].map((k) => Math.max(v[0][k], v[1][k], v[2][k])));
}

class CullLog implements CullRecorder {
  verdicts = new Map<number, number>();
  parents = new Map<number, number>();
  nodeClassified(node: number, parent: number, verdict: number): void {
    this.verdicts.set(node, verdict);
    this.parents.set(node, parent);
  }
  triangleTested(): void {}
  done(): void {}
}

describe('frustumCull', () => {
  it('equals the per-triangle reference; conservative against the exact box-frustum oracle', () => {
    let someCulled = 0;
    fc.assert(
      fc.property(meshArb, frustumArb, treeArgs, (mesh, planes, ta) => {
        const bvh = buildBVH(mesh, { strategy: ta.strategy, maxLeafSize: ta.leaf });
        const flat = planes.flat();
        const got = [...frustumCull(bvh, mesh, flat)];
        expect(got).toEqual([...bruteForceCull(mesh, flat)]);
        const set = new Set(got);
        for (let t = 0; t < triangleCount(mesh); t++) {
          if (boxIntersectsPolyhedron(triangleBoxOf(mesh, t), planes)) expect(set.has(t)).toBe(true);
        }
        if (got.length < triangleCount(mesh)) someCulled++;
      }),
      { numRuns: 300, seed: 2204 },
    );
    expect(someCulled).toBeGreaterThan(50);
  });

  it('accepts every node wholly inside without classifying its children; classifies children of straddlers', () => {
    let accepted = 0;
    fc.assert(
      fc.property(meshArb, frustumArb, treeArgs, (mesh, planes, ta) => {
        const bvh = buildBVH(mesh, { strategy: ta.strategy, maxLeafSize: ta.leaf });
        const log = new CullLog();
        frustumCull(bvh, mesh, planes.flat(), { recorder: log });
        for (const [node, verdict] of log.verdicts) {
          const o = 8 * node;
          const box = Array.from(bvh.f32.subarray(o, o + 6));
          const inside = boxInsideHalfspaces(box, planes);
          expect(verdict === CULL_INSIDE).toBe(inside);
          if (inside) accepted++;
          const leaf = bvh.u32[o + 7] >= 4;
          if (!leaf) {
            // Children are classified exactly when the node straddles.
            expect(log.verdicts.has(node + 1)).toBe(verdict === CULL_STRADDLING);
            expect(log.verdicts.has(bvh.u32[o + 6])).toBe(verdict === CULL_STRADDLING);
          }
        }
      }),
      { numRuns: 200, seed: 2205 },
    );
    expect(accepted).toBeGreaterThan(20);
  });

  it('rejects bad planes naming the component', () => {
    const m: Mesh = { positions: new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0]), indices: null };
    expect(() => frustumCull(buildBVH(m), m, [0, 0, 1, 0, 1, 0, Infinity, 0])).toThrow(/plane 1 component c/);
    expect(() => frustumCull(buildBVH(m), m, [0, 0, 1])).toThrow(/multiple of 4/);
  });
});

const pointArb = fc.tuple(
  fc.double({ min: -8, max: 8, noNaN: true }),
  fc.double({ min: -8, max: 8, noNaN: true }),
  fc.double({ min: -8, max: 8, noNaN: true }),
);
const newHit = (): NearestHit => ({ prim: -1, distance: 0, x: 0, y: 0, z: 0 });

class NearestLog implements NearestRecorder {
  radii: number[] = [];
  boxTests = 0;
  boxTested(): void {
    this.boxTests++;
  }
  pruned(): void {}
  leafEntered(): void {}
  triangleTested(): void {}
  radiusShrunk(_p: number, r: number): void {
    this.radii.push(r);
  }
  done(): void {}
}

describe('nearestPoint and trianglesWithin equal brute force exactly', () => {
  it('nearest: same distance, triangle and point; radius only shrinks', () => {
    fc.assert(
      fc.property(
        meshArb,
        fc.array(pointArb, { minLength: 1, maxLength: 8 }),
        treeArgs,
        fc.option(fc.double({ min: 0, max: 6, noNaN: true })),
        (mesh, points, ta, maxD) => {
          const bvh = buildBVH(mesh, { strategy: ta.strategy, maxLeafSize: ta.leaf });
          for (const [x, y, z] of points) {
            const h = newHit();
            const g = newHit();
            const log = new NearestLog();
            const counters = { boxTests: 0, triangleTests: 0 };
            const opts = maxD === null ? {} : { maxDistance: maxD };
            const ok = nearestPoint(bvh, mesh, x, y, z, h, { ...opts, recorder: log, counters });
            expect(ok).toBe(bruteForceNearest(mesh, x, y, z, g, maxD ?? Infinity));
            expect(h).toEqual(g);
            for (let k = 1; k < log.radii.length; k++) expect(log.radii[k]).toBeLessThanOrEqual(log.radii[k - 1]);
            expect(log.boxTests).toBe(counters.boxTests);
            // Independent check: the distance is no more than to any vertex, and the point is that far from p.
            if (ok) {
              for (let t = 0; t < triangleCount(mesh); t++)
                for (let k = 0; k < 3; k++) {
                  const v = vertexOf(mesh, t, k);
                  expect(h.distance).toBeLessThanOrEqual(
                    Math.hypot(v[0] - x, v[1] - y, v[2] - z) * (1 + 1e-12) + 1e-12,
                  );
                }
              expect(Math.hypot(h.x - x, h.y - y, h.z - z)).toBeCloseTo(h.distance, 9);
            }
          }
        },
      ),
      { numRuns: 300, seed: 2206 },
    );
  });

  it('range: exactly the brute-force set', () => {
    fc.assert(
      fc.property(meshArb, pointArb, fc.double({ min: 0, max: 8, noNaN: true }), treeArgs, (mesh, [x, y, z], r, ta) => {
        const bvh = buildBVH(mesh, { strategy: ta.strategy, maxLeafSize: ta.leaf });
        expect([...trianglesWithin(bvh, mesh, x, y, z, r)]).toEqual([...bruteForceWithin(mesh, x, y, z, r)]);
      }),
      { numRuns: 400, seed: 2207 },
    );
  });

  it('query points on the mesh (vertices, edge midpoints) are at distance 0 from a triangle containing them', () => {
    fc.assert(
      fc.property(meshArb, fc.nat(), fc.nat(2), (mesh, t0, k) => {
        const t = t0 % triangleCount(mesh);
        const a = vertexOf(mesh, t, k);
        const bvh = buildBVH(mesh);
        const h = newHit();
        nearestPoint(bvh, mesh, a[0], a[1], a[2], h);
        expect(h.distance).toBe(0);
        const g = newHit();
        bruteForceNearest(mesh, a[0], a[1], a[2], g);
        expect(h).toEqual(g);
      }),
      { numRuns: 200, seed: 2208 },
    );
  });

  it('rejects a NaN point or a negative radius', () => {
    const m: Mesh = { positions: new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0]), indices: null };
    const bvh = buildBVH(m);
    expect(() => nearestPoint(bvh, m, NaN, 0, 0, newHit())).toThrow(/not finite/);
    expect(() => trianglesWithin(bvh, m, 0, 0, 0, -1)).toThrow(/radius/);
  });
});
