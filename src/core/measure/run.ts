/**
 * The comparison run: every configuration of plan.ts measured on one mesh with one engine abstraction, the same
 * code for the page's worker, `bvhlab compare` and bench/accuracy.ts. Per configuration: a cold build (in a fresh
 * engine) and warm repeats (median and spread), the tree's SAH cost, nodes and bytes (the engine's metrics right
 * after the build, as `bvhlab stats` reports them), box and triangle tests per ray from a counted pass, Mrays/s of
 * camera and incoherent rays (median of timed passes), leaks and false hits (triangle knob), answers compared bit
 * for bit (engine knob), refit vs rebuild after a seeded deformation (refit knob).
 *
 * The run is async only to give the host checkpoints: between build repeats and between ray chunks it polls
 * host.cancelled() and, at most every ~30 ms, awaits host.yieldToHost() (where the worker reads a cancel message).
 * Timed work never spans a checkpoint.
 */
import { surfaceAimedRays } from '../testing/scenes';
import { randomRays } from '../testing/scenes';
import type { HeatmapRequest } from '../heatmap';
import type { BuildOptions, Mesh } from '../types';
import { budgetOf, planConfigs } from './plan';
import { edgeMissRays, cameraRays, deformPositions, weldMesh } from './rays';
import {
  MeasureCancelled,
  type EngineName,
  type MeasureConfig,
  type MeasureEngine,
  type MeasureHost,
  type MeasureOptions,
  type MeasureRow,
  type MeasureTree,
  type PlainRay,
  type Timing,
} from './types';

/** Rays per traced chunk: a checkpoint may fall between chunks. */
const CHUNK = 8192;
/** Longest stretch between two yields to the host. */
const YIELD_MS = 30;
/** A should-hit ray "passed through" when it hits beyond its target by more than this (f32 rays: t is near 1). */
const BEYOND = 1e-4;

export interface MeasureResult {
  rows: MeasureRow[];
  triangles: number;
  engine: EngineName;
  /** The second engine of the engine knob, or null when it was unavailable. */
  otherEngine: EngineName | null;
  options: MeasureOptions;
  elapsedMs: number;
  /** The time budget the repeats were fitted to (Infinity: none, every configuration made the maxima). */
  budgetMs: number;
  rayCounts: { camera: number; incoherent: number; leak: number; miss: number };
}

export function timingOf(values: number[]): Timing {
  const s = values.slice().sort((a, b) => a - b);
  const m = s.length >> 1;
  return {
    median: s.length === 0 ? NaN : s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2,
    min: s[0] ?? NaN,
    max: s[s.length - 1] ?? NaN,
    repeats: s.length,
  };
}

/** Triangles of the warm-up mesh and rays of each warm-up pass. */
const WARM_UP_TRIANGLES = 2048;
const WARM_UP_RAYS = 1024;
const WARM_UP_ROUNDS = 2;

async function warmUp(
  engines: MeasureEngine[],
  mesh: Mesh,
  camera: Float64Array,
  incoherent: Float64Array,
  outT: Float64Array,
  outPrim: Int32Array,
  checkpoint: () => Promise<void>,
): Promise<void> {
  const n = mesh.indices ? mesh.indices.length / 3 : mesh.positions.length / 9;
  const k = Math.min(n, WARM_UP_TRIANGLES);
  if (k === 0) return;
  const part: Mesh = mesh.indices
    ? { positions: mesh.positions, indices: mesh.indices.subarray(0, 3 * k) }
    : { positions: mesh.positions.subarray(0, 9 * k), indices: null };
  const rays = [camera, incoherent].map((r) => r.subarray(0, 6 * Math.min(r.length / 6, WARM_UP_RAYS)));
  const counters = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
  for (const engine of engines) {
    const tree = engine.build(part, { strategy: 'sah-binned', bins: 16, maxLeafSize: 4 });
    engine.prepare(tree);
    for (let round = 0; round < WARM_UP_ROUNDS; round++)
      for (const r of rays)
        for (const triangle of ['watertight', 'moller'] as const)
          for (const c of [null, counters]) {
            await checkpoint();
            const m = r.length / 6;
            engine.traceClosest(tree, r, outT.subarray(0, m), outPrim.subarray(0, m), { triangle, counters: c });
          }
    engine.dispose(tree);
  }
}

/** Triangle references held by the leaves of a leaf-size histogram. */
function leafTriangles(hist: number[]): number {
  let n = 0;
  for (let k = 0; k < hist.length; k++) n += k * hist[k];
  return n;
}

function buildOptionsOf(c: MeasureConfig): BuildOptions {
  const o: BuildOptions = { strategy: c.strategy, maxLeafSize: c.leafSize };
  if (c.bins !== null) o.bins = c.bins;
  return o;
}

/** Flat f64 rays (6 per ray) of the aimed rays. */
function flatten(rays: { ox: number; oy: number; oz: number; dx: number; dy: number; dz: number }[]): Float64Array {
  const f = new Float64Array(6 * rays.length);
  rays.forEach((r, i) => f.set([r.ox, r.oy, r.oz, r.dx, r.dy, r.dz], 6 * i));
  return f;
}

function rayAt(flat: Float64Array, i: number): PlainRay {
  const o = 6 * i;
  return { origin: [flat[o], flat[o + 1], flat[o + 2]], direction: [flat[o + 3], flat[o + 4], flat[o + 5]] };
}

interface Kept {
  id: string;
  engine: MeasureEngine;
  tree: MeasureTree;
  buildMs: Timing;
  cold: number;
  /** The engine's metrics right after the build (as `bvhlab stats` reports them: before any query or refit). */
  metrics: ReturnType<MeasureEngine['metrics']>;
}

export async function runComparison(mesh: Mesh, options: MeasureOptions, host: MeasureHost): Promise<MeasureResult> {
  const now = host.now ?? (() => performance.now());
  const t0 = now();
  let lastYield = t0;
  const checkpoint = async (): Promise<void> => {
    if (host.cancelled?.()) throw new MeasureCancelled();
    if (host.yieldToHost && now() - lastYield > YIELD_MS) {
      await host.yieldToHost();
      lastYield = now();
      if (host.cancelled?.()) throw new MeasureCancelled();
    }
  };

  const main = await host.makeEngine(host.engine);
  if (!main) throw new Error(`the ${host.engine} engine is not available`);
  const otherName: EngineName = host.engine === 'ts' ? 'wasm' : 'ts';
  const other = options.knobs.includes('engine') ? await host.makeEngine(otherName) : null;
  const engines = new Map<EngineName, MeasureEngine>([[host.engine, main]]);
  if (other) engines.set(otherName, other);
  const configs = planConfigs(host.engine, other ? otherName : null, options);
  const triangles = mesh.indices ? mesh.indices.length / 3 : mesh.positions.length / 9;
  const budget = budgetOf(options, triangles);
  const evenShare = budget / Math.max(1, configs.length);
  const minRepeats = Math.min(options.minRepeats ?? options.repeats, options.repeats);
  const minTraceRepeats = Math.min(options.minTraceRepeats ?? options.traceRepeats, options.traceRepeats);

  // Ray sets, made once for every configuration.
  const camera = cameraRays(options.camera);
  const incoherent = randomRays(mesh, options.incoherentRays, options.seed, 0.2).flat;
  let leak: Float64Array = new Float64Array(0);
  let miss: { flat: Float64Array; triangle: Int32Array } = { flat: new Float64Array(0), triangle: new Int32Array(0) };
  if (configs.some((c) => c.leaks) && options.leakRays > 0 && triangles > 0) {
    const welded = weldMesh(mesh);
    leak = flatten(surfaceAimedRays(welded, options.leakRays, options.seed + 1, 0.05));
    await checkpoint();
    miss = edgeMissRays(mesh, options.leakRays, options.seed + 2, 0.05);
  }
  const deformed: Mesh | null = configs.some((c) => c.kind !== 'build')
    ? { positions: deformPositions(mesh.positions, options.deformAmplitude, options.seed + 3), indices: mesh.indices }
    : null;

  // Progress: one unit per build or refit repeat and per traced pass, weighted by the rays it traces.
  const unitsOf = (c: MeasureConfig): number =>
    (c.sameTreeAs ? 0 : 1 + options.repeats) + 2 * (1 + options.traceRepeats) + (c.leaks ? 2 : 0);
  const total = configs.reduce((s, c) => s + unitsOf(c), 0);
  let done = 0;
  let current = '';
  const step = (n = 1): void => {
    if (n <= 0) return;
    done += n;
    const elapsedMs = now() - t0;
    const fraction = Math.min(1, done / total);
    host.onProgress?.({
      fraction,
      label: current,
      elapsedMs,
      etaMs: fraction > 0.02 ? (elapsedMs / fraction) * (1 - fraction) : null,
    });
  };

  const maxRays = Math.max(camera.length, incoherent.length, leak.length, miss.flat.length) / 6;
  const outT = new Float64Array(maxRays);
  const outPrim = new Int32Array(maxRays);
  // Warm-up, untimed: every engine builds a tree over the first triangles of the mesh and traces part of the ray
  // sets through it with both triangle tests, counted and not, so the first configuration's timed passes do not
  // run on code the engine has not optimized yet (WASM starts on its baseline tier; the TS core's JIT likewise).
  await warmUp([...engines.values()], mesh, camera, incoherent, outT, outPrim, checkpoint);

  /** Answers of configurations another one compares with: [camera t, camera prim, incoherent t, incoherent prim]. */
  const answers = new Map<string, [Float64Array, Int32Array, Float64Array, Int32Array]>();
  const compared = new Set(configs.map((c) => c.compareWith).filter((x): x is string => x !== null));
  const rows: MeasureRow[] = [];
  let kept: Kept | null = null;

  const timedTrace = async (
    engine: MeasureEngine,
    tree: MeasureTree,
    rays: Float64Array,
    triangle: MeasureConfig['triangle'],
  ): Promise<number> => {
    const n = rays.length / 6;
    let ms = 0;
    for (let s = 0; s < n; s += CHUNK) {
      await checkpoint();
      const e = Math.min(n, s + CHUNK);
      const sub = rays.subarray(6 * s, 6 * e);
      const ta = now();
      engine.traceClosest(tree, sub, outT.subarray(s, e), outPrim.subarray(s, e), { triangle, counters: null });
      ms += now() - ta;
    }
    return ms;
  };

  try {
    for (let ci = 0; ci < configs.length; ci++) {
      const c = configs[ci];
      current = c.label;
      // This configuration's share of what is left of the budget: past the minimum counts it repeats within it.
      const configStart = now();
      const share = Math.max(0, budget - (configStart - t0)) / (configs.length - ci);
      const spent = (): number => now() - configStart;
      // Whether to make warm build number `made + 1` after one that took `last` ms: up to the minimum unless one build
      // takes more than half a configuration's even share of the whole budget (one warm build is always made: a
      // build that long, on a big mesh or a busy machine, gets one, and n = 1 says so); past the minimum while this
      // configuration's time stays within half its share of what is left (the rest is for the trace passes).
      const another = (made: number, last: number): boolean =>
        made < minRepeats ? last <= evenShare / 2 : spent() + last <= share / 2;
      const engine = engines.get(c.engine)!;
      const opts = buildOptionsOf(c);
      let tree: MeasureTree;
      let buildMs: Timing;
      let cold: number;
      let m: Kept['metrics'];
      let refitSah: number | null = null;
      let note: string | null = null;
      if (c.sameTreeAs && kept && kept.id === c.sameTreeAs) {
        tree = kept.tree;
        buildMs = kept.buildMs;
        cold = kept.cold;
        m = kept.metrics;
      } else {
        if (kept) kept.engine.dispose(kept.tree);
        kept = null;
        const buildMesh = c.kind === 'rebuild' ? deformed! : mesh;
        if (c.kind === 'refit') {
          // Build over the undeformed positions (untimed), move them, then time refits (the first one is cold).
          const work: Mesh = { positions: mesh.positions.slice(), indices: mesh.indices };
          tree = engine.build(work, opts);
          m = engine.metrics(tree);
          work.positions.set(deformed!.positions);
          if (!engine.refit) throw new Error(`the ${engine.name} engine cannot refit`);
          const times: number[] = [];
          for (let r = 0; r <= options.repeats; r++) {
            if (r > 1 && !another(r - 1, times[times.length - 1])) break;
            await checkpoint();
            const ta = now();
            refitSah = engine.refit(tree).sahCost;
            times.push(now() - ta);
            step();
          }
          step(options.repeats + 1 - times.length);
          cold = times[0];
          buildMs = timingOf(times.slice(1));
        } else {
          // Cold: the first build in a fresh engine (a new WASM instance); then warm repeats on the run's engine.
          await checkpoint();
          const fresh = (await host.makeEngine(c.engine)) ?? engine;
          let ta = now();
          const first = fresh.build(buildMesh, opts);
          cold = now() - ta;
          fresh.dispose(first);
          step();
          const times: number[] = [];
          tree = first;
          for (let r = 0; r < options.repeats; r++) {
            if (r > 0 && !another(r, times[times.length - 1] ?? cold)) break;
            await checkpoint();
            ta = now();
            const t = engine.build(buildMesh, opts);
            times.push(now() - ta);
            if (r > 0) engine.dispose(tree);
            tree = t;
            step();
          }
          step(options.repeats - times.length);
          if (options.repeats === 0) {
            tree = engine.build(buildMesh, opts);
            times.push(cold);
          }
          buildMs = timingOf(times);
          m = engine.metrics(tree);
        }
        kept = { id: c.id, engine, tree, buildMs, cold, metrics: m };
      }
      const builder = ((tree as { builder?: unknown }).builder as EngineName | undefined) ?? c.engine;
      if (tree.strategy !== c.strategy) note = `built as ${tree.strategy} (the engine fell back)`;
      else if (builder !== c.engine) note = `the ${c.engine} engine has no ${c.strategy} builder: built by ${builder}`;

      if (c.leaks && leak.length === 0 && note === null)
        note = 'no edge or vertex shared inside the mesh to aim leak rays at: leaks not measured';
      engine.prepare(tree);
      // Counted passes (untimed: counters cost time); they also warm the traversal for this tree.
      const cc = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
      const ic = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
      const nc = camera.length / 6,
        ni = incoherent.length / 6;
      await checkpoint();
      engine.traceClosest(tree, camera, outT.subarray(0, nc), outPrim.subarray(0, nc), {
        triangle: c.triangle,
        counters: cc,
      });
      const camAnswers = [outT.slice(0, nc), outPrim.slice(0, nc)] as const;
      step();
      await checkpoint();
      const hits = engine.traceClosest(tree, incoherent, outT.subarray(0, ni), outPrim.subarray(0, ni), {
        triangle: c.triangle,
        counters: ic,
      });
      const incAnswers = [outT.slice(0, ni), outPrim.slice(0, ni)] as const;
      step();
      if (compared.has(c.id)) answers.set(c.id, [camAnswers[0], camAnswers[1], incAnswers[0], incAnswers[1]]);
      let answersMatch: boolean | null = null;
      let mismatches = 0;
      if (c.compareWith) {
        const ref = answers.get(c.compareWith);
        if (ref) {
          const cmp = (a: Float64Array, b: Float64Array, p: Int32Array, q: Int32Array): void => {
            const ab = new Uint32Array(a.buffer, a.byteOffset, a.length);
            const bb = new Uint32Array(b.buffer, b.byteOffset, b.length);
            for (let i = 0; i < a.length; i++) if (ab[i] !== bb[i] || p[i] !== q[i]) mismatches++;
          };
          cmp(camAnswers[0], ref[0], camAnswers[1], ref[1]);
          cmp(incAnswers[0], ref[2], incAnswers[1], ref[3]);
          answersMatch = mismatches === 0;
        }
      }
      const camTimes: number[] = [];
      const incTimes: number[] = [];
      for (let r = 0; r < options.traceRepeats; r++) {
        if (r >= minTraceRepeats && spent() + camTimes[r - 1] + incTimes[r - 1] > share) break;
        camTimes.push(await timedTrace(engine, tree, camera, c.triangle));
        step();
        incTimes.push(await timedTrace(engine, tree, incoherent, c.triangle));
        step();
      }
      step(2 * (options.traceRepeats - camTimes.length));
      let leaksPerMillion: number | null = null;
      let falseHitsPerMillion: number | null = null;
      let leakExample: PlainRay | null = null;
      if (c.leaks && leak.length > 0) {
        await checkpoint();
        const n = leak.length / 6;
        engine.traceClosest(tree, leak, outT.subarray(0, n), outPrim.subarray(0, n), {
          triangle: c.triangle,
          counters: null,
        });
        let leaks = 0;
        let firstMiss = -1;
        let firstThrough = -1;
        for (let i = 0; i < n; i++)
          if (outPrim[i] < 0 || outT[i] > 1 + BEYOND) {
            if (outPrim[i] < 0 && firstMiss < 0) firstMiss = i;
            if (outPrim[i] >= 0 && firstThrough < 0) firstThrough = i;
            leaks++;
          }
        // The example is a ray that misses the mesh outright when there is one (the clearest leak to look at),
        // else one that passed through to a farther triangle.
        if (leaks > 0) leakExample = rayAt(leak, firstMiss >= 0 ? firstMiss : firstThrough);
        leaksPerMillion = (leaks / n) * 1e6;
      }
      if (c.leaks) step();
      if (c.leaks && miss.flat.length > 0) {
        await checkpoint();
        const n = miss.flat.length / 6;
        engine.traceClosest(tree, miss.flat, outT.subarray(0, n), outPrim.subarray(0, n), {
          triangle: c.triangle,
          counters: null,
        });
        let falseHits = 0;
        for (let i = 0; i < n; i++) if (outPrim[i] === miss.triangle[i]) falseHits++;
        falseHitsPerMillion = (falseHits / n) * 1e6;
      }
      if (c.leaks) step();
      const camMs = timingOf(camTimes);
      const incMs = timingOf(incTimes);
      const row: MeasureRow = {
        id: c.id,
        label: c.label,
        knobs: c.knobs,
        kind: c.kind,
        strategy: c.strategy,
        bins: c.bins,
        leafSize: c.leafSize,
        triangle: c.triangle,
        engine: c.engine,
        builder,
        buildMsCold: cold,
        buildMsWarm: buildMs.median,
        buildMs,
        sahCost: refitSah ?? m.sahCost,
        nodes: m.nodes,
        leaves: m.leaves,
        maxDepth: m.maxDepth,
        bytes: m.bytes,
        largestLeaf: m.leafSizeHistogram ? m.leafSizeHistogram.length - 1 : null,
        meanLeafSize: m.leafSizeHistogram && m.leaves > 0 ? leafTriangles(m.leafSizeHistogram) / m.leaves : null,
        boxTestsPerRay: ni > 0 ? ic.boxTests / ni : 0,
        triangleTestsPerRay: ni > 0 ? ic.triangleTests / ni : 0,
        boxTestsPerRayCamera: nc > 0 ? cc.boxTests / nc : 0,
        triangleTestsPerRayCamera: nc > 0 ? cc.triangleTests / nc : 0,
        mraysCamera: nc / (camMs.median * 1000),
        mraysIncoherent: ni / (incMs.median * 1000),
        traceMsCamera: camMs,
        traceMsIncoherent: incMs,
        usPerRay: ni > 0 ? (incMs.median * 1000) / ni : 0,
        hitFractionIncoherent: ni > 0 ? hits / ni : 0,
        leaksPerMillion,
        leakRays: c.leaks ? leak.length / 6 : 0,
        falseHitsPerMillion,
        missRays: c.leaks ? miss.flat.length / 6 : 0,
        leakExample,
        answersMatch,
        mismatches,
        deformAmplitude: c.kind === 'build' ? null : options.deformAmplitude,
        note,
      };
      rows.push(row);
      host.onRow?.(row);
      const next = configs[ci + 1];
      if (!next || next.sameTreeAs !== c.id) {
        engine.dispose(tree);
        kept = null;
      }
    }
  } finally {
    if (kept) kept.engine.dispose(kept.tree);
  }
  return {
    rows,
    triangles,
    engine: host.engine,
    otherEngine: other ? otherName : null,
    options,
    elapsedMs: now() - t0,
    budgetMs: budget,
    rayCounts: {
      camera: camera.length / 6,
      incoherent: incoherent.length / 6,
      leak: leak.length / 6,
      miss: miss.flat.length / 6,
    },
  };
}

export type { HeatmapRequest };
