/**
 * Recorded builds describe the tree the fast path builds: for every builder on random meshes, building with the
 * event writer as recorder yields a byte-identical tree, and the build timeline's final state (nodes created with
 * bounds, ranges, leaves, split axes) equals that tree. SAH splits report the candidates they chose from.
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { buildBVH, computeMetrics, isLeaf, primCount, firstPrim, splitAxis, NODE_WORDS } from '../../src/core';
import { f32Down, f32Up } from '../../src/core/build/common';
import { BuildTimeline } from '../../src/app/build-timeline';
import { decodeBatch } from '../../src/worker/event-codec';
import type { BuildEvent } from '../../src/app/events';
import { collectingWriter, meshCase, randomMesh } from './record-fixtures';

describe('recorded builds equal the fast path', () => {
  it('same tree with and without the recorder; the timeline reconstructs it', () => {
    fc.assert(
      fc.property(meshCase, fc.integer({ min: 2, max: 32 }), (mc, bins) => {
        const mesh = randomMesh(mc.seed, mc.n, mc.grid, mc.indexed);
        const options = { strategy: mc.strategy, maxLeafSize: mc.maxLeafSize, bins };
        const fast = buildBVH(mesh, options);
        const { writer, batches } = collectingWriter(128);
        const recorded = buildBVH(mesh, { ...options, recorder: writer });
        const m = computeMetrics(recorded);
        writer.buildDone(m.nodes, m.leaves, m.maxDepth, m.sahCost, m.triangles);
        writer.flush();
        expect(new Uint8Array(recorded.buffer)).toEqual(new Uint8Array(fast.buffer));
        expect(recorded.primIndices).toEqual(fast.primIndices);

        const tl = new BuildTimeline(32);
        for (const b of batches) tl.append(b);
        tl.finish();
        const s = tl.seek(tl.length - 1);
        expect(s.nodesCreated).toBe(fast.nodeCount);
        expect(s.leaves).toBe(m.leaves);
        expect(s.maxDepth).toBe(m.maxDepth);
        expect(tl.doneOf(s)).toMatchObject({ nodes: fast.nodeCount, leaves: m.leaves });
        const nodes = tl.nodes;
        const seen = new Set<number>();
        const box = new Float64Array(6);
        for (let k = 0; k < nodes.count; k++) {
          const id = nodes.id(k);
          nodes.bounds(k, box);
          seen.add(id);
          // Bounds: the builder's exact box, which the tree stores rounded outward to f32 (+0 and -0 alike).
          for (let w = 0; w < 3; w++) {
            expect(fast.f32[id * NODE_WORDS + w] + 0).toBe(f32Down(box[w]) + 0);
            expect(fast.f32[id * NODE_WORDS + 3 + w] + 0).toBe(f32Up(box[3 + w]) + 0);
          }
          expect(nodes.isLeafAt(k, s.step)).toBe(isLeaf(fast.u32, id));
          if (isLeaf(fast.u32, id)) {
            expect(nodes.first(k)).toBe(firstPrim(fast.u32, id));
            expect(nodes.primCount(k)).toBe(primCount(fast.u32, id));
          }
          if (nodes.parent(k) >= 0) expect(nodes.depth(k)).toBe(nodes.depth(nodes.orderOf(nodes.parent(k))) + 1);
          else expect(k).toBe(0);
        }
        expect(seen.size).toBe(fast.nodeCount);

        const events = batches.flatMap(decodeBatch) as BuildEvent[];
        const splits = events.filter((e) => e.kind === 'split-chosen');
        expect(splits.length).toBe(m.nodes - m.leaves);
        for (const e of splits) {
          if (e.kind !== 'split-chosen') continue;
          expect(isLeaf(fast.u32, e.node)).toBe(false);
          expect(e.axis).toBe(splitAxis(fast.u32, e.node));
          if (e.split === 'sah') {
            // The chosen cost is the smallest candidate cost evaluated at that node.
            const cands = events.filter((c) => c.kind === 'split-candidates' && c.node === e.node);
            expect(cands.length).toBeGreaterThan(0);
            let min = Infinity;
            let reported = 0;
            for (const c of cands) {
              if (c.kind !== 'split-candidates') continue;
              reported += c.costs.length;
              for (const v of c.costs) min = Math.min(min, v);
            }
            const tol = 1e-9 * Math.max(1, Math.abs(min));
            // Never worse than a reported candidate; equal to the best one unless the builder thinned the list
            // (sah-sweep reports at most 64 positions per axis of a big node: 3 * 64 in all).
            expect(e.cost).toBeLessThanOrEqual(min + tol);
            const created = events.find((c) => c.kind === 'node-created' && c.node === e.node);
            const count = created && created.kind === 'node-created' ? created.count : 0;
            if (mc.strategy !== 'sah-sweep' || count - 1 <= 64) expect(Math.abs(e.cost - min)).toBeLessThanOrEqual(tol);
            else expect(reported).toBeLessThanOrEqual(3 * 65);
          }
        }
      }),
      { numRuns: 150 },
    );
  });

  it('events come in build order: a node is created before its split or leaf, its parent before it', () => {
    const mesh = randomMesh(11, 400, false, true);
    for (const strategy of ['median', 'sah-binned', 'sah-sweep', 'lbvh'] as const) {
      const { writer, batches } = collectingWriter(1000);
      buildBVH(mesh, { strategy, recorder: writer });
      writer.flush();
      const created = new Set<number>();
      for (const e of batches.flatMap(decodeBatch) as BuildEvent[]) {
        if (e.kind === 'node-created') {
          if (e.parent >= 0) expect(created.has(e.parent)).toBe(true);
          created.add(e.node);
        } else if ('node' in e) expect(created.has(e.node)).toBe(true);
      }
    }
  });
});
