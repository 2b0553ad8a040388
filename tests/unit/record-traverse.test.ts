/**
 * The recorded traversal is the fast path's algorithm: on many random meshes and rays, for every builder and both
 * triangle tests, the instrumented traversal (src/core/record/traverse.ts) returns exactly the fast path's hit and
 * counters, its events count exactly those tests, and the ray timeline's final state agrees with them.
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { anyHit, buildBVH, closestHit, type Hit, type TraversalCounters } from '../../src/core';
import { recordTraversal, subtreeTriangleCounts } from '../../src/core/record/traverse';
import { RayTimeline } from '../../src/app/ray-timeline';
import { decodeBatch } from '../../src/worker/event-codec';
import type { TraversalEvent } from '../../src/app/events';
import { collectingWriter, meshCase, randomMesh, randomRays } from './record-fixtures';

const newHit = (): Hit => ({ t: Infinity, prim: -1, u: 0, v: 0 });
const newCounters = (): TraversalCounters => ({ boxTests: 0, triangleTests: 0, nodesVisited: 0 });

describe('recorded traversal equals the fast path', () => {
  it('same hit, same counters, event counts match, for closest-hit queries', () => {
    fc.assert(
      fc.property(meshCase, fc.integer({ min: 0, max: 1e9 }), (mc, raySeed) => {
        const mesh = randomMesh(mc.seed, mc.n, mc.grid, mc.indexed);
        const bvh = buildBVH(mesh, { strategy: mc.strategy, maxLeafSize: mc.maxLeafSize });
        for (const ray of randomRays(raySeed, 12)) {
          const fastHit = newHit();
          const fastC = newCounters();
          const fastOk = closestHit(bvh, mesh, ray, fastHit, { triangle: mc.triangle, counters: fastC });
          const { writer, batches } = collectingWriter();
          const recHit = newHit();
          const recC = newCounters();
          const recOk = recordTraversal(bvh, mesh, ray, recHit, writer, { triangle: mc.triangle, counters: recC });
          writer.flush();
          expect(recOk).toBe(fastOk);
          expect(recHit).toEqual(fastHit);
          expect(recC).toEqual(fastC);

          const events = batches.flatMap(decodeBatch) as TraversalEvent[];
          const count = (k: TraversalEvent['kind']) => events.filter((e) => e.kind === k).length;
          expect(count('box-tested')).toBe(fastC.boxTests);
          expect(count('triangle-tested')).toBe(fastC.triangleTests);
          expect(count('node-entered') + count('leaf-entered')).toBe(fastC.nodesVisited);
          expect(count('pushed')).toBe(count('popped'));
          const done = events[events.length - 1];
          expect(done.kind).toBe('done');
          if (done.kind === 'done') {
            expect(done).toMatchObject({ hit: fastOk, prim: fastHit.prim, t: fastHit.t, ...fastC });
          }
          // The last closest-hit-improved event is the answer.
          const improved = events.filter((e) => e.kind === 'closest-hit-improved');
          if (fastOk) expect(improved[improved.length - 1]).toMatchObject({ prim: fastHit.prim, t: fastHit.t });
          else expect(improved).toHaveLength(0);

          const tl = new RayTimeline(16);
          for (const b of batches) tl.append(b);
          const fin = tl.seek(tl.length - 1);
          expect(fin.done).toBe(true);
          expect(fin.stack).toEqual([]);
          expect(fin.counters).toMatchObject(fastC);
          expect(fin.best ? fin.best.prim : -1).toBe(fastHit.prim);
          if (fin.best) expect(fin.best.t).toBe(fastHit.t);
        }
      }),
      { numRuns: 150 },
    );
  });

  it('same answer and counters for any-hit (shadow) queries', () => {
    fc.assert(
      fc.property(meshCase, fc.integer({ min: 0, max: 1e9 }), (mc, raySeed) => {
        const mesh = randomMesh(mc.seed, mc.n, mc.grid, mc.indexed);
        const bvh = buildBVH(mesh, { strategy: mc.strategy, maxLeafSize: mc.maxLeafSize });
        for (const ray of randomRays(raySeed, 8)) {
          const fastC = newCounters();
          const fast = anyHit(bvh, mesh, ray, { triangle: mc.triangle, counters: fastC });
          const { writer } = collectingWriter();
          const recC = newCounters();
          const rec = recordTraversal(bvh, mesh, ray, newHit(), writer, {
            triangle: mc.triangle,
            counters: recC,
            anyHit: true,
          });
          expect(rec).toBe(fast);
          expect(recC).toEqual(fastC);
        }
      }),
      { numRuns: 80 },
    );
  });

  it('pruned subtrees report the triangles they hold, and every skipped subtree is accounted for', () => {
    const mesh = randomMesh(7, 300, false, true);
    const bvh = buildBVH(mesh, { strategy: 'sah-binned', maxLeafSize: 2 });
    const counts = subtreeTriangleCounts(bvh);
    expect(counts[0]).toBe(300);
    for (const ray of randomRays(3, 40)) {
      const { writer, batches } = collectingWriter(4096);
      recordTraversal(bvh, mesh, ray, newHit(), writer);
      writer.flush();
      const events = batches.flatMap(decodeBatch) as TraversalEvent[];
      const tested = new Set<number>();
      let skipped = 0;
      for (const e of events) {
        if (e.kind === 'pruned') {
          expect(e.trianglesSkipped).toBe(counts[e.node]);
          skipped += e.trianglesSkipped;
        }
        if (e.kind === 'leaf-entered') for (let k = 0; k < e.count; k++) tested.add(e.first + k);
      }
      // Each triangle is either tested in a visited leaf or under exactly one pruned subtree (closest-hit queries
      // without early exit partition the tree).
      expect(tested.size + skipped).toBe(300);
    }
  });

  it('an invalid ray is a miss with zero counts and a single done event', () => {
    const mesh = randomMesh(1, 10, true, true);
    const bvh = buildBVH(mesh);
    const { writer, batches } = collectingWriter();
    const c = newCounters();
    const ok = recordTraversal(
      bvh,
      mesh,
      { ox: 0, oy: 0, oz: 0, dx: 0, dy: 0, dz: 0, tMin: 0, tMax: Infinity },
      newHit(),
      writer,
      {
        counters: c,
      },
    );
    writer.flush();
    expect(ok).toBe(false);
    expect(c).toEqual(newCounters());
    expect(batches.flatMap(decodeBatch).map((e) => e.kind)).toEqual(['done']);
  });
});
