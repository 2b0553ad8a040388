/**
 * Timelines of the proximity queries (collision, frustum culling, nearest point), as ray-timeline.ts is for a ray:
 * what the view, the tree view and the narration show after each recorded step, computed by the generic Timeline
 * (timeline.ts) from the event stream of src/worker/proximity-events.ts. Each state keeps per-node marks as typed
 * arrays (cloned at checkpoints only) and the running counts, which equal the core's counters at the last step.
 */
import type { CullVerdict, ProximityEvent } from './proximity-events';
import { Timeline, type StepReducer } from './timeline';
import type { EventBatch } from '../worker/event-codec';
import {
  decodeProximityEvent,
  K_COLLIDE_DONE,
  K_CULL_DONE,
  K_CULL_TRIANGLE_TESTED,
  K_LEAF_PAIR,
  K_NEAR_BOX_TESTED,
  K_NEAR_DONE,
  K_NEAR_LEAF_ENTERED,
  K_NEAR_PRUNED,
  K_NEAR_TRIANGLE_TESTED,
  K_NODE_CLASSIFIED,
  K_PAIR_SPLIT,
  K_PAIR_TESTED,
  K_RADIUS_SHRUNK,
  K_TRIANGLE_PAIR_TESTED,
} from '../worker/proximity-events';

function fail(index: number, why: string): never {
  throw new Error(`proximity event ${index}: ${why}`);
}

/** A timeline of proximity events: decodes them with the proximity codec. */
export class ProximityTimeline<S> extends Timeline<S> {
  private readonly own: EventBatch[] = [];

  override append(batch: EventBatch): void {
    super.append(batch);
    if (batch.count > 0) this.own.push(batch);
  }

  /** The decoded event at step k. */
  proximityEvent(k: number): ProximityEvent {
    if (!(k >= 0 && k < this.length)) throw new RangeError(`event ${k} is outside 0..${this.length - 1}`);
    for (const b of this.own) if (k < b.first + b.count) return decodeProximityEvent(b, k - b.first);
    throw new RangeError(`event ${k} is missing`);
  }
}

// ---- collision ----

/** Per node marks of a collision state (A's and B's trees). */
export const PAIR_UNTESTED = 0;
/** The node was in a pair whose boxes overlap. */
export const PAIR_OVERLAP = 1;
/** The node was tested only in pairs whose boxes are apart (pruned there). */
export const PAIR_APART = 2;

export interface CollideStepState {
  step: number;
  markA: Uint8Array;
  markB: Uint8Array;
  /** The latest box pair tested. */
  pair: { a: number; b: number; overlap: boolean } | null;
  /** The latest split: the pair and the side whose children are tested. */
  split: { a: number; b: number; side: 'A' | 'B' } | null;
  /** The latest pair of overlapping leaves (its triangle pairs are tested next). */
  leaves: { a: number; b: number } | null;
  /** The latest triangle pair tested. */
  triangles: { a: number; b: number; hit: boolean } | null;
  /** Intersecting triangle pairs found so far, flat [primA, primB, ...]. */
  contacts: number[];
  counters: { boxPairTests: number; overlapping: number; apart: number; trianglePairTests: number; pairs: number };
  done: boolean;
  earlyOut: boolean;
}

export function collideReducer(nodesA: number, nodesB: number): StepReducer<CollideStepState> {
  return {
    initial: () => ({
      step: -1,
      markA: new Uint8Array(nodesA),
      markB: new Uint8Array(nodesB),
      pair: null,
      split: null,
      leaves: null,
      triangles: null,
      contacts: [],
      counters: { boxPairTests: 0, overlapping: 0, apart: 0, trianglePairTests: 0, pairs: 0 },
      done: false,
      earlyOut: false,
    }),
    clone: (s) => ({
      ...s,
      markA: s.markA.slice(),
      markB: s.markB.slice(),
      contacts: s.contacts.slice(),
      counters: { ...s.counters },
    }),
    apply(s, bt, i, index) {
      s.step = index;
      const a = bt.a[i];
      const b = bt.b[i];
      switch (bt.kind[i]) {
        case K_PAIR_TESTED: {
          const overlap = bt.c[i] === 1;
          if (a >= s.markA.length || b >= s.markB.length) fail(index, `pair (${a}, ${b}) names no node`);
          s.counters.boxPairTests++;
          if (overlap) {
            s.counters.overlapping++;
            s.markA[a] = PAIR_OVERLAP;
            s.markB[b] = PAIR_OVERLAP;
          } else {
            s.counters.apart++;
            if (s.markA[a] === PAIR_UNTESTED) s.markA[a] = PAIR_APART;
            if (s.markB[b] === PAIR_UNTESTED) s.markB[b] = PAIR_APART;
          }
          s.pair = { a, b, overlap };
          break;
        }
        case K_PAIR_SPLIT:
          s.split = { a, b, side: bt.c[i] === 0 ? 'A' : 'B' };
          break;
        case K_LEAF_PAIR:
          s.leaves = { a, b };
          break;
        case K_TRIANGLE_PAIR_TESTED: {
          const hit = bt.c[i] === 1;
          s.counters.trianglePairTests++;
          if (hit) {
            s.counters.pairs++;
            s.contacts.push(a, b);
          }
          s.triangles = { a, b, hit };
          break;
        }
        case K_COLLIDE_DONE:
          s.done = true;
          s.earlyOut = bt.d[i] === 1;
          if (bt.b[i] !== s.counters.boxPairTests || bt.c[i] !== s.counters.trianglePairTests) {
            fail(
              index,
              `done counts ${bt.b[i]} / ${bt.c[i]} differ from the steps' ${s.counters.boxPairTests} / ${s.counters.trianglePairTests}`,
            );
          }
          break;
        default:
          fail(index, `kind ${bt.kind[i]} is not a collision event`);
      }
    },
  };
}

// ---- culling ----

export const CULL_MARK_UNTESTED = 0;
export const CULL_MARK_INSIDE = 1;
export const CULL_MARK_OUTSIDE = 2;
export const CULL_MARK_STRADDLING = 3;
const VERDICT_MARK: Record<number, number> = { 0: CULL_MARK_INSIDE, 1: CULL_MARK_OUTSIDE, 2: CULL_MARK_STRADDLING };

export interface CullStepState {
  step: number;
  /** Per node: CULL_MARK_*. */
  verdict: Uint8Array;
  /**
   * Per input-order triangle, when the reducer was given the tree's leaf order (CullLeaves): CULL_TRI_* (kept so
   * far, culled so far, or not decided yet); empty without it.
   */
  tri: Uint8Array;
  /** The latest node classified. */
  node: { node: number; verdict: CullVerdict; plane: number; triangles: number } | null;
  /** The latest triangle box tested at a straddling leaf. */
  triangle: { node: number; prim: number; visible: boolean; plane: number } | null;
  counters: {
    nodesClassified: number;
    inside: number;
    outside: number;
    straddling: number;
    /** Triangles accepted with an inside subtree (no test of their own). */
    trianglesAccepted: number;
    /** Triangles rejected with an outside subtree. */
    trianglesRejected: number;
    /** Triangle boxes tested at straddling leaves, and how many of them were visible. */
    trianglesTested: number;
    trianglesTestedVisible: number;
    /** Triangles kept so far (to be drawn). */
    visible: number;
  };
  done: boolean;
}

const VERDICTS: readonly CullVerdict[] = ['inside', 'outside', 'straddling'];

export const CULL_TRI_UNDECIDED = 0;
export const CULL_TRI_KEPT = 1;
export const CULL_TRI_CULLED = 2;

/**
 * The tree's leaf order, so a step can say which triangles it decided: an inside or outside node decides the
 * triangles under it at once, prims[first[node] .. first[node] + triangles) (a subtree's leaves are contiguous in
 * the depth-first layout, format.ts).
 */
export interface CullLeaves {
  /** Leaf-order slot -> input-order triangle (BVH.primIndices). */
  prims: Uint32Array;
  /** Per node: its subtree's first leaf-order slot. */
  first: Uint32Array;
}

/** Each node's first leaf-order slot (children follow their parent; the left child is node + 1). */
export function subtreeFirstSlots(u32: Uint32Array, nodeCount: number): Uint32Array {
  const first = new Uint32Array(nodeCount);
  for (let i = nodeCount - 1; i >= 0; i--) first[i] = u32[8 * i + 7] >= 4 ? u32[8 * i + 6] : first[i + 1];
  return first;
}

export function cullReducer(nodes: number, leaves?: CullLeaves): StepReducer<CullStepState> {
  const decide = (s: CullStepState, index: number, node: number, tris: number, mark: number) => {
    if (!leaves) return;
    const f = leaves.first[node];
    if (f + tris > leaves.prims.length) fail(index, `node ${node}'s ${tris} triangles run past the leaf order`);
    for (let k = f; k < f + tris; k++) s.tri[leaves.prims[k]] = mark;
  };
  return {
    initial: () => ({
      step: -1,
      verdict: new Uint8Array(nodes),
      tri: new Uint8Array(leaves ? leaves.prims.length : 0),
      node: null,
      triangle: null,
      counters: {
        nodesClassified: 0,
        inside: 0,
        outside: 0,
        straddling: 0,
        trianglesAccepted: 0,
        trianglesRejected: 0,
        trianglesTested: 0,
        trianglesTestedVisible: 0,
        visible: 0,
      },
      done: false,
    }),
    clone: (s) => ({ ...s, verdict: s.verdict.slice(), tri: s.tri.slice(), counters: { ...s.counters } }),
    apply(s, bt, i, index) {
      s.step = index;
      const a = bt.a[i];
      const c = s.counters;
      switch (bt.kind[i]) {
        case K_NODE_CLASSIFIED: {
          const v = bt.c[i];
          const tris = bt.e[i];
          if (a >= s.verdict.length || VERDICT_MARK[v] === undefined) fail(index, `node ${a}, verdict ${v}`);
          s.verdict[a] = VERDICT_MARK[v];
          c.nodesClassified++;
          if (v === 0) {
            c.inside++;
            c.trianglesAccepted += tris;
            c.visible += tris;
            decide(s, index, a, tris, CULL_TRI_KEPT);
          } else if (v === 1) {
            c.outside++;
            c.trianglesRejected += tris;
            decide(s, index, a, tris, CULL_TRI_CULLED);
          } else c.straddling++;
          s.node = { node: a, verdict: VERDICTS[v], plane: bt.d[i], triangles: tris };
          break;
        }
        case K_CULL_TRIANGLE_TESTED: {
          const visible = bt.c[i] === 1;
          c.trianglesTested++;
          if (visible) {
            c.trianglesTestedVisible++;
            c.visible++;
          }
          if (leaves) {
            if (bt.b[i] >= s.tri.length) fail(index, `triangle ${bt.b[i]} is not in the mesh`);
            s.tri[bt.b[i]] = visible ? CULL_TRI_KEPT : CULL_TRI_CULLED;
          }
          s.triangle = { node: a, prim: bt.b[i], visible, plane: bt.d[i] };
          break;
        }
        case K_CULL_DONE:
          s.done = true;
          if (bt.a[i] !== c.visible || bt.b[i] !== c.nodesClassified || bt.c[i] !== c.trianglesTested) {
            fail(index, `done counts differ from the steps' (visible ${bt.a[i]} vs ${c.visible})`);
          }
          break;
        default:
          fail(index, `kind ${bt.kind[i]} is not a culling event`);
      }
    },
  };
}

// ---- nearest point ----

export const NEAR_UNTESTED = 0;
/** Tested and within the radius (to be visited). */
export const NEAR_WITHIN = 1;
/** Pruned: farther than the radius (when tested, or when popped after the radius shrank). */
export const NEAR_PRUNED = 2;
/** A leaf whose triangles were tested. */
export const NEAR_LEAF = 3;

export interface NearestStepState {
  step: number;
  /** Per node: NEAR_*. */
  status: Uint8Array;
  /** The inner node whose children were tested last, or the leaf entered last (-1: none yet / done). */
  current: number;
  /** The search radius now (Infinity before the first triangle). */
  radius: number;
  best: { prim: number; distance: number; point: [number, number, number] } | null;
  /** The latest box tested, prune and triangle tested. */
  box: { node: number; distance: number; within: boolean } | null;
  prune: { node: number; distance: number; radius: number; triangles: number; popped: boolean } | null;
  triangle: { node: number; prim: number; distance: number } | null;
  /** How many times the radius shrank. */
  shrinks: number;
  counters: { boxTests: number; triangleTests: number; pruned: number; trianglesSkipped: number };
  done: boolean;
}

export function nearestReducer(nodes: number): StepReducer<NearestStepState> {
  return {
    initial: () => ({
      step: -1,
      status: new Uint8Array(nodes),
      current: -1,
      radius: Infinity,
      best: null,
      box: null,
      prune: null,
      triangle: null,
      shrinks: 0,
      counters: { boxTests: 0, triangleTests: 0, pruned: 0, trianglesSkipped: 0 },
      done: false,
    }),
    clone: (s) => ({ ...s, status: s.status.slice(), counters: { ...s.counters } }),
    apply(s, bt, i, index) {
      s.step = index;
      const a = bt.a[i];
      const c = s.counters;
      switch (bt.kind[i]) {
        case K_NEAR_BOX_TESTED: {
          const within = bt.c[i] === 1;
          if (a >= s.status.length) fail(index, `node ${a} is not in the tree`);
          c.boxTests++;
          s.status[a] = within ? NEAR_WITHIN : NEAR_PRUNED;
          if (bt.b[i] >= 0) s.current = bt.b[i];
          s.box = { node: a, distance: bt.x[i], within };
          break;
        }
        case K_NEAR_PRUNED: {
          // Pruned when popped: it had been within the radius when tested, and the radius has shrunk since.
          const popped = s.status[a] === NEAR_WITHIN;
          s.status[a] = NEAR_PRUNED;
          c.pruned++;
          c.trianglesSkipped += bt.b[i];
          s.prune = { node: a, distance: bt.x[i], radius: bt.y[i], triangles: bt.b[i], popped };
          break;
        }
        case K_NEAR_LEAF_ENTERED:
          s.status[a] = NEAR_LEAF;
          s.current = a;
          break;
        case K_NEAR_TRIANGLE_TESTED:
          c.triangleTests++;
          s.triangle = { node: a, prim: bt.b[i], distance: bt.x[i] };
          break;
        case K_RADIUS_SHRUNK: {
          const o = bt.x[i];
          const ex = bt.extra;
          s.radius = bt.y[i];
          s.shrinks++;
          s.best = { prim: a, distance: bt.y[i], point: [ex[o], ex[o + 1], ex[o + 2]] };
          break;
        }
        case K_NEAR_DONE:
          s.done = true;
          s.current = -1;
          if (bt.b[i] !== c.boxTests || bt.c[i] !== c.triangleTests) {
            fail(
              index,
              `done counts ${bt.b[i]} / ${bt.c[i]} differ from the steps' ${c.boxTests} / ${c.triangleTests}`,
            );
          }
          break;
        default:
          fail(index, `kind ${bt.kind[i]} is not a nearest-point event`);
      }
    },
  };
}
