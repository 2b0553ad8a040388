/**
 * The page's side of the worker: sends requests with increasing generation ids, drops every reply, progress report
 * and event batch of a superseded or cancelled generation, and restarts the worker when it throws or dies (the last
 * loaded scene is rebuilt in the new worker, so the page keeps working).
 *
 * Cancelling long work (a scene load or a recorded build) from the page terminates the busy worker and starts a
 * fresh one: the core's builders run synchronously, so terminating is the only way to stop one mid-build.
 */
import { fromWire, type EventBatch } from './event-codec';
import {
  laneOf,
  requestTransferables,
  supersedes,
  type HeatmapRequest,
  type EngineChoice,
  type FromWorker,
  type ProgressPhase,
  type RequestType,
  type ToWorker,
  type TreeStats,
  type WireBuildOptions,
  type WireRay,
  type CompareRequest,
  type RecordRayOptions,
} from './protocol';
import type { MeasureProgress, MeasureRow } from '../core/measure/types';

export type SceneReady = Extract<FromWorker, { type: 'scene-ready' }>;
export type BuildRecorded = Extract<FromWorker, { type: 'build-recorded' }>;
export type RayRecorded = Extract<FromWorker, { type: 'ray-recorded' }>;
export type HeatmapReady = Extract<FromWorker, { type: 'heatmap-ready' }>;
export type CompareDone = Extract<FromWorker, { type: 'compare-done' }>;

/** Streams of a running comparison. */
export interface CompareListener {
  onProgress(p: MeasureProgress): void;
  onRow(row: MeasureRow): void;
}

/**
 * How a comparison was stopped: the worker acknowledged it; it did not within the limit and was restarted; it had
 * finished before the cancel reached the worker; or none was running.
 */
export type CompareStop = 'acknowledged' | 'restarted' | 'finished' | 'idle';

/** How long cancelCompare waits for the worker's acknowledgement before it restarts the worker. */
export const COMPARE_CANCEL_LIMIT_MS = 1000;

export interface WorkerClientEvents {
  onProgress(phase: ProgressPhase, fraction: number): void;
  /** A failure, in words for the user. */
  onError(message: string): void;
  /** Information that is not an error (e.g. engine fallback, worker restarted). */
  onNotice?(message: string): void;
  /** The scene tree's stats again once its traversal entries are laid out (see 'tree-stats' in protocol.ts). */
  onTreeStats?(stats: TreeStats): void;
}

/** The part of Worker the client uses (tests pass an in-process fake). */
export interface WorkerLike {
  postMessage(msg: ToWorker, transfer: Transferable[]): void;
  terminate(): void;
  onmessage: ((e: MessageEvent<FromWorker>) => void) | null;
  onerror: ((e: ErrorEvent) => void) | null;
}

export function spawnModuleWorker(): WorkerLike {
  return new Worker(new URL('./bvh.worker.ts', import.meta.url), { type: 'module', name: 'bvh-worker' }) as WorkerLike;
}

/** Thrown (as a rejection) for a request replaced by a newer one. */
export const SUPERSEDED = 'superseded';
export const CANCELLED = 'cancelled';

export interface BatchInfo {
  stream: 'build' | 'ray';
  /** Worker wall clock (performance.timeOrigin + now) when the batch was posted. */
  sentAt: number;
}

interface Pending {
  gen: number;
  type: RequestType;
  resolve(msg: FromWorker): void;
  reject(e: Error): void;
  onBatch?: (batch: EventBatch, info: BatchInfo) => void;
  compare?: CompareListener;
}

/** How to rebuild the last loaded scene after a restart. */
type Recipe =
  | { type: 'load-scene'; sceneId: string; build: WireBuildOptions; engine?: EngineChoice }
  | { type: 'load-file'; fileName: string; source: Blob | null; build: WireBuildOptions; engine?: EngineChoice };

export class BVHWorkerClient {
  private worker: WorkerLike;
  private gen = 0;
  private readonly pending = new Map<number, Pending>();
  private committed: Recipe | null = null;
  /** Generation of an internal restore request (its reply is not handed to anyone). */
  private restoreGen = -1;
  /** Generation of the latest scene request the page made (its late 'tree-stats' is applied, no older one). */
  private sceneGen = -1;
  /** Number of times the worker was restarted (crash or hard cancel). */
  restarts = 0;
  /** Waiters for the worker's compare-cancelled acknowledgement, by generation. */
  private readonly compareAcks = new Map<number, (how: CompareStop) => void>();

  constructor(
    private readonly events: WorkerClientEvents,
    private readonly spawnWorker: () => WorkerLike = spawnModuleWorker,
  ) {
    this.worker = this.spawn();
  }

  private spawn(): WorkerLike {
    const w = this.spawnWorker();
    w.onmessage = (e: MessageEvent<FromWorker>) => {
      if (w === this.worker) this.receive(e.data);
    };
    w.onerror = (e: ErrorEvent) => {
      e.preventDefault?.();
      if (w !== this.worker) return;
      this.restart(`The BVH worker stopped unexpectedly (${e.message || 'unknown error'}); it has been restarted.`);
    };
    return w;
  }

  /** Terminates the worker, fails everything in flight with `message`, starts a new worker and restores the scene. */
  private restart(message: string | null, rejectWith = message ?? CANCELLED): void {
    this.worker.terminate();
    this.restarts++;
    const inFlight = [...this.pending.values()];
    this.pending.clear();
    for (const p of inFlight) p.reject(new Error(rejectWith));
    if (message) this.events.onError(message);
    this.worker = this.spawn();
    this.restore();
  }

  private restore(): void {
    const r = this.committed;
    if (!r) return;
    const gen = ++this.gen;
    this.restoreGen = gen;
    const done = () => {
      if (this.restoreGen === gen) this.restoreGen = -1;
    };
    const p: Pending = { gen, type: r.type, resolve: done, reject: done };
    this.pending.set(gen, p);
    if (r.type === 'load-scene') {
      this.post({ type: 'load-scene', gen, sceneId: r.sceneId, build: r.build, engine: r.engine });
    } else if (r.source) {
      void r.source.arrayBuffer().then((bytes) => {
        if (this.pending.get(gen) === p) {
          this.post({ type: 'load-file', gen, fileName: r.fileName, bytes, build: r.build, engine: r.engine });
        }
      });
    } else {
      // The bytes were transferred to the dead worker and no Blob was given to re-read them.
      this.pending.delete(gen);
      this.restoreGen = -1;
      this.committed = null;
      this.events.onError(`The worker was restarted and no longer holds "${r.fileName}": open the file again.`);
    }
  }

  /** performance.now() of each scene prefetched and not yet loaded (prefetchScene). */
  private readonly prefetchedAt = new Map<string, number>();

  /**
   * Starts the download of a gallery scene's mesh (and the engine's load) in the worker now, for a loadScene of the
   * same scene that follows: the page posts it before its own slow start-up (the WebGL context, shader compiles).
   */
  prefetchScene(sceneId: string, engine?: EngineChoice): void {
    this.prefetchedAt.clear();
    this.prefetchedAt.set(sceneId, performance.now());
    this.post({ type: 'prefetch-scene', sceneId, engine });
  }

  /** A user's file is on its way (dragged over the page, or chosen): the worker loads and warms its engine. */
  preloadEngine(engine?: EngineChoice): void {
    this.post({ type: 'preload-engine', engine });
  }

  /** When `sceneId` was prefetched (once: the next call gives null), so a load report can count from there. */
  takePrefetchTime(sceneId: string): number | null {
    const t = this.prefetchedAt.get(sceneId) ?? null;
    this.prefetchedAt.clear();
    return t;
  }

  private post(msg: ToWorker): void {
    this.worker.postMessage(msg, requestTransferables(msg));
  }

  private receive(msg: FromWorker): void {
    if (msg.type === 'tree-stats') {
      // Follows the scene-ready it completes, whose request has resolved: applied unless a newer scene request
      // was made since (or it is the restore of a restarted worker, whose tree the page already shows).
      if (msg.gen === this.sceneGen) this.events.onTreeStats?.(msg.stats);
      return;
    }
    if (msg.type === 'compare-cancelled') {
      this.compareAcks.get(msg.gen)?.('acknowledged');
      this.compareAcks.delete(msg.gen);
      const c = this.pending.get(msg.gen);
      if (c) {
        this.pending.delete(msg.gen);
        c.reject(new Error(CANCELLED));
      }
      return;
    }
    const p = this.pending.get(msg.gen);
    if (!p) return; // a reply of a superseded or cancelled request: never applied
    const internal = msg.gen === this.restoreGen;
    switch (msg.type) {
      case 'progress':
        if (!internal) this.events.onProgress(msg.phase, msg.fraction);
        return;
      case 'events':
        p.onBatch?.(fromWire(msg.batch), { stream: msg.stream, sentAt: msg.sentAt });
        return;
      case 'compare-progress':
        p.compare?.onProgress(msg.progress);
        return;
      case 'compare-row':
        p.compare?.onRow(msg.row);
        return;
      case 'compare-done':
        // Finished before a cancel got there: nothing to stop.
        this.compareAcks.get(msg.gen)?.('finished');
        this.compareAcks.delete(msg.gen);
        this.pending.delete(msg.gen);
        p.resolve(msg);
        return;
      case 'notice':
        if (!internal) this.events.onNotice?.(msg.message);
        return;
      case 'error':
        this.pending.delete(msg.gen);
        if (!internal) this.events.onError(msg.message);
        p.reject(new Error(msg.message));
        return;
      default:
        this.pending.delete(msg.gen);
        p.resolve(msg);
    }
  }

  /** Sends a request; older requests it supersedes (same lane, or any for a scene request) are rejected. */
  private request<T extends FromWorker>(
    make: (gen: number) => ToWorker & { type: RequestType },
    onBatch?: Pending['onBatch'],
    compare?: CompareListener,
  ): Promise<T> {
    const gen = ++this.gen;
    const msg = make(gen);
    const lane = laneOf(msg.type);
    if (lane === 'scene') this.sceneGen = gen;
    for (const [g, p] of this.pending) {
      if (supersedes(lane, laneOf(p.type))) {
        this.pending.delete(g);
        if (g === this.restoreGen) this.restoreGen = -1;
        p.reject(new Error(SUPERSEDED));
      }
    }
    return new Promise<T>((resolve, reject) => {
      this.pending.set(gen, {
        gen,
        type: msg.type,
        resolve: resolve as (m: FromWorker) => void,
        reject,
        onBatch,
        compare,
      });
      this.post(msg);
    });
  }

  loadScene(sceneId: string, build: WireBuildOptions, engine?: EngineChoice): Promise<SceneReady> {
    const recipe: Recipe = { type: 'load-scene', sceneId, build, engine };
    return this.request<SceneReady>((gen) => ({ type: 'load-scene', gen, sceneId, build, engine })).then((r) => {
      this.committed = recipe;
      return r;
    });
  }

  /** Loads the user's file. Pass the Blob/File when you have it: a restarted worker can then re-read it. */
  async loadFile(fileName: string, source: Blob | ArrayBuffer, build: WireBuildOptions, engine?: EngineChoice) {
    const bytes = source instanceof ArrayBuffer ? source : await source.arrayBuffer();
    const recipe: Recipe = {
      type: 'load-file',
      fileName,
      source: source instanceof ArrayBuffer ? null : source,
      build,
      engine,
    };
    const r = await this.request<SceneReady>((gen) => ({ type: 'load-file', gen, fileName, bytes, build, engine }));
    this.committed = recipe;
    return r;
  }

  /** Records a rebuild of the current scene; batches arrive through onBatch before the promise resolves. */
  recordBuild(
    build: WireBuildOptions,
    onBatch: (batch: EventBatch, info: BatchInfo) => void,
    options: { deliver?: 'live' | 'after'; maxBatch?: number; commit?: boolean } = {},
  ): Promise<BuildRecorded> {
    return this.request<BuildRecorded>((gen) => ({ type: 'record-build', gen, build, ...options }), onBatch).then(
      (r) => {
        if (options.commit && this.committed) this.committed = { ...this.committed, build };
        return r;
      },
    );
  }

  /** Records one ray through the current tree. */
  recordRay(
    ray: WireRay,
    onBatch: (batch: EventBatch, info: BatchInfo) => void,
    options: RecordRayOptions = {},
  ): Promise<RayRecorded> {
    return this.request<RayRecorded>((gen) => ({ type: 'record-ray', gen, ray, ...options }), onBatch);
  }

  /** Per-pixel traversal cost of camera rays on the current tree; a newer heatmap supersedes an older one only. */
  heatmap(req: HeatmapRequest): Promise<HeatmapReady> {
    return this.request<HeatmapReady>((gen) => ({ type: 'heatmap', gen, req }));
  }

  /**
   * Measures every quality knob on the current scene (src/core/measure) in the worker; progress and rows stream to
   * `listener` before the promise resolves. A newer comparison or a scene load supersedes it.
   */
  compare(req: CompareRequest, listener: CompareListener): Promise<CompareDone> {
    return this.request<CompareDone>((gen) => ({ type: 'compare', gen, req }), undefined, listener);
  }

  /**
   * Stops the running comparison: the worker stops at its next checkpoint and acknowledges. Without an
   * acknowledgement within COMPARE_CANCEL_LIMIT_MS (one build longer than that on a huge mesh) the worker is
   * restarted, which also stops it. Resolves with how it stopped; the comparison's promise rejects 'cancelled'.
   */
  cancelCompare(limitMs = COMPARE_CANCEL_LIMIT_MS): Promise<CompareStop> {
    const running = [...this.pending.values()].find((p) => p.type === 'compare');
    if (!running) return Promise.resolve('idle');
    const gen = running.gen;
    return new Promise<CompareStop>((resolve) => {
      const timer = setTimeout(() => {
        if (!this.compareAcks.delete(gen)) return;
        if (this.pending.get(gen) === running) {
          this.pending.delete(gen);
          running.reject(new Error(CANCELLED));
        }
        this.restart(null, CANCELLED);
        resolve('restarted');
      }, limitMs);
      this.compareAcks.set(gen, (how) => {
        clearTimeout(timer);
        resolve(how);
      });
      this.post({ type: 'compare-cancel', gen });
    });
  }

  /** True while a request (other than an internal restore) is in flight. */
  get busy(): boolean {
    for (const g of this.pending.keys()) if (g !== this.restoreGen) return true;
    return false;
  }

  /**
   * Cancels everything in flight: its promises reject with 'cancelled' and nothing of it is applied. Long work
   * (scene loads, recorded builds) is stopped by restarting the worker, which then rebuilds the last loaded scene.
   */
  cancel(): void {
    const long = [...this.pending.values()].some(
      (p) => p.gen !== this.restoreGen && p.type !== 'record-ray' && p.type !== 'heatmap',
    );
    if (long) {
      this.restart(null, CANCELLED);
      return;
    }
    const inFlight = [...this.pending.values()].filter((p) => p.gen !== this.restoreGen);
    for (const p of inFlight) {
      this.pending.delete(p.gen);
      p.reject(new Error(CANCELLED));
    }
    const restoring = this.restoreGen >= 0;
    this.post({ type: 'cancel', gen: this.gen });
    // The cancel also covers a restore in flight; ask for it again so the worker ends up with the scene.
    if (restoring) {
      this.pending.delete(this.restoreGen);
      this.restore();
    }
  }

  /** Test aid: the words of the worker's scene tree (node array, leaf-order index), copied. */
  debugTree(): Promise<Extract<FromWorker, { type: 'debug-tree' }>> {
    return this.request((gen) => ({ type: 'debug-tree', gen }));
  }

  /** Test aid: makes the worker throw (uncaught) or hang, to exercise the restart path. */
  debugCrash(how: 'throw' | 'hang'): void {
    this.post({ type: 'debug-crash', gen: ++this.gen, how });
  }

  dispose(): void {
    this.worker.terminate();
    for (const p of this.pending.values()) p.reject(new Error(CANCELLED));
    this.pending.clear();
  }
}
