/**
 * Parity of the WASM collision and nearest-point kernels (src/wasm/proximity.ts) with the TS core: on random meshes
 * (coplanar integer faces, degenerate triangles) and transforms, the same pairs and the same counters as collide(),
 * the same first pair, and the same prim, distance and point (bit for bit) and counters as nearestPoint(); plus the
 * bunny against a moved bunny, where most pairs are decided by the WASM filters alone. The range query: the same
 * triangles and counters as trianglesWithin() and the same set as brute force (bruteForceWithin), the same errors.
 */
import bunny from 'bunny';
import fc from 'fast-check';
import { beforeAll, describe, expect, it } from 'vitest';
import {
  bruteForceWithin,
  buildBVH,
  collide,
  nearestPoint,
  trianglesWithin,
  type Mesh,
  type NearestHit,
} from '../../src/core/index';
import { ensureWasmBuilt } from '../../src/wasm/ensure-built.mjs';
import { WasmProximity } from '../../src/wasm/proximity';
import { meshArb, STRATEGIES } from './core-helpers';
import { transformArb } from './proximity-arbs';

let wasm: WasmProximity;
beforeAll(async () => {
  await ensureWasmBuilt();
  wasm = await WasmProximity.create();
}, 120_000);

const treeArgs = fc.record({ strategy: fc.constantFrom(...STRATEGIES), leaf: fc.integer({ min: 1, max: 5 }) });
const bunnyData = bunny as unknown as { positions: number[][]; cells: number[][] };
const bunnyMesh: Mesh = {
  positions: new Float32Array(bunnyData.positions.flat()),
  indices: new Uint32Array(bunnyData.cells.flat()),
};

describe('WASM collision equals the TS core', () => {
  it('random meshes and transforms: pairs, counters, first pair', () => {
    fc.assert(
      fc.property(meshArb, meshArb, fc.option(transformArb, { freq: 4 }), treeArgs, (a, b, t, ta) => {
        const bvhA = buildBVH(a, { strategy: ta.strategy, maxLeafSize: ta.leaf });
        const bvhB = buildBVH(b, { strategy: ta.strategy, maxLeafSize: ta.leaf });
        const ct = { boxPairTests: 0, trianglePairTests: 0 };
        const cw = { boxPairTests: 0, trianglePairTests: 0 };
        const want = collide(bvhA, a, bvhB, b, t, { counters: ct });
        expect(Array.from(wasm.collide(bvhA, a, bvhB, b, t, { counters: cw }))).toEqual(Array.from(want));
        expect(cw).toEqual(ct);
        expect(Array.from(wasm.collide(bvhA, a, bvhB, b, t, { first: true }))).toEqual(
          Array.from(collide(bvhA, a, bvhB, b, t, { first: true })),
        );
      }),
      { numRuns: 300, seed: 2210 },
    );
  });

  it('the bunny against a rotated, moved bunny (and the output buffer growing)', () => {
    const bvh = buildBVH(bunnyMesh);
    const c = Math.cos(0.3);
    const s = Math.sin(0.3);
    const t = [c, -s, 0, 0.4, s, c, 0, 0.1, 0, 0, 1, -0.2];
    const want = collide(bvh, bunnyMesh, bvh, bunnyMesh, t);
    expect(want.length).toBeGreaterThan(2 * 500);
    expect(Array.from(wasm.collide(bvh, bunnyMesh, bvh, bunnyMesh, t))).toEqual(Array.from(want));
    // Against itself unmoved, neighbours touch: undecided by the filters, decided exactly here (and > 4096 pairs).
    const self = collide(bvh, bunnyMesh, bvh, bunnyMesh, null);
    expect(self.length).toBeGreaterThan(2 * 4096);
    expect(Array.from(wasm.collide(bvh, bunnyMesh, bvh, bunnyMesh, null))).toEqual(Array.from(self));
    expect(wasm.lastUndecided).toBeGreaterThan(0);
  });
});

describe('WASM nearest point equals the TS core bit for bit', () => {
  it('random meshes, points and radii', () => {
    const coord = fc.double({ min: -8, max: 8, noNaN: true });
    fc.assert(
      fc.property(
        meshArb,
        fc.array(fc.tuple(coord, coord, coord), { minLength: 1, maxLength: 10 }),
        treeArgs,
        fc.option(fc.double({ min: 0, max: 6, noNaN: true })),
        (mesh, pts, ta, maxD) => {
          const bvh = buildBVH(mesh, { strategy: ta.strategy, maxLeafSize: ta.leaf });
          const points = new Float64Array(pts.flat());
          const out = new Float64Array(5 * pts.length);
          const cw = { boxTests: 0, triangleTests: 0 };
          const ct = { boxTests: 0, triangleTests: 0 };
          const opts = maxD === null ? {} : { maxDistance: maxD };
          wasm.nearest(bvh, mesh, points, out, { ...opts, counters: cw });
          const h: NearestHit = { prim: -1, distance: 0, x: 0, y: 0, z: 0 };
          pts.forEach(([x, y, z], i) => {
            nearestPoint(bvh, mesh, x, y, z, h, { ...opts, counters: ct });
            expect([out[5 * i], out[5 * i + 1], out[5 * i + 2], out[5 * i + 3], out[5 * i + 4]]).toEqual([
              h.prim,
              h.distance,
              h.x,
              h.y,
              h.z,
            ]);
          });
          expect(cw).toEqual(ct);
        },
      ),
      { numRuns: 300, seed: 2211 },
    );
  });

  it('the bunny, 2000 points around it', () => {
    const bvh = buildBVH(bunnyMesh);
    let seed = 5;
    const rnd = (): number => ((seed = (seed * 1103515245 + 12345) >>> 0) / 2 ** 32) * 16 - 8;
    const points = new Float64Array(6000).map(rnd);
    const out = new Float64Array(10000);
    wasm.nearest(bvh, bunnyMesh, points, out);
    const h: NearestHit = { prim: -1, distance: 0, x: 0, y: 0, z: 0 };
    for (let i = 0; i < 2000; i++) {
      nearestPoint(bvh, bunnyMesh, points[3 * i], points[3 * i + 1], points[3 * i + 2], h);
      expect(out[5 * i]).toBe(h.prim);
      expect(out[5 * i + 1]).toBe(h.distance);
      expect(out[5 * i + 2]).toBe(h.x);
    }
  });
});

describe('WASM range query equals the TS core and brute force', () => {
  it('random meshes, points and radii: the same triangles and counters as trianglesWithin, and as brute force', () => {
    const coord = fc.double({ min: -8, max: 8, noNaN: true });
    let nonEmpty = 0;
    fc.assert(
      fc.property(
        meshArb,
        fc.array(fc.tuple(coord, coord, coord), { minLength: 1, maxLength: 6 }),
        treeArgs,
        fc.oneof(fc.double({ min: 0, max: 6, noNaN: true }), fc.constantFrom(0, Infinity)),
        (mesh, pts, ta, radius) => {
          const bvh = buildBVH(mesh, { strategy: ta.strategy, maxLeafSize: ta.leaf });
          for (const [x, y, z] of pts) {
            const cw = { boxTests: 0, triangleTests: 0 };
            const ct = { boxTests: 0, triangleTests: 0 };
            const got = Array.from(wasm.range(bvh, mesh, x, y, z, radius, { counters: cw }));
            expect(got).toEqual(Array.from(trianglesWithin(bvh, mesh, x, y, z, radius, { counters: ct })));
            expect(cw).toEqual(ct);
            expect(got).toEqual(Array.from(bruteForceWithin(mesh, x, y, z, radius)));
            if (got.length > 0) nonEmpty++;
          }
        },
      ),
      { seed: 2124, numRuns: 200 },
    );
    expect(nonEmpty).toBeGreaterThan(100);
  });

  it('the bunny: 300 points around it at three radii, then the same errors as the TS core for bad input', () => {
    const bvh = buildBVH(bunnyMesh);
    let seed = 9;
    const rnd = (): number => ((seed = (seed * 1103515245 + 12345) >>> 0) / 2 ** 32) * 16 - 8;
    for (let i = 0; i < 300; i++) {
      const [x, y, z] = [rnd(), rnd() + 4, rnd()];
      const r = [0.2, 1, 3][i % 3];
      const got = Array.from(wasm.range(bvh, bunnyMesh, x, y, z, r));
      expect(got).toEqual(Array.from(bruteForceWithin(bunnyMesh, x, y, z, r)));
    }
    for (const [p, r] of [
      [[0, NaN, 0], 1],
      [[0, 0, Infinity], 1],
      [[0, 0, 0], -1],
      [[0, 0, 0], NaN],
    ] as [number[], number][]) {
      const ts = () => trianglesWithin(bvh, bunnyMesh, p[0], p[1], p[2], r);
      expect(ts).toThrow(RangeError);
      let message = '';
      try {
        ts();
      } catch (e) {
        message = (e as Error).message;
      }
      expect(() => wasm.range(bvh, bunnyMesh, p[0], p[1], p[2], r)).toThrow(message);
    }
  });
});
