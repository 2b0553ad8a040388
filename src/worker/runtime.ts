/**
 * The worker's logic, independent of the worker global so unit tests can drive it in-process: a queue of requests
 * run one at a time, generation-based cancellation (see protocol.ts), scene loading and building through the
 * chosen engine, and recorded builds and rays streamed as event batches (event-codec.ts).
 *
 * The worker keeps the current tree (with its leaf-ordered triangle copy, which is all a ray query needs); the mesh
 * itself is transferred to the page for drawing. Rays (the heatmap, the fast answer of a recorded ray) are answered
 * by the engine that built the tree: WASM when WASM built it (same answers and counters as the TS core, checked by
 * tests/unit/wasm-rays.test.ts); the recorded traversal itself is always the instrumented TS core. A recorded rebuild runs on a triangle soup rebuilt from that copy
 * in input order, which yields the very same tree (the builders read vertex values only).
 *
 * Every tree that becomes the scene's goes through withLeafTriangles (the queries read only that copy); code that
 * changes the scene tree in place (a refit: src/core/refit.ts keeps the copy up to date) must then call
 * sc.rays.treeChanged(bvh), or a WASM engine keeps answering from its resident copy of the old tree.
 */
import { buildBVH } from '../core';
import { gatherLeafTriangles } from '../core/build/common';
import { recordTraversal } from '../core/record/traverse';
import type { BVH, Mesh } from '../core/types';
import { triangleCountOf } from '../core/validate';
import { checkHeatmapRequest } from '../core/heatmap';
import { emptyStageTimings, type StageTimings } from '../mesh/parse';
import { findScene } from '../scenes/registry';
import { boxSetOf } from './boxes';
import { treeStatsOf } from './tree-stats';
import { meshAttributesOf, unionSphere } from './mesh-attributes';
import { EngineSelector, tsRays, type Engine, type RayEngine } from './engine';
import { EventWriter, toWire, type EventBatch } from './event-codec';
import { runCompareJob } from './compare-job';
import {
  laneOf,
  supersedes,
  transferablesOf,
  type EngineChoice,
  type FromWorker,
  type Lane,
  type RayResult,
  type ToWorker,
  type TreeStats,
  type WireBuildOptions,
} from './protocol';

export type Progress = (fraction: number) => void;

export interface RuntimeDeps {
  /** `timings`, when given, gets the fetch, decompress and parse milliseconds added to it. */
  loadSceneMesh(sceneId: string, onProgress?: Progress, timings?: StageTimings): Promise<Mesh>;
  loadMeshFromFile(fileName: string, bytes: ArrayBuffer, onProgress?: Progress, timings?: StageTimings): Promise<Mesh>;
  engines?: EngineSelector;
  /** Lets queued messages (newer requests, cancels) be handled between phases. */
  yieldToEvents?: () => Promise<void>;
}

type Post = (msg: FromWorker, transfer: Transferable[]) => void;
type Request = Exclude<
  ToWorker,
  { type: 'cancel' } | { type: 'compare-cancel' } | { type: 'prefetch-scene' } | { type: 'preload-engine' }
>;

/** A gallery mesh being fetched ahead of its load-scene request (prefetch-scene). */
interface Prefetch {
  sceneId: string;
  mesh: Promise<Mesh>;
  timings: StageTimings;
  /** The load that took it over reports the download's progress here. */
  progress: Progress | null;
}

interface CurrentScene {
  sceneId: string;
  bvh: BVH;
  triangles: number;
  soup: Mesh | null;
  /** Answers the tree's rays: the scene's engine (TS once WASM rays have failed). */
  rays: RayEngine;
  /** Why the scene's engine is not the one asked for (WASM unavailable), or null: kept for every later tree's stats. */
  engineNotice: string | null;
}

const LANES: readonly Lane[] = ['scene', 'record', 'heatmap', 'compare'];

/** Queries read the tree's leaf-ordered triangle copy; the mesh itself has been transferred to the page. */
const EMPTY_MESH: Mesh = { positions: new Float32Array(0), indices: null };

function wallClock(): number {
  return performance.timeOrigin + performance.now();
}

/** The input-order triangle soup (non-indexed mesh) of a tree's leaf-ordered triangle copy. */
export function soupFromTree(bvh: BVH): Mesh {
  const leaf = bvh.leafTriangles!;
  const prims = bvh.primIndices;
  const out = new Float32Array(leaf.length);
  for (let k = 0; k < prims.length; k++) out.set(leaf.subarray(9 * k, 9 * k + 9), 9 * prims[k]);
  return { positions: out, indices: null };
}

/** `engine` built the tree; `rays` answers its rays; `engineNotice` says why that is not the engine asked for. */
export function statsOf(
  bvh: BVH,
  buildMs: number,
  engine: Engine['name'],
  rays: RayEngine = tsRays,
  engineNotice: string | null = null,
): TreeStats {
  return treeStatsOf(bvh, {
    buildMs,
    engine,
    rays: rays.name,
    engineNotice,
    traversalBytes: rays.traversalBytes(bvh),
  });
}

/**
 * Gives a tree that is about to become the scene's its leaf-order triangle copy, from `mesh` (the loaded mesh, or
 * the soup a recorded build ran on), unless it has a complete one: the worker's queries read only that copy.
 */
export function withLeafTriangles(bvh: BVH, mesh: Mesh): BVH {
  if (!bvh.leafTriangles || bvh.leafTriangles.length !== 9 * bvh.primIndices.length) {
    if (triangleCountOf(mesh) !== bvh.triangleCount)
      throw new Error(`the tree has ${bvh.triangleCount} triangles but its mesh ${triangleCountOf(mesh)}`);
    bvh.leafTriangles = gatherLeafTriangles(mesh, bvh.primIndices, new Float32Array(9 * bvh.primIndices.length));
  }
  return bvh;
}

export interface Runtime {
  handle(msg: ToWorker): void;
  /** Resolves when the queue is empty (tests). */
  idle(): Promise<void>;
}

export function createRuntime(post: Post, deps: RuntimeDeps): Runtime {
  const engines = deps.engines ?? new EngineSelector();
  const yieldToEvents = deps.yieldToEvents ?? (() => new Promise<void>((r) => setTimeout(r, 0)));
  const latest: Record<Lane, number> = { scene: 0, record: 0, heatmap: 0, compare: 0 };
  const queue: Request[] = [];
  let running = false;
  let scene: CurrentScene | null = null;
  let idleWaiters: (() => void)[] = [];
  let prefetch: Prefetch | null = null;

  /** The prefetch of `sceneId`, taken (a prefetch serves one load); any other prefetch is dropped. */
  function takePrefetch(sceneId: string | null): Prefetch | null {
    const p = prefetch;
    prefetch = null;
    return p && p.sceneId === sceneId ? p : null;
  }

  const send = (msg: FromWorker) => post(msg, transferablesOf(msg));
  const stale = (r: Request) => r.type !== 'debug-crash' && r.gen < latest[laneOf(r.type)];

  function handle(msg: ToWorker): void {
    if (msg.type === 'preload-engine') {
      // A dropped file is almost always a real mesh, big enough for WASM (as in load-file below).
      engines.preload(msg.engine ?? 'auto', Infinity);
      return;
    }
    if (msg.type === 'prefetch-scene') {
      // Not queued: the download runs while the page is still starting (and while earlier jobs run).
      engines.preload(msg.engine ?? 'auto', findScene(msg.sceneId)?.triangles ?? 0);
      const timings = emptyStageTimings();
      const p: Prefetch = { sceneId: msg.sceneId, timings, progress: null, mesh: Promise.resolve(EMPTY_MESH) };
      p.mesh = deps.loadSceneMesh(msg.sceneId, (f) => p.progress?.(f), timings);
      p.mesh.catch(() => undefined); // a failure is reported by the load that takes the prefetch over
      prefetch = p;
      return;
    }
    if (msg.type === 'cancel') {
      for (const l of LANES) latest[l] = Math.max(latest[l], msg.gen + 1);
      return;
    }
    if (msg.type === 'compare-cancel') {
      latest.compare = Math.max(latest.compare, msg.gen + 1);
      return;
    }
    if (msg.type !== 'debug-crash') {
      const lane = laneOf(msg.type);
      for (const l of LANES) if (supersedes(lane, l)) latest[l] = Math.max(latest[l], msg.gen);
    }
    queue.push(msg);
    void pump();
  }

  async function pump(): Promise<void> {
    if (running) return;
    running = true;
    while (queue.length > 0) {
      const job = queue.shift()!;
      if (stale(job)) {
        // A comparison stopped before it started is acknowledged too: the page waits for the acknowledgement.
        if (job.type === 'compare') send({ type: 'compare-cancelled', gen: job.gen });
        continue;
      }
      try {
        await run(job);
      } catch (err) {
        if (!stale(job))
          send({ type: 'error', gen: job.gen, message: err instanceof Error ? err.message : String(err) });
      }
    }
    running = false;
    const w = idleWaiters;
    idleWaiters = [];
    for (const f of w) f();
  }

  async function run(job: Request): Promise<void> {
    switch (job.type) {
      case 'load-scene': {
        send({ type: 'progress', gen: job.gen, phase: 'load', fraction: 0 });
        engines.preload(job.engine ?? 'auto', findScene(job.sceneId)?.triangles ?? 0);
        const onProgress = (f: number) => {
          if (!stale(job)) send({ type: 'progress', gen: job.gen, phase: 'load', fraction: f });
        };
        const pre = takePrefetch(job.sceneId);
        if (pre) pre.progress = onProgress;
        const timings = pre ? pre.timings : emptyStageTimings();
        const mesh = await (pre ? pre.mesh : deps.loadSceneMesh(job.sceneId, onProgress, timings));
        return buildScene(job, job.sceneId, mesh, job.build, job.engine ?? 'auto', timings);
      }
      case 'load-file': {
        takePrefetch(null);
        send({ type: 'progress', gen: job.gen, phase: 'load', fraction: 0 });
        // A dropped file is almost always a real mesh, big enough for WASM; its size is unknown until parsed.
        engines.preload(job.engine ?? 'auto', Infinity);
        const timings = emptyStageTimings();
        const mesh = await deps.loadMeshFromFile(
          job.fileName,
          job.bytes,
          (f) => {
            if (!stale(job)) send({ type: 'progress', gen: job.gen, phase: 'load', fraction: f });
          },
          timings,
        );
        return buildScene(job, `file:${job.fileName}`, mesh, job.build, job.engine ?? 'auto', timings);
      }
      case 'record-build':
        return recordBuild(job);
      case 'record-ray':
        return recordRay(job);
      case 'heatmap': {
        const sc = requireScene('a heatmap');
        checkHeatmapRequest(job.req); // a bad request is the page's error, not a reason to leave the WASM rays
        const result = answerRays(sc, job.gen, (rays) => rays.heatmap(sc.bvh, job.req));
        send({ type: 'heatmap-ready', gen: job.gen, result });
        return;
      }
      case 'compare': {
        const sc = requireScene('a comparison');
        if (!sc.soup) sc.soup = soupFromTree(sc.bvh);
        const mesh = sc.soup;
        await runCompareJob(job, mesh, {
          stale: () => stale(job),
          send,
          yieldToEvents,
          pickEngine: (choice, triangles) => engines.pick(choice, triangles),
        });
        return;
      }
      case 'debug-tree': {
        const sc = requireScene('the tree');
        send({
          type: 'debug-tree',
          gen: job.gen,
          nodes: new Uint32Array(sc.bvh.u32.subarray(0, sc.bvh.nodeCount * 8)),
          primIndices: new Uint32Array(sc.bvh.primIndices),
        });
        return;
      }
      case 'debug-crash':
        if (job.how === 'throw') {
          setTimeout(() => {
            throw new Error('the worker crashed on purpose (debug-crash request)');
          }, 0);
          return;
        }
        return new Promise<void>(() => {}); // hang: never answers, never takes another job
    }
  }

  async function buildScene(
    job: Request,
    sceneId: string,
    mesh: Mesh,
    build: WireBuildOptions,
    choice: EngineChoice,
    timings: StageTimings,
  ) {
    await yieldToEvents();
    if (stale(job)) return;
    const triangles = triangleCountOf(mesh);
    const tPick = performance.now();
    // The build without the coincident-centroid fallback is a teaching variant of the TS core only (the WASM core
    // refuses it): that one tree is built and answered by TS, whatever the engine asked for.
    const variant = build.coincidentFallback === false;
    const pick = await engines.pick(variant ? 'ts' : choice, triangles);
    if (variant && choice === 'wasm')
      send({
        type: 'notice',
        gen: job.gen,
        message:
          'The median build without the coincident-centroid fallback is a teaching variant of the TypeScript core: TypeScript built this tree.',
      });
    const pickMs = performance.now() - tPick;
    if (pick.notice) send({ type: 'notice', gen: job.gen, message: pick.notice });
    if (stale(job)) return;
    send({ type: 'progress', gen: job.gen, phase: 'build', fraction: 0 });
    const t0 = performance.now();
    const { bvh, builder } = pick.engine.build(mesh, {
      ...build,
      onProgress: (fraction) => send({ type: 'progress', gen: job.gen, phase: 'build', fraction }),
    });
    const buildMs = performance.now() - t0;
    withLeafTriangles(bvh, mesh);
    // The scene's engine answers its rays, whichever core built the tree (WASM hands sah-sweep to the TS builder).
    const rays = pick.engine.rays;
    const stats = statsOf(bvh, buildMs, builder, rays, pick.notice);
    await yieldToEvents();
    if (stale(job)) return;
    scene = { sceneId, bvh, triangles, soup: null, rays, engineNotice: pick.notice };
    const tPrepare = performance.now();
    let indices = mesh.indices;
    if (!indices) {
      indices = new Uint32Array(mesh.positions.length / 3);
      for (let i = 0; i < indices.length; i++) indices[i] = i;
    }
    const attributes = meshAttributesOf(mesh.positions, indices);
    const described = findScene(sceneId);
    if (described && (described.source.kind === 'moving' || described.effects.includes('motion'))) {
      // A moving scene is framed on where its motion takes it, not on its first frame.
      const { movingBounds } = await import('../scenes/moving');
      const cycle = await movingBounds(described, mesh);
      if (cycle) attributes.sphere = unionSphere(attributes.sphere, cycle);
    }
    const boxes = boxSetOf(bvh);
    const prepareMs = performance.now() - tPrepare;
    send({
      type: 'scene-ready',
      gen: job.gen,
      sceneId,
      positions: mesh.positions,
      indices,
      attributes,
      boxes,
      stats,
      stages: {
        fetch: timings.fetch,
        decompress: timings.decompress,
        parse: timings.parse,
        // Waiting for the engine (the WASM module, when it is still compiling) is part of building.
        build: pickMs + buildMs,
        prepare: prepareMs,
        transfer: 0,
        upload: 0,
        firstFrame: 0,
      },
      sentAt: wallClock(),
    });
    // Warm the ray engine while the user looks at the new scene: its first query lays out the traversal entries
    // (about 0.4 s of fresh memory on a 2M-triangle WASM tree), which would otherwise delay the first cast ray.
    // Then the stats again, with the entries' bytes.
    const sc = scene;
    answerRays(sc, job.gen, (r) => r.warmUp(bvh));
    if (!stale(job)) send({ type: 'tree-stats', gen: job.gen, stats: { ...stats, ...freshStats(sc) } });
  }

  /** The parts of the scene tree's stats that the ray engine changes (entries laid out, or rays moved to TS). */
  function freshStats(sc: CurrentScene): Pick<TreeStats, 'bytes' | 'bytesByPart' | 'rays'> {
    const s = statsOf(sc.bvh, 0, 'ts', sc.rays);
    return { bytes: s.bytes, bytesByPart: s.bytesByPart, rays: s.rays };
  }

  /**
   * Runs a query with the scene's ray engine. Should the WASM one fail (e.g. the page cannot give it the memory to
   * make the tree resident again), the scene's rays move to the TS core for good, the user is told, and the query is
   * answered by TS (same answers: only the speed differs).
   */
  function answerRays<T>(sc: CurrentScene, gen: number, query: (rays: RayEngine) => T): T {
    if (sc.rays === tsRays) return query(tsRays);
    try {
      return query(sc.rays);
    } catch (err) {
      sc.rays = tsRays;
      const why = err instanceof Error ? err.message : String(err);
      send({ type: 'notice', gen, message: `WASM rays failed (${why}); the TypeScript core answers rays now.` });
      return query(tsRays);
    }
  }

  function requireScene(what: string): CurrentScene {
    if (!scene) throw new Error(`no scene is loaded yet: load a scene before recording ${what}`);
    return scene;
  }

  function postBatch(gen: number, stream: 'build' | 'ray', b: EventBatch): void {
    send({ type: 'events', gen, stream, batch: toWire(b), sentAt: wallClock() });
  }

  async function recordBuild(job: Extract<Request, { type: 'record-build' }>): Promise<void> {
    const sc = requireScene('a build');
    if (!sc.soup) sc.soup = soupFromTree(sc.bvh);
    const after = job.deliver === 'after';
    const held: EventBatch[] = [];
    let batches = 0;
    const writer = new EventWriter((b) => {
      batches++;
      if (after) held.push(b);
      else postBatch(job.gen, 'build', b);
    }, job.maxBatch ?? 65536);
    send({ type: 'progress', gen: job.gen, phase: 'record', fraction: 0 });
    const t0 = performance.now();
    const bvh = buildBVH(sc.soup, {
      ...job.build,
      recorder: writer,
      onProgress: (fraction) => send({ type: 'progress', gen: job.gen, phase: 'record', fraction }),
    });
    const buildMs = performance.now() - t0;
    let stats = statsOf(bvh, buildMs, 'ts', tsRays, sc.engineNotice);
    writer.buildDone(stats.nodes, stats.leaves, stats.maxDepth, stats.sahCost, stats.triangles);
    writer.flush();
    for (const b of held) postBatch(job.gen, 'build', b);
    let boxes = null;
    if (job.commit) {
      // The recorded tree (built by the TS core from the soup) becomes the scene's tree, with the leaf-order
      // triangle copy every query reads, answered by the scene's engine as the tree it replaces was.
      sc.bvh = withLeafTriangles(bvh, sc.soup);
      answerRays(sc, job.gen, (r) => r.warmUp(bvh));
      stats = { ...stats, ...freshStats(sc) };
      boxes = boxSetOf(bvh);
    }
    send({ type: 'build-recorded', gen: job.gen, eventCount: writer.eventCount, batches, stats, boxes });
  }

  async function recordRay(job: Extract<Request, { type: 'record-ray' }>): Promise<void> {
    const sc = requireScene('a ray');
    const writer = new EventWriter((b) => postBatch(job.gen, 'ray', b));
    const counters = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
    const h = { t: Infinity, prim: -1, u: 0, v: 0 };
    recordTraversal(sc.bvh, EMPTY_MESH, job.ray, h, writer, {
      triangle: job.triangle,
      anyHit: job.anyHit,
      farFirst: job.farFirst,
      noClosestHitPruning: job.noClosestHitPruning,
      unpaddedBoxes: job.unpaddedBoxes,
      counters,
    });
    writer.flush();
    const recorded: RayResult = { hit: h.prim >= 0, prim: h.prim, t: h.t, u: h.u, v: h.v, ...counters };
    const fc = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
    const fh = { t: Infinity, prim: -1, u: 0, v: 0 };
    const opts = { triangle: job.triangle, counters: fc };
    let fast: RayResult;
    if (job.anyHit) {
      const any = answerRays(sc, job.gen, (rays) => {
        fc.boxTests = fc.triangleTests = fc.nodesVisited = 0;
        return rays.anyHit(sc.bvh, job.ray, opts);
      });
      fast = { hit: any, prim: -1, t: NaN, u: 0, v: 0, ...fc };
    } else {
      answerRays(sc, job.gen, (rays) => {
        fc.boxTests = fc.triangleTests = fc.nodesVisited = 0;
        return rays.closestHit(sc.bvh, job.ray, fh, opts);
      });
      fast = { hit: fh.prim >= 0, prim: fh.prim, t: fh.t, u: fh.u, v: fh.v, ...fc };
    }
    // sc.rays after the query: a failing WASM query was answered by TS (and the rays stay there).
    send({
      type: 'ray-recorded',
      gen: job.gen,
      eventCount: writer.eventCount,
      recorded,
      fast,
      fastEngine: sc.rays.name,
    });
  }

  return {
    handle,
    idle: () => (running || queue.length > 0 ? new Promise<void>((r) => idleWaiters.push(r)) : Promise.resolve()),
  };
}
