/**
 * The build timeline: what the view shows at each step of a recorded build — the nodes created so far (with
 * bounds, parent, depth, primitive range), the current node, the last split and the SAH candidates evaluated at the
 * current node — computed by the generic Timeline (timeline.ts) from the build event stream.
 *
 * Per-node facts never change once a node exists, so they are stored once, at append time, in flat arrays indexed
 * by creation order (BuildNodes); a state only says how many nodes exist (`nodesCreated`) plus a few scalars, which
 * keeps checkpoints tiny even for the 871k-triangle dragon (about 3 million events).
 */
import type { BuildEvent } from './events';
import { Timeline, type StepReducer } from './timeline';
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

/** Per-node facts in creation order (grown as events arrive). */
export class BuildNodes {
  count = 0;
  id = new Int32Array(1024);
  parent = new Int32Array(1024);
  depth = new Int32Array(1024);
  first = new Int32Array(1024);
  primCount = new Int32Array(1024);
  /** 6 f64 per node: min xyz, max xyz (the builder's exact bounds, before f32 outward rounding). */
  bounds = new Float64Array(6 * 1024);
  /** Event index at which the node became a leaf (-1: inner or not yet decided). Indexed by creation order. */
  leafStep = new Int32Array(1024);
  /** Creation order of node id (inverse of `id`), -1 if not created. */
  orderOf = new Int32Array(1024).fill(-1);

  private grow(): void {
    const g = <T extends Int32Array | Float64Array>(a: T): T => {
      const b = new (a.constructor as { new (n: number): T })(a.length * 2);
      b.set(a);
      return b;
    };
    this.id = g(this.id);
    this.parent = g(this.parent);
    this.depth = g(this.depth);
    this.first = g(this.first);
    this.primCount = g(this.primCount);
    this.bounds = g(this.bounds);
    this.leafStep = g(this.leafStep);
  }

  add(id: number, parent: number, depth: number, first: number, count: number, bounds: Float64Array, off: number) {
    if (this.count === this.id.length) this.grow();
    const k = this.count++;
    this.id[k] = id;
    this.parent[k] = parent;
    this.depth[k] = depth;
    this.first[k] = first;
    this.primCount[k] = count;
    this.leafStep[k] = -1;
    for (let w = 0; w < 6; w++) this.bounds[6 * k + w] = bounds[off + w];
    while (id >= this.orderOf.length) {
      const b = new Int32Array(this.orderOf.length * 2).fill(-1);
      b.set(this.orderOf);
      this.orderOf = b;
    }
    this.orderOf[id] = k;
  }

  /** True when the node created k-th is a leaf as of `step`. */
  isLeafAt(k: number, step: number): boolean {
    const s = this.leafStep[k];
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

  constructor(checkpointEvery = 1024) {
    const nodes = new BuildNodes();
    super(buildReducer, checkpointEvery, (b, i, index) => {
      const k = b.kind[i];
      if (k === K_NODE_CREATED) nodes.add(b.a[i], b.b[i], b.c[i], b.d[i], b.e[i], b.extra, b.x[i]);
      else if (k === K_LEAF_MADE) {
        const order = nodes.orderOf[b.a[i]];
        if (order === undefined || order < 0) throw new Error(`event ${index}: leaf-made for unknown node ${b.a[i]}`);
        nodes.leafStep[order] = index;
      }
    });
    this.nodes = nodes;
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
