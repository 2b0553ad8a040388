/**
 * The ray timeline: what the view shows at each step of one recorded traversal — the stack contents, the current
 * node, the visited and pruned nodes, the tested triangles, the best hit so far and the counters — computed by the
 * generic Timeline (timeline.ts) from the traversal event stream (see events.ts for the event order).
 */
import type { PruneReason } from './events';
import { Timeline, type StepReducer, type TimelineOptions } from './timeline';
import {
  K_BOX_TESTED,
  K_CHILD_ORDER,
  K_CLOSEST_HIT_IMPROVED,
  K_DONE,
  K_LEAF_ENTERED,
  K_NODE_ENTERED,
  K_POPPED,
  K_PRUNED,
  K_PUSHED,
  K_TRIANGLE_TESTED,
  type EventBatch,
} from '../worker/event-codec';

export interface TestedTriangle {
  node: number;
  prim: number;
  hit: boolean;
  t: number;
}
export interface PrunedNode {
  node: number;
  reason: PruneReason;
  trianglesSkipped: number;
}
export interface TestedBox {
  node: number;
  hit: boolean;
  tEnter: number;
  tExit: number;
}

export interface RayStepState {
  /** Index of the last applied event (-1 at the start). */
  step: number;
  /** Pending subtrees, bottom first (the top is the last element). */
  stack: number[];
  /** The node being visited (-1 before the root is entered and after the end). */
  currentNode: number;
  /** Nodes visited, in visit order. */
  visited: number[];
  pruned: PrunedNode[];
  /** Boxes tested, in order (the latest last). */
  boxes: TestedBox[];
  tested: TestedTriangle[];
  best: { prim: number; t: number; u: number; v: number } | null;
  counters: { boxTests: number; triangleTests: number; nodesVisited: number; trianglesSkipped: number };
  /** True once the traversal's done event was applied. */
  done: boolean;
}

function fail(index: number, why: string): never {
  throw new Error(`traversal event ${index}: ${why}`);
}

export const rayReducer: StepReducer<RayStepState> = {
  initial: () => ({
    step: -1,
    stack: [],
    currentNode: -1,
    visited: [],
    pruned: [],
    boxes: [],
    tested: [],
    best: null,
    counters: { boxTests: 0, triangleTests: 0, nodesVisited: 0, trianglesSkipped: 0 },
    done: false,
  }),
  clone: (s) => ({
    ...s,
    stack: s.stack.slice(),
    visited: s.visited.slice(),
    pruned: s.pruned.slice(),
    boxes: s.boxes.slice(),
    tested: s.tested.slice(),
    counters: { ...s.counters },
  }),
  apply(s, b: EventBatch, i, index) {
    s.step = index;
    const a = b.a[i];
    switch (b.kind[i]) {
      case K_BOX_TESTED:
        s.counters.boxTests++;
        s.boxes.push({ node: a, hit: b.c[i] === 1, tEnter: b.x[i], tExit: b.y[i] });
        break;
      case K_CHILD_ORDER:
        break;
      case K_PUSHED:
        s.stack.push(a);
        if (s.stack.length !== b.b[i]) fail(index, `stack depth ${b.b[i]} after push, model has ${s.stack.length}`);
        break;
      case K_POPPED: {
        const top = s.stack.pop();
        if (top !== a) fail(index, `popped node ${a} but the stack top is ${String(top)}`);
        break;
      }
      case K_PRUNED:
        s.pruned.push({ node: a, reason: b.b[i] === 0 ? 'missed' : 'beyond-closest-hit', trianglesSkipped: b.c[i] });
        s.counters.trianglesSkipped += b.c[i];
        break;
      case K_NODE_ENTERED:
      case K_LEAF_ENTERED:
        s.currentNode = a;
        s.visited.push(a);
        s.counters.nodesVisited++;
        break;
      case K_TRIANGLE_TESTED:
        s.counters.triangleTests++;
        s.tested.push({ node: a, prim: b.b[i], hit: b.c[i] === 1, t: b.x[i] });
        break;
      case K_CLOSEST_HIT_IMPROVED:
        s.best = { prim: a, t: b.x[i], u: b.y[i], v: b.z[i] };
        break;
      case K_DONE:
        s.done = true;
        s.currentNode = -1;
        // An any-hit query abandons its pending subtrees when it finds a hit.
        s.stack = [];
        break;
      default:
        fail(index, `kind ${b.kind[i]} is not a traversal event`);
    }
  },
};

export class RayTimeline extends Timeline<RayStepState> {
  constructor(checkpointEvery = 64, options: TimelineOptions = {}) {
    super(rayReducer, checkpointEvery, null, options);
  }
}
