/**
 * The compact encoding of step events (src/app/events.ts): struct-of-arrays typed arrays in batches.
 *
 * One batch holds up to `capacity` events in ONE ArrayBuffer (transferred to the page, never copied), laid out as
 * columns: x, y, z (f64), a, b, c, d, e (i32), kind (u8) — 45 bytes per event — plus a side pool of f64 (`extra`,
 * its own transferred buffer) for variable-length payloads: node bounds (6) and SAH candidate lists (2n).
 * Column meaning per kind is in the table below; `decodeEvent` turns one slot back into a typed event object.
 *
 *   kind                      a          b          c           d           e           x          y       z
 *   node-created         0    node       parent     depth       first       count       extraOff
 *   split-candidates     1    node       axis       n                                   extraOff
 *   split-chosen         2    node       axis       splitKind                           position   cost    leafCost
 *   leaf-made            3    node       first      count       depth
 *   build-done           4    nodes      leaves     maxDepth    triangles               sahCost
 *   box-tested          10    node       parent     hit                                 tEnter     tExit
 *   child-order         11    node       first      second
 *   pushed / popped  12/13    node       stackDepth
 *   pruned              14    node       reason     skipped
 *   node-entered        15    node       stackDepth
 *   leaf-entered        16    node       first      count
 *   triangle-tested     17    node       prim       hit                                 t
 *   closest-hit-impr.   18    prim                                                      t          u       v
 *   done                19    flags      prim       boxTests    triTests    nodes       t          u       v
 *                             (flags: 1 = hit, 2 = any-hit query)
 *
 * EventWriter implements both recorder interfaces (core BuildRecorder, core/record TraversalRecorder), so the
 * instrumented core code writes straight into the columns: no object per event in the worker.
 */
import type { BuildEvent, PruneReason, SplitKindName, StepEvent, TraversalEvent } from '../app/events';
import type { TraversalRecorder } from '../core/record/recorder';
import type { BuildRecorder, SplitKind } from '../core/types';

export const K_NODE_CREATED = 0;
export const K_SPLIT_CANDIDATES = 1;
export const K_SPLIT_CHOSEN = 2;
export const K_LEAF_MADE = 3;
export const K_BUILD_DONE = 4;
export const K_BOX_TESTED = 10;
export const K_CHILD_ORDER = 11;
export const K_PUSHED = 12;
export const K_POPPED = 13;
export const K_PRUNED = 14;
export const K_NODE_ENTERED = 15;
export const K_LEAF_ENTERED = 16;
export const K_TRIANGLE_TESTED = 17;
export const K_CLOSEST_HIT_IMPROVED = 18;
export const K_DONE = 19;

export const SPLIT_KINDS: readonly SplitKindName[] = ['sah', 'median', 'morton', 'fallback-median'];
const PRUNE_REASONS: readonly PruneReason[] = ['missed', 'beyond-closest-hit'];

export const BYTES_PER_EVENT = 45;

/** One batch of encoded events, as views over its two buffers. */
export interface EventBatch {
  /** Global index of this batch's first event in its stream. */
  first: number;
  count: number;
  capacity: number;
  kind: Uint8Array;
  a: Int32Array;
  b: Int32Array;
  c: Int32Array;
  d: Int32Array;
  e: Int32Array;
  x: Float64Array;
  y: Float64Array;
  z: Float64Array;
  extra: Float64Array;
  extraCount: number;
}

/** What crosses the worker boundary: the two buffers (transferred) and the sizes. */
export interface WireBatch {
  first: number;
  count: number;
  capacity: number;
  buffer: ArrayBuffer;
  extra: ArrayBuffer;
  extraCount: number;
}

function viewBatch(
  buffer: ArrayBuffer,
  capacity: number,
  extra: Float64Array,
  first: number,
  count: number,
  extraCount: number,
): EventBatch {
  const C = capacity;
  return {
    first,
    count,
    capacity,
    x: new Float64Array(buffer, 0, C),
    y: new Float64Array(buffer, 8 * C, C),
    z: new Float64Array(buffer, 16 * C, C),
    a: new Int32Array(buffer, 24 * C, C),
    b: new Int32Array(buffer, 28 * C, C),
    c: new Int32Array(buffer, 32 * C, C),
    d: new Int32Array(buffer, 36 * C, C),
    e: new Int32Array(buffer, 40 * C, C),
    kind: new Uint8Array(buffer, 44 * C, C),
    extra,
    extraCount,
  };
}

export function allocBatch(capacity: number, extraCapacity: number, first: number): EventBatch {
  return viewBatch(new ArrayBuffer(BYTES_PER_EVENT * capacity), capacity, new Float64Array(extraCapacity), first, 0, 0);
}

export function toWire(batch: EventBatch): WireBatch {
  return {
    first: batch.first,
    count: batch.count,
    capacity: batch.capacity,
    buffer: batch.x.buffer as ArrayBuffer,
    extra: batch.extra.buffer as ArrayBuffer,
    extraCount: batch.extraCount,
  };
}

export function wireTransferables(w: WireBatch): Transferable[] {
  return w.buffer === w.extra ? [w.buffer] : [w.buffer, w.extra];
}

export function fromWire(w: WireBatch): EventBatch {
  if (w.buffer.byteLength !== BYTES_PER_EVENT * w.capacity) {
    throw new Error(`event batch buffer holds ${w.buffer.byteLength} bytes, expected ${BYTES_PER_EVENT * w.capacity}`);
  }
  return viewBatch(w.buffer, w.capacity, new Float64Array(w.extra), w.first, w.count, w.extraCount);
}

const MIN_BATCH = 1024;

/**
 * Writes events into batches; hands each full batch to `onBatch` (which typically transfers it to the page) and
 * starts a new one. Batches start small and double up to `maxBatch`, so a 50-event ray costs one small buffer and
 * a 3-million-event build streams in large ones. Call `flush()` at the end.
 */
export class EventWriter implements BuildRecorder, TraversalRecorder {
  private batch: EventBatch;
  private n = 0;
  private total = 0;
  private nextCapacity: number;
  /** Extra-pool floats the next batch starts with: what the previous batch needed, so builds rarely regrow it. */
  private extraHint = 64;

  constructor(
    private readonly onBatch: (batch: EventBatch) => void,
    private readonly maxBatch = 65536,
  ) {
    this.nextCapacity = Math.min(MIN_BATCH, maxBatch);
    this.batch = this.newBatch();
  }

  /** Events written so far (flushed or not). */
  get eventCount(): number {
    return this.total + this.n;
  }

  private newBatch(): EventBatch {
    const cap = this.nextCapacity;
    this.nextCapacity = Math.min(cap * 2, this.maxBatch);
    return allocBatch(cap, this.extraHint, this.total);
  }

  /** Sends the current batch if it holds events. */
  flush(): void {
    if (this.n === 0) return;
    const b = this.batch;
    b.count = this.n;
    this.extraHint = Math.max(64, Math.ceil((b.extraCount / b.capacity) * this.nextCapacity * 1.1));
    this.total += this.n;
    this.n = 0;
    this.batch = this.newBatch();
    this.onBatch(b);
  }

  private slot(kind: number): number {
    if (this.n === this.batch.capacity) this.flush();
    const i = this.n++;
    this.batch.kind[i] = kind;
    return i;
  }

  /** Reserves `len` floats in the extra pool of the current batch (after slot()), returning the offset. */
  private reserveExtra(len: number): number {
    const b = this.batch;
    const off = b.extraCount;
    if (off + len > b.extra.length) {
      let cap = b.extra.length * 2;
      while (cap < off + len) cap *= 2;
      const grown = new Float64Array(cap);
      grown.set(b.extra.subarray(0, off));
      b.extra = grown;
    }
    b.extraCount = off + len;
    return off;
  }

  /**
   * One event of any kind with its columns given directly: for encoders outside this file (the proximity queries'
   * recorders in proximity-events.ts), so their kinds need no method here.
   */
  raw(kind: number, a: number, b: number, c: number, d: number, e: number, x: number, y: number, z: number): void {
    const i = this.slot(kind);
    const bt = this.batch;
    bt.a[i] = a;
    bt.b[i] = b;
    bt.c[i] = c;
    bt.d[i] = d;
    bt.e[i] = e;
    bt.x[i] = x;
    bt.y[i] = y;
    bt.z[i] = z;
  }

  /** Like raw, with `n` doubles of `values` in the extra pool; column x holds their offset. */
  rawExtra(kind: number, a: number, b: number, y: number, z: number, values: ArrayLike<number>, n: number): void {
    const i = this.slot(kind);
    const bt = this.batch;
    bt.a[i] = a;
    bt.b[i] = b;
    bt.y[i] = y;
    bt.z[i] = z;
    const off = this.reserveExtra(n);
    const ex = bt.extra;
    for (let k = 0; k < n; k++) ex[off + k] = values[k];
    bt.x[i] = off;
  }

  // ---- BuildRecorder ----
  nodeCreated(
    node: number,
    parent: number,
    depth: number,
    bounds: ArrayLike<number>,
    first: number,
    count: number,
  ): void {
    const i = this.slot(K_NODE_CREATED);
    const b = this.batch;
    b.a[i] = node;
    b.b[i] = parent;
    b.c[i] = depth;
    b.d[i] = first;
    b.e[i] = count;
    const off = this.reserveExtra(6);
    const ex = b.extra;
    for (let k = 0; k < 6; k++) ex[off + k] = bounds[k];
    b.x[i] = off;
  }

  splitCandidates(node: number, axis: number, positions: ArrayLike<number>, costs: ArrayLike<number>, n: number): void {
    const i = this.slot(K_SPLIT_CANDIDATES);
    const b = this.batch;
    b.a[i] = node;
    b.b[i] = axis;
    b.c[i] = n;
    const off = this.reserveExtra(2 * n);
    const ex = b.extra;
    for (let k = 0; k < n; k++) {
      ex[off + k] = positions[k];
      ex[off + n + k] = costs[k];
    }
    b.x[i] = off;
  }

  splitChosen(node: number, axis: number, position: number, cost: number, leafCost: number, kind: SplitKind): void {
    const i = this.slot(K_SPLIT_CHOSEN);
    const b = this.batch;
    b.a[i] = node;
    b.b[i] = axis;
    b.c[i] = kind === 'sah' ? 0 : kind === 'median' ? 1 : kind === 'morton' ? 2 : 3;
    b.x[i] = position;
    b.y[i] = cost;
    b.z[i] = leafCost;
  }

  leafMade(node: number, first: number, count: number, depth: number): void {
    const i = this.slot(K_LEAF_MADE);
    const b = this.batch;
    b.a[i] = node;
    b.b[i] = first;
    b.c[i] = count;
    b.d[i] = depth;
  }

  buildDone(nodes: number, leaves: number, maxDepth: number, sahCost: number, triangles: number): void {
    const i = this.slot(K_BUILD_DONE);
    const b = this.batch;
    b.a[i] = nodes;
    b.b[i] = leaves;
    b.c[i] = maxDepth;
    b.d[i] = triangles;
    b.x[i] = sahCost;
  }

  // ---- TraversalRecorder ----
  boxTested(node: number, parent: number, hit: boolean, tEnter: number, tExit: number): void {
    const i = this.slot(K_BOX_TESTED);
    const b = this.batch;
    b.a[i] = node;
    b.b[i] = parent;
    b.c[i] = hit ? 1 : 0;
    b.x[i] = tEnter;
    b.y[i] = tExit;
  }

  childOrder(node: number, first: number, second: number): void {
    this.abc(K_CHILD_ORDER, node, first, second);
  }
  pushed(node: number, stackDepth: number): void {
    this.abc(K_PUSHED, node, stackDepth, 0);
  }
  popped(node: number, stackDepth: number): void {
    this.abc(K_POPPED, node, stackDepth, 0);
  }
  pruned(node: number, reason: number, trianglesSkipped: number): void {
    this.abc(K_PRUNED, node, reason, trianglesSkipped);
  }
  nodeEntered(node: number, stackDepth: number): void {
    this.abc(K_NODE_ENTERED, node, stackDepth, 0);
  }
  leafEntered(node: number, first: number, count: number): void {
    this.abc(K_LEAF_ENTERED, node, first, count);
  }

  private abc(kind: number, a: number, bv: number, c: number): void {
    const i = this.slot(kind);
    const b = this.batch;
    b.a[i] = a;
    b.b[i] = bv;
    b.c[i] = c;
  }

  triangleTested(node: number, prim: number, hit: boolean, t: number): void {
    const i = this.slot(K_TRIANGLE_TESTED);
    const b = this.batch;
    b.a[i] = node;
    b.b[i] = prim;
    b.c[i] = hit ? 1 : 0;
    b.x[i] = t;
  }

  closestHitImproved(prim: number, t: number, u: number, v: number): void {
    const i = this.slot(K_CLOSEST_HIT_IMPROVED);
    const b = this.batch;
    b.a[i] = prim;
    b.x[i] = t;
    b.y[i] = u;
    b.z[i] = v;
  }

  done(
    hit: boolean,
    prim: number,
    t: number,
    u: number,
    v: number,
    anyHit: boolean,
    boxTests: number,
    triangleTests: number,
    nodesVisited: number,
  ): void {
    const i = this.slot(K_DONE);
    const b = this.batch;
    b.a[i] = (hit ? 1 : 0) | (anyHit ? 2 : 0);
    b.b[i] = prim;
    b.c[i] = boxTests;
    b.d[i] = triangleTests;
    b.e[i] = nodesVisited;
    b.x[i] = t;
    b.y[i] = u;
    b.z[i] = v;
  }
}

/** True for kinds of the build stream. */
export function isBuildKind(kind: number): boolean {
  return kind < 10;
}

/** Decodes slot i of a batch into a typed event object. Candidate arrays are views into the batch's pool. */
export function decodeEvent(bt: EventBatch, i: number): StepEvent {
  const a = bt.a[i];
  const b = bt.b[i];
  const c = bt.c[i];
  switch (bt.kind[i]) {
    case K_NODE_CREATED: {
      const o = bt.x[i];
      const ex = bt.extra;
      return {
        kind: 'node-created',
        node: a,
        parent: b,
        depth: c,
        first: bt.d[i],
        count: bt.e[i],
        bounds: [ex[o], ex[o + 1], ex[o + 2], ex[o + 3], ex[o + 4], ex[o + 5]],
      };
    }
    case K_SPLIT_CANDIDATES: {
      const o = bt.x[i];
      return {
        kind: 'split-candidates',
        node: a,
        axis: b,
        positions: bt.extra.subarray(o, o + c),
        costs: bt.extra.subarray(o + c, o + 2 * c),
      };
    }
    case K_SPLIT_CHOSEN:
      return {
        kind: 'split-chosen',
        node: a,
        axis: b,
        split: SPLIT_KINDS[c],
        position: bt.x[i],
        cost: bt.y[i],
        leafCost: bt.z[i],
      };
    case K_LEAF_MADE:
      return { kind: 'leaf-made', node: a, first: b, count: c, depth: bt.d[i] };
    case K_BUILD_DONE:
      return { kind: 'build-done', nodes: a, leaves: b, maxDepth: c, triangles: bt.d[i], sahCost: bt.x[i] };
    case K_BOX_TESTED:
      return { kind: 'box-tested', node: a, parent: b, hit: c === 1, tEnter: bt.x[i], tExit: bt.y[i] };
    case K_CHILD_ORDER:
      return { kind: 'child-order', node: a, first: b, second: c };
    case K_PUSHED:
      return { kind: 'pushed', node: a, stackDepth: b };
    case K_POPPED:
      return { kind: 'popped', node: a, stackDepth: b };
    case K_PRUNED:
      return { kind: 'pruned', node: a, reason: PRUNE_REASONS[b], trianglesSkipped: c };
    case K_NODE_ENTERED:
      return { kind: 'node-entered', node: a, stackDepth: b };
    case K_LEAF_ENTERED:
      return { kind: 'leaf-entered', node: a, first: b, count: c };
    case K_TRIANGLE_TESTED:
      return { kind: 'triangle-tested', node: a, prim: b, hit: c === 1, t: bt.x[i] };
    case K_CLOSEST_HIT_IMPROVED:
      return { kind: 'closest-hit-improved', prim: a, t: bt.x[i], u: bt.y[i], v: bt.z[i] };
    case K_DONE:
      return {
        kind: 'done',
        hit: (a & 1) !== 0,
        anyHit: (a & 2) !== 0,
        prim: b,
        boxTests: c,
        triangleTests: bt.d[i],
        nodesVisited: bt.e[i],
        t: bt.x[i],
        u: bt.y[i],
        v: bt.z[i],
      };
    default:
      throw new Error(`unknown event kind ${bt.kind[i]} at slot ${i} of batch ${bt.first}`);
  }
}

/** Decodes a whole batch (tests, narration); the timeline decodes lazily instead. */
export function decodeBatch(bt: EventBatch): StepEvent[] {
  const out: StepEvent[] = new Array(bt.count);
  for (let i = 0; i < bt.count; i++) out[i] = decodeEvent(bt, i);
  return out;
}

/** Writes a decoded event back through the writer (the inverse of decodeEvent; used by round-trip tests). */
export function encodeEvent(w: EventWriter, ev: StepEvent): void {
  switch (ev.kind) {
    case 'node-created':
      return w.nodeCreated(ev.node, ev.parent, ev.depth, ev.bounds, ev.first, ev.count);
    case 'split-candidates':
      return w.splitCandidates(ev.node, ev.axis, ev.positions, ev.costs, ev.positions.length);
    case 'split-chosen':
      return w.splitChosen(ev.node, ev.axis, ev.position, ev.cost, ev.leafCost, ev.split);
    case 'leaf-made':
      return w.leafMade(ev.node, ev.first, ev.count, ev.depth);
    case 'build-done':
      return w.buildDone(ev.nodes, ev.leaves, ev.maxDepth, ev.sahCost, ev.triangles);
    case 'box-tested':
      return w.boxTested(ev.node, ev.parent, ev.hit, ev.tEnter, ev.tExit);
    case 'child-order':
      return w.childOrder(ev.node, ev.first, ev.second);
    case 'pushed':
      return w.pushed(ev.node, ev.stackDepth);
    case 'popped':
      return w.popped(ev.node, ev.stackDepth);
    case 'pruned':
      return w.pruned(ev.node, PRUNE_REASONS.indexOf(ev.reason), ev.trianglesSkipped);
    case 'node-entered':
      return w.nodeEntered(ev.node, ev.stackDepth);
    case 'leaf-entered':
      return w.leafEntered(ev.node, ev.first, ev.count);
    case 'triangle-tested':
      return w.triangleTested(ev.node, ev.prim, ev.hit, ev.t);
    case 'closest-hit-improved':
      return w.closestHitImproved(ev.prim, ev.t, ev.u, ev.v);
    case 'done':
      return w.done(ev.hit, ev.prim, ev.t, ev.u, ev.v, ev.anyHit, ev.boxTests, ev.triangleTests, ev.nodesVisited);
  }
}

export type { BuildEvent, TraversalEvent };
