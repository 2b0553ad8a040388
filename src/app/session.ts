/**
 * The page's API to the BVH worker, for the app, the player and the 3D view. Everything runs in the worker; this
 * class only sends requests and assembles what comes back. One Session per page.
 *
 *   const session = new Session({ onProgress, onError, onNotice });   // or Session.fromClient(existingClient)
 *   main.ts makes one over its client and exposes it as window.__bvhlabSession (exposeSessionForTests).
 *
 *   // Scenes (the live tree the view draws)
 *   session.loadScene(sceneId, build, engine?)      -> Promise<SceneReady>   {positions, indices, boxes, stats}
 *   session.loadFile(file: File | Blob, build, engine?, fileName?) -> Promise<SceneReady>
 *       build: WireBuildOptions {strategy, maxLeafSize?, bins?, ...}; engine: 'auto' (default) | 'ts' | 'wasm'
 *       A newer load cancels an older one (its promise rejects with Error('superseded')).
 *
 *   // Recordings (step events of what the core really does, on the current scene)
 *   const rec = session.recordBuild(build, { commit? })
 *       rec.timeline: BuildTimeline, filled live while the worker builds (subscribe() to follow it)
 *       rec.done: Promise<BuildRecorded> {eventCount, stats, boxes (when commit)}; rejects if cancelled/superseded
 *   const rayTl = await session.recordRay(ray, { triangle?: 'watertight' | 'moller', anyHit?, farFirst?,
 *                                              noClosestHitPruning?, unpaddedBoxes? })
 *       -> RayTimeline, complete; rayTl.result: {recorded, fast} (recorded == fast, asserted by the tests, unless a
 *          teaching variant was recorded: then only the answer agrees (unpadded boxes may lose it), the counts are the
 *          variant's)
 *       ray: {ox, oy, oz, dx, dy, dz, tMin, tMax}
 *
 *   // Timelines (timeline.ts, build-timeline.ts, ray-timeline.ts)
 *   tl.length, tl.cursor (-1 = start), tl.seek(k), tl.step(+1 | -1), tl.state(), tl.event(i), tl.events(a, b),
 *   tl.complete, tl.subscribe(fn)
 *   BuildTimeline.nodesUpTo(step) -> BuildNodes, per node in creation order k (0 = root): id(k), parent(k), depth(k),
 *   first(k), primCount(k), bounds(k, out?), orderOf(nodeId), isLeafAt(k, step); state.nodesCreated says how many
 *   exist at the cursor; lastSplitOf(state), candidatesOf(state), doneOf(state) decode the split details.
 *   RayStepState: stack, currentNode, visited, pruned, boxes, tested, best, counters, done.
 *
 *   session.heatmap(req)  -> Promise<HeatmapResult> (src/core/heatmap.ts): per-pixel box/triangle tests of camera
 *       rays on the current tree; a newer heatmap supersedes an older one, never a scene load or a recording
 *
 *   session.cancel()      stops everything in flight (a busy worker is restarted; the scene is rebuilt in it)
 *   session.restarts      how many times the worker was restarted
 *
 * Events of a cancelled or superseded recording are never appended to any timeline.
 * Size: a recorded build is about 4.5 events per node (the 871k dragon: 3.9 million events, ~250 MB with the SAH
 * candidate lists), so keep only the timelines you show. Appending a batch only stores it; tl.indexed says how far
 * the background indexer (checkpoints, per-node facts) has got; a seek beyond it indexes on demand.
 */
import { BuildTimeline } from './build-timeline';
import { RayTimeline } from './ray-timeline';
import {
  BVHWorkerClient,
  type BatchInfo,
  type BuildRecorded,
  type RayRecorded,
  type SceneReady,
  type WorkerClientEvents,
  type WorkerLike,
  spawnModuleWorker,
} from '../worker/client';
import type { EventBatch } from '../worker/event-codec';
import type {
  EngineChoice,
  HeatmapRequest,
  HeatmapResult,
  RecordRayOptions,
  WireBuildOptions,
  WireRay,
} from '../worker/protocol';

export type { SceneReady, BuildRecorded, RayRecorded, WireRay, WireBuildOptions, EngineChoice };

/** Streaming figures of one recording, measured on the page. */
export interface StreamStats {
  events: number;
  batches: number;
  /** Page wall clock (timeOrigin + now) when the first / last batch was appended. */
  firstAt: number;
  lastAt: number;
  /** Worker wall clock when the first batch was posted. */
  firstSentAt: number;
  /** Longest time spent appending one batch on the page, ms. */
  maxAppendMs: number;
}

export interface BuildRecording {
  timeline: BuildTimeline;
  done: Promise<BuildRecorded>;
  stream: StreamStats;
}

export interface RecordedRay extends RayTimeline {
  result: RayRecorded;
}

function now(): number {
  return performance.timeOrigin + performance.now();
}

function streamInto(append: (b: EventBatch) => void, stats: StreamStats) {
  return (batch: EventBatch, info: BatchInfo) => {
    const t0 = now();
    if (stats.batches === 0) {
      stats.firstAt = t0;
      stats.firstSentAt = info.sentAt;
    }
    append(batch);
    const t1 = now();
    stats.batches++;
    stats.events += batch.count;
    stats.lastAt = t1;
    if (t1 - t0 > stats.maxAppendMs) stats.maxAppendMs = t1 - t0;
  };
}

const emptyStats = (): StreamStats => ({
  events: 0,
  batches: 0,
  firstAt: 0,
  lastAt: 0,
  firstSentAt: 0,
  maxAppendMs: 0,
});

export class Session {
  readonly client: BVHWorkerClient;

  constructor(events: WorkerClientEvents | BVHWorkerClient, spawn: () => WorkerLike = spawnModuleWorker) {
    this.client = events instanceof BVHWorkerClient ? events : new BVHWorkerClient(events, spawn);
  }

  /** A session over the page's existing worker client (so scene loads and recordings share one worker). */
  static fromClient(client: BVHWorkerClient): Session {
    return new Session(client);
  }

  get restarts(): number {
    return this.client.restarts;
  }

  loadScene(sceneId: string, build: WireBuildOptions, engine?: EngineChoice): Promise<SceneReady> {
    return this.client.loadScene(sceneId, build, engine);
  }

  loadFile(file: Blob, build: WireBuildOptions, engine?: EngineChoice, fileName?: string): Promise<SceneReady> {
    const name = fileName ?? (file as File).name ?? 'unnamed file';
    return this.client.loadFile(name, file, build, engine);
  }

  recordBuild(
    build: WireBuildOptions,
    options: { commit?: boolean; deliver?: 'live' | 'after'; maxBatch?: number; checkpointEvery?: number } = {},
  ): BuildRecording {
    const timeline = new BuildTimeline(options.checkpointEvery);
    const stream = emptyStats();
    const { checkpointEvery: _k, ...wire } = options;
    const done = this.client
      .recordBuild(
        build,
        streamInto((b) => timeline.append(b), stream),
        wire,
      )
      .then((r) => {
        timeline.finish();
        return r;
      });
    return { timeline, done, stream };
  }

  async recordRay(ray: WireRay, options: RecordRayOptions = {}): Promise<RecordedRay> {
    const timeline = new RayTimeline() as RecordedRay;
    const result = await this.client.recordRay(ray, (b) => timeline.append(b), options);
    timeline.finish();
    timeline.result = result;
    return timeline;
  }

  async heatmap(req: HeatmapRequest): Promise<HeatmapResult> {
    return (await this.client.heatmap(req)).result;
  }

  cancel(): void {
    this.client.cancel();
  }

  dispose(): void {
    this.client.dispose();
  }
}

/** Test aid: exposes the session to end-to-end tests as window.__bvhlabSession. */
export function exposeSessionForTests(session: Session): void {
  (window as unknown as { __bvhlabSession?: Session }).__bvhlabSession = session;
}
