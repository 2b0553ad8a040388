/**
 * The timeline model: seek(k) (from the nearest checkpoint) equals replaying events 0..k from scratch, for random
 * k in random order (forwards and backwards), for build and ray streams; stepping back from the end reaches the
 * start; the final state matches the fast path's tree and hit; a timeline refuses batches out of order.
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { buildBVH, closestHit, computeMetrics, type Hit } from '../../src/core';
import { recordTraversal } from '../../src/core/record/traverse';
import { BuildTimeline, buildReducer } from '../../src/app/build-timeline';
import { RayTimeline, rayReducer } from '../../src/app/ray-timeline';
import type { StepReducer, Timeline } from '../../src/app/timeline';
import type { EventBatch } from '../../src/worker/event-codec';
import { collectingWriter, meshCase, randomMesh, randomRays } from './record-fixtures';

function replay<S>(reducer: StepReducer<S>, batches: EventBatch[], k: number): S {
  const s = reducer.initial();
  let index = 0;
  for (const b of batches) {
    for (let i = 0; i < b.count; i++, index++) {
      if (index > k) return s;
      reducer.apply(s, b, i, index);
    }
  }
  return s;
}

function checkSeeks<S>(tl: Timeline<S>, reducer: StepReducer<S>, batches: EventBatch[], ks: number[]): void {
  for (const k0 of ks) {
    const k = Math.min(k0, tl.length - 1);
    const expected = replay(reducer, batches, k);
    expect(tl.seek(k)).toEqual(expected);
    expect(tl.cursor).toBe(k);
    expect(tl.stateAt(k)).toEqual(expected);
  }
}

function stepBackToStart<S>(tl: Timeline<S>, reducer: StepReducer<S>): void {
  tl.seek(tl.length - 1);
  let guard = 0;
  while (tl.cursor > -1 && guard++ <= tl.length) tl.step(-1);
  expect(tl.cursor).toBe(-1);
  expect(tl.state()).toEqual(reducer.initial());
  // Clamped at both ends.
  tl.step(-1);
  expect(tl.cursor).toBe(-1);
  tl.seek(tl.length + 10);
  expect(tl.cursor).toBe(tl.length - 1);
}

function recordBuild(mc: {
  seed: number;
  n: number;
  grid: boolean;
  indexed: boolean;
  strategy: never;
  maxLeafSize: number;
}) {
  const mesh = randomMesh(mc.seed, mc.n, mc.grid, mc.indexed);
  const { writer, batches } = collectingWriter(40);
  const bvh = buildBVH(mesh, { strategy: mc.strategy, maxLeafSize: mc.maxLeafSize, recorder: writer });
  const m = computeMetrics(bvh);
  writer.buildDone(m.nodes, m.leaves, m.maxDepth, m.sahCost, m.triangles);
  writer.flush();
  return { bvh, m, batches };
}

describe('timeline seek', () => {
  it('build timeline: seek(k) equals replay from scratch, any order; back to the start; final = the tree', () => {
    fc.assert(
      fc.property(
        meshCase,
        fc.array(fc.nat(), { minLength: 1, maxLength: 25 }),
        fc.integer({ min: 1, max: 50 }),
        (mc, ks, K) => {
          const { bvh, m, batches } = recordBuild(mc as never);
          const tl = new BuildTimeline(K);
          for (const b of batches) tl.append(b);
          tl.finish();
          checkSeeks(
            tl,
            buildReducer,
            batches,
            ks.map((k) => k % (tl.length + 1)),
          );
          checkSeeks(tl, buildReducer, batches, [tl.length - 1, 0, -1, Math.floor(tl.length / 2), tl.length - 2]);
          const fin = tl.seek(tl.length - 1);
          expect(fin.nodesCreated).toBe(bvh.nodeCount);
          expect(fin.leaves).toBe(m.leaves);
          expect(fin).toEqual(tl.final());
          stepBackToStart(tl, buildReducer);
        },
      ),
      { numRuns: 80 },
    );
  });

  it('ray timeline: seek(k) equals replay from scratch, any order; back to the start; final = the fast path', () => {
    fc.assert(
      fc.property(
        meshCase,
        fc.nat(),
        fc.array(fc.nat(), { minLength: 1, maxLength: 25 }),
        fc.integer({ min: 1, max: 20 }),
        (mc, raySeed, ks, K) => {
          const mesh = randomMesh(mc.seed, mc.n, mc.grid, mc.indexed);
          const bvh = buildBVH(mesh, { strategy: mc.strategy, maxLeafSize: mc.maxLeafSize });
          const [ray] = randomRays(raySeed, 1);
          const { writer, batches } = collectingWriter(16);
          const h: Hit = { t: Infinity, prim: -1, u: 0, v: 0 };
          recordTraversal(bvh, mesh, ray, h, writer, { triangle: mc.triangle });
          writer.flush();
          const tl = new RayTimeline(K);
          for (const b of batches) tl.append(b);
          tl.finish();
          checkSeeks(
            tl,
            rayReducer,
            batches,
            ks.map((k) => k % (tl.length + 1)),
          );
          checkSeeks(tl, rayReducer, batches, [tl.length - 1, -1, 0, tl.length - 1]);
          const fast: Hit = { t: Infinity, prim: -1, u: 0, v: 0 };
          const counters = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
          closestHit(bvh, mesh, ray, fast, { triangle: mc.triangle, counters });
          const fin = tl.seek(tl.length - 1);
          expect(fin.done).toBe(true);
          expect(fin.best?.prim ?? -1).toBe(fast.prim);
          expect(fin.counters).toMatchObject(counters);
          stepBackToStart(tl, rayReducer);
        },
      ),
      { numRuns: 150 },
    );
  });

  it('the stack in the state follows pushes and pops, and the current node is the last one entered', () => {
    const mesh = randomMesh(5, 200, false, true);
    const bvh = buildBVH(mesh, { strategy: 'sah-binned', maxLeafSize: 1 });
    const ray = { ox: -5, oy: 0.1, oz: 0.05, dx: 1, dy: 0, dz: 0.01, tMin: 0, tMax: Infinity };
    const { writer, batches } = collectingWriter(64);
    recordTraversal(bvh, mesh, ray, { t: Infinity, prim: -1, u: 0, v: 0 }, writer);
    writer.flush();
    const tl = new RayTimeline(8);
    for (const b of batches) tl.append(b);
    let maxStack = 0;
    for (let k = 0; k < tl.length; k++) {
      const s = tl.step(1);
      const e = tl.event(k);
      if (e.kind === 'pushed') expect(s.stack[s.stack.length - 1]).toBe(e.node);
      if (e.kind === 'pushed' || e.kind === 'popped') expect(s.stack.length).toBe(e.stackDepth);
      if (e.kind === 'node-entered' || e.kind === 'leaf-entered') expect(s.currentNode).toBe(e.node);
      maxStack = Math.max(maxStack, s.stack.length);
    }
    expect(maxStack).toBeGreaterThan(0);
  });

  it('refuses batches out of order and after the end, with a clear message', () => {
    const { batches } = recordBuild({
      seed: 1,
      n: 50,
      grid: false,
      indexed: true,
      strategy: 'median' as never,
      maxLeafSize: 1,
    });
    expect(batches.length).toBeGreaterThan(2);
    const tl = new BuildTimeline();
    tl.append(batches[0]);
    expect(() => tl.append(batches[2])).toThrow(/starts at \d+ but the timeline holds \d+ events/);
    tl.finish();
    expect(() => tl.append(batches[1])).toThrow(/complete/);
    expect(() => tl.event(tl.length)).toThrow(/outside/);
  });

  it('subscribers hear about growth and completion (a player can follow a live stream)', () => {
    const { batches } = recordBuild({
      seed: 2,
      n: 30,
      grid: true,
      indexed: false,
      strategy: 'sah-binned' as never,
      maxLeafSize: 2,
    });
    const tl = new BuildTimeline();
    const lengths: number[] = [];
    const off = tl.subscribe(() => lengths.push(tl.length));
    for (const b of batches) tl.append(b);
    tl.finish();
    off();
    expect(lengths.length).toBe(batches.length + 1);
    expect(lengths[lengths.length - 1]).toBe(tl.length);
    expect(tl.complete).toBe(true);
  });

  it('appending only stores batches; indexing runs in background slices or on demand', async () => {
    const { batches } = recordBuild({
      seed: 3,
      n: 400,
      grid: false,
      indexed: true,
      strategy: 'median' as never,
      maxLeafSize: 1,
    });
    const lazy = new BuildTimeline(64, { background: false });
    for (const b of batches) lazy.append(b);
    expect(lazy.length).toBeGreaterThan(1000);
    expect(lazy.indexed).toBe(0);
    lazy.seek(500);
    expect(lazy.indexed).toBe(501);
    expect(lazy.nodesUpTo(700).count).toBe(lazy.stateAt(700).nodesCreated);
    const eager = new BuildTimeline(64);
    for (const b of batches) eager.append(b);
    expect(eager.indexed).toBe(0);
    for (let i = 0; i < 50 && eager.indexed < eager.length; i++) await new Promise((r) => setTimeout(r, 5));
    expect(eager.indexed).toBe(eager.length);
    expect(eager.state()).toEqual(buildReducer.initial());
    expect(eager.final()).toEqual(lazy.final());
  });
});
