/**
 * The proximity queries' step events through the worker's encoding (src/worker/proximity-events.ts): recorded with
 * an EventWriter of tiny batches (so events straddle batches) and decoded, they equal the events a plain recorder
 * builds from the same calls; and the streams agree with the queries' own answers and counters (the pairs are the
 * hit triangle-pair events, the visible set is the accepted subtrees plus visible triangles, the nearest point is the
 * last radius-shrunk event).
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import type { ProximityEvent } from '../../src/app/proximity-events';
import {
  buildBVH,
  collide,
  frustumCull,
  nearestPoint,
  type CollideRecorder,
  type CullRecorder,
  type NearestHit,
  type NearestRecorder,
} from '../../src/core/index';
import { EventWriter, type EventBatch } from '../../src/worker/event-codec';
import {
  collideRecorder,
  cullRecorder,
  decodeProximityEvent,
  nearestRecorder,
} from '../../src/worker/proximity-events';
import { meshArb } from './core-helpers';
import { transformArb } from './proximity-arbs';

const VERDICTS = ['inside', 'outside', 'straddling'] as const;

function plainCollide(out: ProximityEvent[]): CollideRecorder {
  return {
    pairTested: (nodeA, nodeB, overlap) => out.push({ kind: 'pair-tested', nodeA, nodeB, overlap }),
    pairSplit: (nodeA, nodeB, side) => out.push({ kind: 'pair-split', nodeA, nodeB, side: side === 0 ? 'A' : 'B' }),
    leafPair: (nodeA, nodeB) => out.push({ kind: 'leaf-pair', nodeA, nodeB }),
    trianglePairTested: (primA, primB, hit) => out.push({ kind: 'triangle-pair-tested', primA, primB, hit }),
    done: (pairs, boxPairTests, trianglePairTests, earlyOut) =>
      out.push({ kind: 'collide-done', pairs, boxPairTests, trianglePairTests, earlyOut }),
  };
}
function plainCull(out: ProximityEvent[]): CullRecorder {
  return {
    nodeClassified: (node, parent, v, plane, triangles) =>
      out.push({ kind: 'node-classified', node, parent, verdict: VERDICTS[v], plane, triangles }),
    triangleTested: (node, prim, visible, plane) =>
      out.push({ kind: 'cull-triangle-tested', node, prim, visible, plane }),
    done: (visible, nodesClassified, trianglesTested) =>
      out.push({ kind: 'cull-done', visible, nodesClassified, trianglesTested }),
  };
}
function plainNearest(out: ProximityEvent[]): NearestRecorder {
  return {
    boxTested: (node, parent, distance, radius, within) =>
      out.push({ kind: 'near-box-tested', node, parent, distance, radius, within }),
    pruned: (node, distance, radius, trianglesSkipped) =>
      out.push({ kind: 'near-pruned', node, distance, radius, trianglesSkipped }),
    leafEntered: (node, first, count) => out.push({ kind: 'near-leaf-entered', node, first, count }),
    triangleTested: (node, prim, distance) => out.push({ kind: 'near-triangle-tested', node, prim, distance }),
    radiusShrunk: (prim, radius, x, y, z) => out.push({ kind: 'radius-shrunk', prim, radius, x, y, z }),
    done: (prim, distance, boxTests, triangleTests, found) =>
      out.push({ kind: 'near-done', prim, distance, boxTests, triangleTests, found }),
  };
}

function decodeAll(batches: EventBatch[]): ProximityEvent[] {
  const out: ProximityEvent[] = [];
  for (const b of batches) for (let i = 0; i < b.count; i++) out.push(decodeProximityEvent(b, i));
  return out;
}

function writer(): { w: EventWriter; batches: EventBatch[] } {
  const batches: EventBatch[] = [];
  return { w: new EventWriter((b) => batches.push(b), 4), batches };
}

describe('proximity step events round-trip and agree with the answers', () => {
  it('collision', () => {
    fc.assert(
      fc.property(meshArb, meshArb, fc.option(transformArb), (a, b, t) => {
        const ba = buildBVH(a, { maxLeafSize: 2 });
        const bb = buildBVH(b, { maxLeafSize: 2 });
        const plain: ProximityEvent[] = [];
        const pairs = collide(ba, a, bb, b, t, { recorder: plainCollide(plain) });
        const { w, batches } = writer();
        collide(ba, a, bb, b, t, { recorder: collideRecorder(w) });
        w.flush();
        expect(decodeAll(batches)).toEqual(plain);
        const hits = plain.filter((e) => e.kind === 'triangle-pair-tested' && e.hit);
        expect(hits.length).toBe(pairs.length / 2);
      }),
      { numRuns: 100, seed: 2220 },
    );
  });

  it('culling', () => {
    const planes = fc.array(
      fc.tuple(
        fc.integer({ min: -2, max: 2 }),
        fc.integer({ min: -2, max: 2 }),
        fc.integer({ min: -2, max: 2 }),
        fc.integer({ min: -4, max: 4 }),
      ),
      { minLength: 1, maxLength: 6 },
    );
    fc.assert(
      fc.property(meshArb, planes, (m, p) => {
        const bvh = buildBVH(m, { maxLeafSize: 2 });
        const plain: ProximityEvent[] = [];
        const visible = frustumCull(bvh, m, p.flat(), { recorder: plainCull(plain) });
        const { w, batches } = writer();
        frustumCull(bvh, m, p.flat(), { recorder: cullRecorder(w) });
        w.flush();
        expect(decodeAll(batches)).toEqual(plain);
        let n = 0;
        for (const e of plain) {
          if (e.kind === 'node-classified' && e.verdict === 'inside') n += e.triangles;
          if (e.kind === 'cull-triangle-tested' && e.visible) n++;
        }
        expect(n).toBe(visible.length);
      }),
      { numRuns: 100, seed: 2221 },
    );
  });

  it('nearest point', () => {
    const c = fc.double({ min: -6, max: 6, noNaN: true });
    fc.assert(
      fc.property(meshArb, c, c, c, (m, x, y, z) => {
        const bvh = buildBVH(m, { maxLeafSize: 2 });
        const plain: ProximityEvent[] = [];
        const h: NearestHit = { prim: -1, distance: 0, x: 0, y: 0, z: 0 };
        nearestPoint(bvh, m, x, y, z, h, { recorder: plainNearest(plain) });
        const { w, batches } = writer();
        nearestPoint(bvh, m, x, y, z, h, { recorder: nearestRecorder(w) });
        w.flush();
        expect(decodeAll(batches)).toEqual(plain);
        const shrinks = plain.filter((e) => e.kind === 'radius-shrunk');
        const last = shrinks[shrinks.length - 1];
        expect(last).toMatchObject({ prim: h.prim, radius: h.distance, x: h.x, y: h.y, z: h.z });
      }),
      { numRuns: 100, seed: 2222 },
    );
  });
});
