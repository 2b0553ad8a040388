/**
 * The timeline model: the log of one build's or one ray's step events (as received, encoded batches) plus a step
 * cursor. Seeking to step k gives the state after events 0..k, computed from the nearest checkpoint (a saved state
 * every `checkpointEvery` events, made as events are appended) by applying at most checkpointEvery events — never by
 * re-running the algorithm. Stepping forward by one applies one event to the current state.
 *
 * Appending only stores a batch (the page's message handler stays cheap however fast events stream in); the
 * checkpoints are made by an indexer that runs in short background slices (at most ~6 ms each, so it never makes a
 * long task) or on demand when a seek needs them.
 *
 * Cursor -1 is the start (nothing has happened yet); cursor length - 1 is the end.
 * States returned by state()/seek()/step() are owned by the timeline and change on the next cursor move; use
 * stateAt(k) for an independent copy.
 */
import type { StepEvent } from './events';
import { decodeEvent, type EventBatch } from '../worker/event-codec';

/** How a state evolves: the reducer applies one encoded event (slot i of a batch, global index `index`). */
export interface StepReducer<S> {
  initial(): S;
  apply(state: S, batch: EventBatch, i: number, index: number): void;
  clone(state: S): S;
}

/** Per-append hook for data that does not depend on the cursor (e.g. each node's bounds, known once created). */
export type AppendHook = (batch: EventBatch, i: number, index: number) => void;

export interface TimelineOptions {
  /** Index in background slices after each append (default true where setTimeout exists). */
  background?: boolean;
}

/** Longest background indexing slice, ms. */
const SLICE_MS = 4;

export class Timeline<S> {
  private readonly batches: EventBatch[] = [];
  private readonly starts: number[] = [];
  private total = 0;
  private readonly checkpoints: S[] = [];
  private head: S;
  private cur: S;
  private cursorIndex = -1;
  private finished = false;
  private readonly listeners = new Set<() => void>();
  /** Events applied to `head` (and hooked) so far. */
  private indexedCount = 0;
  private indexBatch = 0;
  private indexSlot = 0;
  private scheduled = false;
  private readonly background: boolean;

  constructor(
    readonly reducer: StepReducer<S>,
    readonly checkpointEvery = 256,
    private readonly onAppend: AppendHook | null = null,
    options: TimelineOptions = {},
  ) {
    if (!(checkpointEvery >= 1)) throw new RangeError('checkpointEvery must be >= 1');
    this.background = options.background ?? typeof setTimeout === 'function';
    this.head = reducer.initial();
    this.checkpoints.push(reducer.clone(this.head));
    this.cur = reducer.initial();
  }

  /** Number of events received so far. */
  get length(): number {
    return this.total;
  }
  get cursor(): number {
    return this.cursorIndex;
  }
  /** True once the stream's last batch arrived. */
  get complete(): boolean {
    return this.finished;
  }

  /** Subscribe to growth and completion (for a player that follows a live stream). Returns an unsubscribe. */
  subscribe(fn: () => void): () => void {
    this.listeners.add(fn);
    return () => this.listeners.delete(fn);
  }

  /** Events already indexed (checkpointed); the rest are indexed in the background or on demand. */
  get indexed(): number {
    return this.indexedCount;
  }

  /** Appends a batch; its first global index must continue the log (batches arrive in order, none lost). */
  append(batch: EventBatch): void {
    if (this.finished) throw new Error('timeline is complete; no more events can be appended');
    if (batch.first !== this.total) {
      throw new Error(`event batch starts at ${batch.first} but the timeline holds ${this.total} events`);
    }
    if (batch.count === 0) return;
    this.batches.push(batch);
    this.starts.push(batch.first);
    this.total += batch.count;
    this.schedule();
    this.emit();
  }

  private schedule(): void {
    if (!this.background || this.scheduled || this.indexedCount >= this.total) return;
    this.scheduled = true;
    setTimeout(() => {
      this.scheduled = false;
      const end = performance.now() + SLICE_MS;
      while (this.indexedCount < this.total && performance.now() < end) {
        this.indexTo(Math.min(this.total, this.indexedCount + 1024) - 1);
      }
      this.schedule();
    }, 0);
  }

  /** Applies events indexed .. k (inclusive) to the head state, making checkpoints and calling the hook. */
  private indexTo(k: number): void {
    const K = this.checkpointEvery;
    const r = this.reducer;
    const hook = this.onAppend;
    const head = this.head;
    let index = this.indexedCount;
    let bi = this.indexBatch;
    let i = this.indexSlot;
    while (index <= k) {
      const b = this.batches[bi];
      const n = Math.min(b.count, i + (k - index) + 1);
      for (; i < n; i++, index++) {
        if (hook !== null) hook(b, i, index);
        r.apply(head, b, i, index);
        if ((index + 1) % K === 0) this.checkpoints.push(r.clone(head));
      }
      if (i === b.count) {
        bi++;
        i = 0;
      }
    }
    this.indexedCount = index;
    this.indexBatch = bi;
    this.indexSlot = i;
  }

  /** Makes sure events 0..k are indexed (per-event hooks run, checkpoints exist). */
  ensureIndexed(k: number): void {
    const kk = Math.min(k, this.total - 1);
    if (kk >= this.indexedCount) this.indexTo(kk);
  }

  /** Indexes everything received so far (synchronously). */
  indexAll(): void {
    if (this.indexedCount < this.total) this.indexTo(this.total - 1);
  }

  /** Marks the log complete. */
  finish(): void {
    this.finished = true;
    this.emit();
  }

  private emit(): void {
    for (const fn of this.listeners) fn();
  }

  private locate(index: number): [number, number] {
    if (!(index >= 0 && index < this.total)) throw new RangeError(`event ${index} is outside 0..${this.total - 1}`);
    const s = this.starts;
    let lo = 0;
    let hi = s.length - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (s[mid] <= index) lo = mid;
      else hi = mid - 1;
    }
    return [lo, index - s[lo]];
  }

  /** The decoded event at a global index. */
  event(index: number): StepEvent {
    const [bi, i] = this.locate(index);
    return decodeEvent(this.batches[bi], i);
  }

  /** Decoded events [from, to). */
  events(from = 0, to = this.total): StepEvent[] {
    const out: StepEvent[] = [];
    for (let k = Math.max(0, from); k < Math.min(to, this.total); k++) out.push(this.event(k));
    return out;
  }

  /** Kind code of an event without decoding it. */
  kindAt(index: number): number {
    const [bi, i] = this.locate(index);
    return this.batches[bi].kind[i];
  }

  private applyRange(state: S, from: number, toInclusive: number): void {
    if (toInclusive < from) return;
    let [bi, i] = this.locate(from);
    let b = this.batches[bi];
    for (let index = from; index <= toInclusive; index++) {
      if (i === b.count) {
        b = this.batches[++bi];
        i = 0;
      }
      this.reducer.apply(state, b, i, index);
      i++;
    }
  }

  /** A fresh state after events 0..k (k = -1: the start), from the nearest checkpoint at or before k. */
  stateAt(k: number): S {
    const kk = this.clampStep(k);
    if (kk >= this.indexedCount) this.indexTo(kk);
    const j = Math.floor((kk + 1) / this.checkpointEvery);
    const s = this.reducer.clone(this.checkpoints[j]);
    this.applyRange(s, j * this.checkpointEvery, kk);
    return s;
  }

  private clampStep(k: number): number {
    if (!Number.isInteger(k)) throw new RangeError(`step ${k} is not an integer`);
    return Math.max(-1, Math.min(k, this.total - 1));
  }

  /** Moves the cursor to step k (clamped to -1 .. length - 1) and returns the state there. */
  seek(k: number): S {
    const kk = this.clampStep(k);
    if (kk >= this.indexedCount) this.indexTo(kk);
    if (kk === this.cursorIndex) return this.cur;
    if (kk > this.cursorIndex && kk - this.cursorIndex <= this.checkpointEvery) {
      this.applyRange(this.cur, this.cursorIndex + 1, kk);
    } else {
      this.cur = this.stateAt(kk);
    }
    this.cursorIndex = kk;
    return this.cur;
  }

  /** Moves the cursor by delta steps (clamped) and returns the state there. */
  step(delta = 1): S {
    return this.seek(this.cursorIndex + delta);
  }

  /** The state at the cursor. */
  state(): S {
    return this.cur;
  }

  /** The state after every event received so far. */
  final(): S {
    this.indexAll();
    return this.reducer.clone(this.head);
  }
}
