/**
 * The build timeline: what the view shows at each step of a recorded build — the nodes created so far (with
 * bounds, parent, depth, primitive range), the current node, the last split and the SAH candidates evaluated at the
 * current node — computed by the generic Timeline (timeline.ts) from the build event stream.
 *
 * Per-node facts never change once a node exists, so they are read from the node-created events through an index
 * by creation order (BuildNodes, filled when the timeline indexes the events: in the background, or on demand); a state only says how many nodes exist (`nodesCreated`) plus a few scalars, which
 * keeps checkpoints tiny even for the 871k-triangle dragon (about 3 million events).
 */
import type { BuildEvent } from './events';
import { Timeline, type StepReducer, type TimelineOptions } from './timeline';
import {
  K_BUILD_DONE,
  K_LEAF_MADE,
  K_NODE_CREATED,
  K_SPLIT_CANDIDATES,
  K_SPLIT_CHOSEN,
  type EventBatch,
} from '../worker/event-codec';

export type SplitChosenEvent = Extract<BuildEvent, { kind: 'split-chosen' }>;
export type SplitCandidatesEvent = Extract<BuildEvent, { kind: 'split-candidates' }>;
export type BuildDoneEvent = Extract<BuildEvent, { kind: 'build-done' }>;

export interface BuildStepState {
  /** Index of the last applied event (-1 at the start). */
  step: number;
  /** Nodes created so far: BuildNodes entries 0 .. nodesCreated - 1 (creation order). */
  nodesCreated: number;
  leaves: number;
  /** The node being worked on (the last one created), -1 at the start. */
  currentNode: number;
  currentDepth: number;
  maxDepth: number;
  /** Event index of the last split-chosen event, -1 if none yet. */
  lastSplit: number;
  /** Event indices of the split-candidates events of the current node (one per axis evaluated). */
  candidates: number[];
  /** Event index of build-done, -1 until the end. */
  done: number;
}

/**
 * Per-node facts in creation order. They live in the node-created events themselves; this index only records where
 * (batch, slot) each node's event is, so a 600k-node build adds 12 bytes per node on the page and nothing is copied.
 * k = creation order (0 = root); node ids are the tree's node indices.
 */
export class BuildNodes {
  count = 0;
  private batches: EventBatch[] = [];
  private batchOf = new Int32Array(1024);
  private slotOf = new Int32Array(1024);
  /** Event index at which the k-th node became a leaf (-1: inner or not decided yet). */
  private leafAt = new Int32Array(1024);
  /** Creation order + 1 of node id (0: not created), so fresh zeroed arrays need no filling. */
  private orderById = new Int32Array(1024);

  /** Sizes the index once for a build of `triangles` triangles (at most 2n - 1 nodes), so it never regrows. */
  reserve(nodes: number): void {
    if (nodes <= this.batchOf.length) return;
    const grow = (a: Int32Array) => {
      const b = new Int32Array(nodes);
      b.set(a);
      return b;
    };
    this.batchOf = grow(this.batchOf);
    this.slotOf = grow(this.slotOf);
    this.leafAt = grow(this.leafAt);
    this.orderById = grow(this.orderById);
  }

  add(batch: EventBatch, slot: number): void {
    const k = this.count;
    if (k === this.batchOf.length) this.reserve(2 * k);
    const id = batch.a[slot];
    if (id >= this.orderById.length) this.reserve(Math.max(2 * this.orderById.length, id + 1));
    let bi = this.batches.length - 1;
    if (bi < 0 || this.batches[bi] !== batch) {
      this.batches.push(batch);
      bi++;
    }
    this.batchOf[k] = bi;
    this.slotOf[k] = slot;
    this.leafAt[k] = -1;
    this.orderById[id] = k + 1;
    this.count = k + 1;
  }

  markLeaf(id: number, step: number): boolean {
    const k = id >= 0 && id < this.orderById.length ? this.orderById[id] - 1 : -1;
    if (k < 0) return false;
    this.leafAt[k] = step;
    return true;
  }

  private col(k: number, c: 'a' | 'b' | 'c' | 'd' | 'e'): number {
    if (!(k >= 0 && k < this.count)) throw new RangeError(`node ${k} (creation order) is not created yet`);
    return this.batches[this.batchOf[k]][c][this.slotOf[k]];
  }
  /** Node id (tree node index) of the k-th node created. */
  id(k: number): number {
    return this.col(k, 'a');
  }
  /** Parent node id (-1 for the root). */
  parent(k: number): number {
    return this.col(k, 'b');
  }
  depth(k: number): number {
    return this.col(k, 'c');
  }
  /** First primitive of the node's range (offset into primIndices). */
  first(k: number): number {
    return this.col(k, 'd');
  }
  /** Number of primitives under the node. */
  primCount(k: number): number {
    return this.col(k, 'e');
  }
  /** The builder's exact bounds (min xyz, max xyz; f64, before the tree's f32 outward rounding) into `out`. */
  bounds(k: number, out: Float64Array | number[] = new Float64Array(6)): Float64Array | number[] {
    if (!(k >= 0 && k < this.count)) throw new RangeError(`node ${k} (creation order) is not created yet`);
    const b = this.batches[this.batchOf[k]];
    const o = b.x[this.slotOf[k]];
    for (let w = 0; w < 6; w++) out[w] = b.extra[o + w];
    return out;
  }
  /** Creation order of a node id, or -1. */
  orderOf(id: number): number {
    return id >= 0 && id < this.orderById.length ? this.orderById[id] - 1 : -1;
  }
  /** True when the k-th node created is a leaf as of `step`. */
  isLeafAt(k: number, step: number): boolean {
    const s = this.leafAt[k];
    return s >= 0 && s <= step;
  }
}

export const buildReducer: StepReducer<BuildStepState> = {
  initial: () => ({
    step: -1,
    nodesCreated: 0,
    leaves: 0,
    currentNode: -1,
    currentDepth: -1,
    maxDepth: 0,
    lastSplit: -1,
    candidates: [],
    done: -1,
  }),
  clone: (s) => ({ ...s, candidates: s.candidates.slice() }),
  apply(s, b: EventBatch, i, index) {
    s.step = index;
    switch (b.kind[i]) {
      case K_NODE_CREATED: {
        s.nodesCreated++;
        s.currentNode = b.a[i];
        const d = b.c[i];
        s.currentDepth = d;
        if (d > s.maxDepth) s.maxDepth = d;
        if (s.candidates.length > 0) s.candidates = [];
        break;
      }
      case K_SPLIT_CANDIDATES:
        s.candidates.push(index);
        break;
      case K_SPLIT_CHOSEN:
        s.lastSplit = index;
        break;
      case K_LEAF_MADE:
        s.leaves++;
        break;
      case K_BUILD_DONE:
        s.done = index;
        s.currentNode = -1;
        break;
      default:
        throw new Error(`event ${index} (kind ${b.kind[i]}) is not a build event`);
    }
  },
};

/** A build timeline with per-node facts. */
export class BuildTimeline extends Timeline<BuildStepState> {
  readonly nodes: BuildNodes;

  constructor(checkpointEvery = 1024, options: TimelineOptions = {}) {
    const nodes = new BuildNodes();
    super(
      buildReducer,
      checkpointEvery,
      (b, i, index) => {
        const k = b.kind[i];
        if (k === K_NODE_CREATED) {
          if (nodes.count === 0) nodes.reserve(Math.max(1, 2 * b.e[i] - 1));
          nodes.add(b, i);
        } else if (k === K_LEAF_MADE && !nodes.markLeaf(b.a[i], index)) {
          throw new Error(`event ${index}: leaf-made for unknown node ${b.a[i]}`);
        }
      },
      options,
    );
    this.nodes = nodes;
  }

  /** Per-node facts known so far: complete up to the cursor (indexes on demand up to `step` when asked). */
  nodesUpTo(step: number): BuildNodes {
    this.ensureIndexed(step);
    return this.nodes;
  }

  /** The decoded last split of a state (null if none yet). */
  lastSplitOf(s: BuildStepState): SplitChosenEvent | null {
    return s.lastSplit < 0 ? null : (this.event(s.lastSplit) as SplitChosenEvent);
  }
  /** The decoded candidate lists of a state's current node. */
  candidatesOf(s: BuildStepState): SplitCandidatesEvent[] {
    return s.candidates.map((k) => this.event(k) as SplitCandidatesEvent);
  }
  /** The decoded build-done event (null until the build finished at this state). */
  doneOf(s: BuildStepState): BuildDoneEvent | null {
    return s.done < 0 ? null : (this.event(s.done) as BuildDoneEvent);
  }
}
