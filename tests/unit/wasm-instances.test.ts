/**
 * Parity of the WASM two-level BVH (src/wasm/instances.ts) with the TS core's (src/core/instances.ts and
 * query/instances.ts): the same world boxes and bit-identical TLASes for every builder, and the same closest hits
 * (t, prim, instance, u, v bit for bit) and counters for rays through either core's TLAS, before and after the
 * instances move; bad transforms refused the same way. The TS core itself is checked against brute force in
 * core-instances.test.ts.
 */
import fc from 'fast-check';
import { beforeAll, describe, expect, it } from 'vitest';
import type { BVH, Mesh, Ray } from '../../src/core/index';
import { createInstanceScene, setInstanceTransforms, type InstanceScene } from '../../src/core/instances';
import {
  anyHitInstances,
  closestHitInstances,
  type InstanceCounters,
  type InstanceHit,
} from '../../src/core/query/instances';
import { ensureWasmBuilt } from '../../src/wasm/ensure-built.mjs';
import { createWasmCore } from '../../src/wasm/wasm-core';
import { createInstanceRayAnswers, createWasmInstances, type WasmInstances } from '../../src/wasm/instances';
import { meshArb, STRATEGIES } from './core-helpers';
import {
  aimedRay,
  blasOf,
  freeRay,
  freshBoxes,
  makeTransform,
  nodeBoxes,
  sceneArb,
  shapedSoup,
  transformArb,
} from './instance-helpers';

let wasm: WasmInstances;
beforeAll(async () => {
  await ensureWasmBuilt();
  wasm = await createWasmInstances();
}, 120_000);

function expectSameTree(a: BVH, b: BVH): void {
  expect(b.nodeCount).toBe(a.nodeCount);
  expect(Array.from(new Uint32Array(b.buffer, 0, b.nodeCount * 8))).toEqual(
    Array.from(new Uint32Array(a.buffer, 0, a.nodeCount * 8)),
  );
  expect(Array.from(b.primIndices)).toEqual(Array.from(a.primIndices));
  expect(b.maxDepth).toBe(a.maxDepth);
  expect(b.buildSahCost).toBe(a.buildSahCost);
}

/** The WASM twin of a TS scene: same BLASes, ids, transforms and options, TLAS built in WASM. */
function wasmTwin(ts: InstanceScene): InstanceScene {
  return createInstanceScene(ts.blases, ts.blasOf, ts.transforms, ts.tlasOptions, wasm.builder);
}

const counters = (): InstanceCounters => ({ boxTests: 0, triangleTests: 0, nodesVisited: 0, instanceTests: 0 });
const newHit = (): InstanceHit => ({ t: 0, prim: 0, instance: 0, u: 0, v: 0 });

function expectSameAnswers(ts: InstanceScene, tw: InstanceScene, rays: Ray[]): number {
  let hits = 0;
  for (const ray of rays) {
    for (const triangle of ['watertight', 'moller'] as const) {
      const ca = counters();
      const a = newHit();
      closestHitInstances(ts, ray, a, { triangle, counters: ca });
      for (const scene of [ts, tw]) {
        const cb = counters();
        const b = newHit();
        wasm.closestHit(scene, ray, b, { triangle, counters: cb });
        expect(b).toEqual(a);
        expect(cb).toEqual(ca);
        const cc = counters();
        const cd = counters();
        expect(wasm.anyHit(scene, ray, { triangle, counters: cc })).toBe(
          anyHitInstances(ts, ray, { triangle, counters: cd }),
        );
        expect(cc).toEqual(cd);
      }
      if (a.instance >= 0) hits++;
    }
  }
  return hits;
}

describe('WASM instances: parity with the TS core', () => {
  it('same world boxes and TLAS for every builder, same hits and counters, before and after motion', () => {
    let hits = 0;
    fc.assert(
      fc.property(
        sceneArb,
        fc.array(fc.integer({ min: 1, max: 1e9 }), { minLength: 3, maxLength: 8 }),
        fc.array(transformArb, { minLength: 24, maxLength: 24 }),
        (ts, seeds, moved) => {
          const tw = wasmTwin(ts);
          expect(tw.worldBoxes).toEqual(ts.worldBoxes);
          expectSameTree(ts.tlas, tw.tlas);
          const rays = seeds.map((s) => (s % 4 === 0 ? freeRay(s) : aimedRay(ts, s)));
          hits += expectSameAnswers(ts, tw, rays);
          const xf = moved.slice(0, ts.count).flat();
          setInstanceTransforms(ts, xf);
          setInstanceTransforms(tw, xf, wasm.builder);
          expect(tw.worldBoxes).toEqual(ts.worldBoxes);
          expectSameTree(ts.tlas, tw.tlas);
          hits += expectSameAnswers(ts, tw, rays.concat(seeds.map((s) => aimedRay(ts, s + 1))));
        },
      ),
      { seed: 2122, numRuns: 120 },
    );
    expect(hits).toBeGreaterThan(300);
  });

  it('batch traceRays equals one query per ray, and the resident BLASes survive many TLAS rebuilds', () => {
    const blases = [blasOf(shapedSoup(30, 3)), blasOf(shapedSoup(17, 4))];
    const n = 300;
    const ids = Array.from({ length: n }, (_, i) => i % 2);
    const xf = (f: number): number[] =>
      ids.flatMap((_, i) =>
        makeTransform(
          [1, i * 0.1 + f, f, 0.3],
          [0.4, 0.6 + (i % 3) * 0.2, -0.5],
          [(i % 20) * 3 - 30, Math.floor(i / 20) * 3 - 22, f * i * 0.01],
        ),
      );
    const ts = createInstanceScene(blases, ids, xf(0));
    const tw = createInstanceScene(blases, ids, xf(0), undefined, wasm.builder);
    for (let frame = 1; frame <= 5; frame++) {
      setInstanceTransforms(ts, xf(frame * 0.05));
      setInstanceTransforms(tw, xf(frame * 0.05), wasm.builder);
      expectSameTree(ts.tlas, tw.tlas);
      const rays = new Float64Array(8 * 64);
      for (let r = 0; r < 64; r++) {
        const ray = r % 2 ? aimedRay(ts, r * 7 + frame) : freeRay(r * 13 + frame);
        rays.set([ray.ox, ray.oy, ray.oz, ray.dx, ray.dy, ray.dz, 0, Infinity], 8 * r);
      }
      const out = createInstanceRayAnswers(64);
      const batchHits = wasm.traceRays(tw, rays, out);
      let oneHits = 0;
      for (let r = 0; r < 64; r++) {
        const ray: Ray = {
          ox: rays[8 * r],
          oy: rays[8 * r + 1],
          oz: rays[8 * r + 2],
          dx: rays[8 * r + 3],
          dy: rays[8 * r + 4],
          dz: rays[8 * r + 5],
          tMin: 0,
          tMax: Infinity,
        };
        const h = newHit();
        const c = counters();
        if (closestHitInstances(ts, ray, h, { counters: c })) oneHits++;
        expect([out.t[r], out.prim[r], out.instance[r], out.u[r], out.v[r]]).toEqual([
          h.t,
          h.prim,
          h.instance,
          h.u,
          h.v,
        ]);
        expect([out.boxTests[r], out.triangleTests[r], out.nodesVisited[r], out.instanceTests[r]]).toEqual([
          c.boxTests,
          c.triangleTests,
          c.nodesVisited,
          c.instanceTests,
        ]);
      }
      expect(batchHits).toBe(oneHits);
      expect(oneHits).toBeGreaterThan(20);
    }
  });

  it('bad transforms are refused before the WASM build, naming the instance; the scene keeps its last good state', () => {
    const tw = createInstanceScene(
      [blasOf(shapedSoup(5, 8))],
      [0, 0],
      makeTransform([1, 0, 0, 0], [1, 2, 3], [0, 0, 0]).concat(makeTransform([1, 0, 0, 0], [1, 1, 1], [4, 0, 0])),
      undefined,
      wasm.builder,
    );
    const tlas = tw.tlas;
    const bad = Array.from(tw.transforms);
    bad[12 + 5] = 0;
    bad[12 + 6] = 0;
    expect(() => setInstanceTransforms(tw, bad, wasm.builder)).toThrow(/instance 1: transform is singular/);
    expect(tw.tlas).toBe(tlas);
  });
});

/** A transform entry that makes the checks work: any double, the limits, and values near the singular bound. */
const entryArb = fc.oneof(
  { weight: 6, arbitrary: fc.double({ min: -4, max: 4, noNaN: true }) },
  { weight: 2, arbitrary: fc.double() },
  { weight: 1, arbitrary: fc.constantFrom(0, -0, NaN, Infinity, -Infinity, 1e300, -1e300, 1e-300, 5e-324) },
);

/** A transform: a good one, one with entries replaced by the above, or a nearly singular one (two rows almost equal). */
const edgeTransformArb: fc.Arbitrary<number[]> = fc.oneof(
  transformArb,
  fc
    .tuple(transformArb, fc.array(fc.tuple(fc.integer({ min: 0, max: 11 }), entryArb), { maxLength: 3 }))
    .map(([m, edits]) => {
      const out = m.slice();
      for (const [k, v] of edits) out[k] = v;
      return out;
    }),
  fc.tuple(transformArb, fc.double({ min: 1e-14, max: 1e-10, noNaN: true })).map(([m, eps]) => {
    const out = m.slice();
    for (let j = 0; j < 3; j++) out[4 + j] = out[j] * (1 + eps) + eps;
    return out;
  }),
);

/** The raw bits of a float array (so -0 and +0, and every NaN payload, count as different). */
const bits = (a: Float64Array) => Array.from(new Uint32Array(a.buffer, a.byteOffset, 2 * a.length));

describe('WASM transform inverses', () => {
  it("equal invertTransform's bit for bit, and the same transforms are refused with the same words", () => {
    const blases = [blasOf(shapedSoup(6, 5))];
    const good = makeTransform([1, 0, 0, 0], [1, 1, 1], [0, 0, 0]);
    let refused = 0;
    let accepted = 0;
    fc.assert(
      fc.property(
        fc.array(edgeTransformArb, { minLength: 1, maxLength: 6 }),
        fc.constantFrom(...STRATEGIES),
        (xs, strategy) => {
          const ids = xs.map(() => 0);
          const start = xs.map(() => good).flat();
          const opts = { strategy, maxLeafSize: 1 };
          const ts = createInstanceScene(blases, ids, start, opts);
          const tw = createInstanceScene(blases, ids, start, opts, wasm.builder);
          const before = { inverses: tw.inverses.slice(), tlas: tw.tlas };
          let tsError: string | null = null;
          let twError: string | null = null;
          try {
            setInstanceTransforms(ts, xs.flat());
          } catch (e) {
            tsError = (e as Error).message;
          }
          try {
            setInstanceTransforms(tw, xs.flat(), wasm.builder);
          } catch (e) {
            twError = (e as Error).message;
          }
          expect(twError).toBe(tsError);
          if (tsError !== null) {
            refused++;
            // Refused: the WASM scene is as it was, and its queries still use the old inverses.
            expect(tw.tlas).toBe(before.tlas);
            expect(bits(tw.inverses)).toEqual(bits(before.inverses));
            return;
          }
          accepted++;
          expect(bits(tw.inverses)).toEqual(bits(ts.inverses));
          expect(bits(tw.transforms)).toEqual(bits(ts.transforms));
          expect(tw.worldBoxes).toEqual(ts.worldBoxes);
          expectSameTree(ts.tlas, tw.tlas);
        },
      ),
      { seed: 2123, numRuns: 300 },
    );
    expect(refused).toBeGreaterThan(30);
    expect(accepted).toBeGreaterThan(30);
  });

  it('a refused frame leaves the resident scene answering with the last good transforms', () => {
    const blases = [blasOf(shapedSoup(12, 9))];
    const xf = [0, 1, 2].flatMap((i) => makeTransform([1, 0.2 * i, 0, 0], [1, 1, 1], [3 * i, 0, 0]));
    const ts = createInstanceScene(blases, [0, 0, 0], xf);
    const tw = createInstanceScene(blases, [0, 0, 0], xf, undefined, wasm.builder);
    const bad = xf.slice();
    bad[12 * 2 + 3] = NaN;
    expect(() => setInstanceTransforms(tw, bad, wasm.builder)).toThrow('instance 2: transform entry m03 is NaN');
    const rays = [1, 2, 3, 4, 5, 6].map((s) => aimedRay(ts, s));
    expect(expectSameAnswers(ts, tw, rays)).toBeGreaterThan(0);
  });
});

describe('WASM refit after random motion', () => {
  it('gives every node the box of its own triangles, bound for bound, topology kept (several frames in a row)', async () => {
    const core = await createWasmCore();
    fc.assert(
      fc.property(
        meshArb.chain((mesh) =>
          fc.record({
            mesh: fc.constant(mesh),
            frames: fc.array(
              fc.array(fc.double({ min: -4, max: 4, noNaN: true }), {
                minLength: mesh.positions.length,
                maxLength: mesh.positions.length,
              }),
              { minLength: 1, maxLength: 3 },
            ),
          }),
        ),
        fc.constantFrom(...STRATEGIES.filter((s) => s !== 'sah-sweep')),
        ({ mesh, frames }, strategy) => {
          const bvh = core.build(mesh, { strategy, maxLeafSize: 3 });
          const links = bvh.u32.filter((_, i) => (i & 7) >= 6);
          // The mesh moves in place, as an animation would move it (the resident-tree path of the WASM refit).
          const moved: Mesh = { positions: mesh.positions.slice(), indices: mesh.indices };
          for (const motion of frames) {
            for (let i = 0; i < motion.length; i++) moved.positions[i] = mesh.positions[i] + motion[i];
            core.refit(bvh, moved);
            expect(nodeBoxes(bvh)).toEqual(freshBoxes(bvh, moved));
          }
          expect(bvh.u32.filter((_, i) => (i & 7) >= 6)).toEqual(links);
        },
      ),
      { seed: 2123, numRuns: 120 },
    );
  });
});
