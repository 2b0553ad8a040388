/**
 * Encoding of the proximity queries' step events (src/app/proximity-events.ts) in the event batches of
 * event-codec.ts, kinds 30..49, and the recorders that write them: the core's CollideRecorder, CullRecorder and
 * NearestRecorder implemented over one EventWriter (no object per event).
 *
 *   kind                       a         b         c          d          e          x          y        z
 *   pair-tested           30   nodeA     nodeB     overlap
 *   pair-split            31   nodeA     nodeB     side (0 A, 1 B)
 *   leaf-pair             32   nodeA     nodeB
 *   triangle-pair-tested  33   primA     primB     hit
 *   collide-done          34   pairs     boxPairs  triPairs   earlyOut
 *   node-classified       40   node      parent    verdict    plane      triangles
 *   cull-triangle-tested  41   node      prim      visible    plane
 *   cull-done             42   visible   nodes     triangles
 *   near-box-tested       45   node      parent    within                          distance   radius
 *   near-pruned           46   node      skipped                                   distance   radius
 *   near-leaf-entered     47   node      first     count
 *   near-triangle-tested  48   node      prim                                      distance
 *   radius-shrunk         43   prim                                                extraOff   radius
 *                              (the closest point so far, x y z, in the extra pool)
 *   near-done             49   prim      boxTests  triTests   found                distance
 */
import type { CullVerdict, ProximityEvent } from '../app/proximity-events';
import type { CollideRecorder, CullRecorder, NearestRecorder } from '../core/record/query-recorders';
import type { EventBatch, EventWriter } from './event-codec';

export const K_PAIR_TESTED = 30;
export const K_PAIR_SPLIT = 31;
export const K_LEAF_PAIR = 32;
export const K_TRIANGLE_PAIR_TESTED = 33;
export const K_COLLIDE_DONE = 34;
export const K_NODE_CLASSIFIED = 40;
export const K_CULL_TRIANGLE_TESTED = 41;
export const K_CULL_DONE = 42;
export const K_RADIUS_SHRUNK = 43;
export const K_NEAR_BOX_TESTED = 45;
export const K_NEAR_PRUNED = 46;
export const K_NEAR_LEAF_ENTERED = 47;
export const K_NEAR_TRIANGLE_TESTED = 48;
export const K_NEAR_DONE = 49;

const VERDICTS: readonly CullVerdict[] = ['inside', 'outside', 'straddling'];

/** True for the kinds of this file. */
export function isProximityKind(kind: number): boolean {
  return kind >= 30 && kind < 50;
}

export function collideRecorder(w: EventWriter): CollideRecorder {
  return {
    pairTested: (a, b, overlap) => w.raw(K_PAIR_TESTED, a, b, overlap ? 1 : 0, 0, 0, 0, 0, 0),
    pairSplit: (a, b, side) => w.raw(K_PAIR_SPLIT, a, b, side, 0, 0, 0, 0, 0),
    leafPair: (a, b) => w.raw(K_LEAF_PAIR, a, b, 0, 0, 0, 0, 0, 0),
    trianglePairTested: (a, b, hit) => w.raw(K_TRIANGLE_PAIR_TESTED, a, b, hit ? 1 : 0, 0, 0, 0, 0, 0),
    done: (pairs, box, tri, early) => w.raw(K_COLLIDE_DONE, pairs, box, tri, early ? 1 : 0, 0, 0, 0, 0),
  };
}

export function cullRecorder(w: EventWriter): CullRecorder {
  return {
    nodeClassified: (node, parent, verdict, plane, tris) =>
      w.raw(K_NODE_CLASSIFIED, node, parent, verdict, plane, tris, 0, 0, 0),
    triangleTested: (node, prim, visible, plane) =>
      w.raw(K_CULL_TRIANGLE_TESTED, node, prim, visible ? 1 : 0, plane, 0, 0, 0, 0),
    done: (visible, nodes, tris) => w.raw(K_CULL_DONE, visible, nodes, tris, 0, 0, 0, 0, 0),
  };
}

const point = new Float64Array(3);

export function nearestRecorder(w: EventWriter): NearestRecorder {
  return {
    boxTested: (node, parent, distance, radius, within) =>
      w.raw(K_NEAR_BOX_TESTED, node, parent, within ? 1 : 0, 0, 0, distance, radius, 0),
    pruned: (node, distance, radius, tris) => w.raw(K_NEAR_PRUNED, node, tris, 0, 0, 0, distance, radius, 0),
    leafEntered: (node, first, count) => w.raw(K_NEAR_LEAF_ENTERED, node, first, count, 0, 0, 0, 0, 0),
    triangleTested: (node, prim, distance) => w.raw(K_NEAR_TRIANGLE_TESTED, node, prim, 0, 0, 0, distance, 0, 0),
    radiusShrunk: (prim, radius, x, y, z) => {
      point[0] = x;
      point[1] = y;
      point[2] = z;
      w.rawExtra(K_RADIUS_SHRUNK, prim, 0, radius, 0, point, 3);
    },
    done: (prim, distance, box, tri, found) => w.raw(K_NEAR_DONE, prim, box, tri, found, 0, distance, 0, 0),
  };
}

/** Decodes slot i of a batch holding a proximity kind. */
export function decodeProximityEvent(bt: EventBatch, i: number): ProximityEvent {
  const a = bt.a[i];
  const b = bt.b[i];
  const c = bt.c[i];
  switch (bt.kind[i]) {
    case K_PAIR_TESTED:
      return { kind: 'pair-tested', nodeA: a, nodeB: b, overlap: c === 1 };
    case K_PAIR_SPLIT:
      return { kind: 'pair-split', nodeA: a, nodeB: b, side: c === 0 ? 'A' : 'B' };
    case K_LEAF_PAIR:
      return { kind: 'leaf-pair', nodeA: a, nodeB: b };
    case K_TRIANGLE_PAIR_TESTED:
      return { kind: 'triangle-pair-tested', primA: a, primB: b, hit: c === 1 };
    case K_COLLIDE_DONE:
      return { kind: 'collide-done', pairs: a, boxPairTests: b, trianglePairTests: c, earlyOut: bt.d[i] === 1 };
    case K_NODE_CLASSIFIED:
      return { kind: 'node-classified', node: a, parent: b, verdict: VERDICTS[c], plane: bt.d[i], triangles: bt.e[i] };
    case K_CULL_TRIANGLE_TESTED:
      return { kind: 'cull-triangle-tested', node: a, prim: b, visible: c === 1, plane: bt.d[i] };
    case K_CULL_DONE:
      return { kind: 'cull-done', visible: a, nodesClassified: b, trianglesTested: c };
    case K_NEAR_BOX_TESTED:
      return { kind: 'near-box-tested', node: a, parent: b, within: c === 1, distance: bt.x[i], radius: bt.y[i] };
    case K_NEAR_PRUNED:
      return { kind: 'near-pruned', node: a, trianglesSkipped: b, distance: bt.x[i], radius: bt.y[i] };
    case K_NEAR_LEAF_ENTERED:
      return { kind: 'near-leaf-entered', node: a, first: b, count: c };
    case K_NEAR_TRIANGLE_TESTED:
      return { kind: 'near-triangle-tested', node: a, prim: b, distance: bt.x[i] };
    case K_RADIUS_SHRUNK: {
      const o = bt.x[i];
      const ex = bt.extra;
      return { kind: 'radius-shrunk', prim: a, radius: bt.y[i], x: ex[o], y: ex[o + 1], z: ex[o + 2] };
    }
    case K_NEAR_DONE:
      return {
        kind: 'near-done',
        prim: a,
        boxTests: b,
        triangleTests: c,
        found: bt.d[i],
        distance: bt.x[i],
      };
    default:
      throw new Error(`event kind ${bt.kind[i]} at slot ${i} of batch ${bt.first} is not a proximity event`);
  }
}
