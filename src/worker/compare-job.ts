/**
 * The worker's 'compare' job: runs the core's comparison measurement (src/core/measure) on the current scene's
 * mesh, streaming progress and one row per configuration, and stops at the next checkpoint (between build repeats
 * and ray chunks, at most ~30 ms apart) once the request is stale: cancelled by compare-cancel or superseded. A
 * stopped run is acknowledged with compare-cancelled, so the page knows the worker's work has ended.
 *
 * Engines: the TS engine of src/cli/ts-engine.ts and the WASM engine of src/wasm/engine.ts (a new instance for each
 * cold build), the same objects `bvhlab compare` measures with.
 */
import { MeasureCancelled, PRESETS, presetOptions, runComparison, type MeasureEngine } from '../core/measure/index';
import type { EngineName, MeasureOptions } from '../core/measure/types';
import type { Mesh } from '../core/types';
import { triangleCountOf } from '../core/validate';
import type { EnginePick } from './engine';
import type { EngineChoice, FromWorker, ToWorker } from './protocol';

export interface CompareJobDeps {
  stale(): boolean;
  send(msg: FromWorker): void;
  yieldToEvents(): Promise<void>;
  pickEngine(choice: EngineChoice, triangles: number): Promise<EnginePick>;
}

/**
 * The WASM module, compiled once per worker: each engine is a new instance of it (fresh memory, no resident tree),
 * which is what the cold build measures; recompiling the bytes each time would time the compiler, not the build.
 */
let wasmModule: Promise<WebAssembly.Module | null> | null = null;

function compiledWasm(): Promise<WebAssembly.Module | null> {
  wasmModule ??= (async () => {
    try {
      const res = await fetch(new URL('../wasm/build/bvh.wasm', import.meta.url));
      return res.ok ? await WebAssembly.compile(await res.arrayBuffer()) : null;
    } catch {
      return null; // Node (unit tests): the engine reads the file itself
    }
  })();
  return wasmModule;
}

async function makeEngine(name: EngineName): Promise<MeasureEngine | null> {
  if (name === 'ts') return (await import('../cli/ts-engine')).createTsEngine();
  try {
    const source = await compiledWasm();
    return await (await import('../wasm/engine')).createWasmEngine(source ? { source } : undefined);
  } catch {
    return null;
  }
}

/** Runs one comparison; resolves true when it ran to the end, false when it was stopped (and acknowledged). */
export async function runCompareJob(
  job: Extract<ToWorker, { type: 'compare' }>,
  mesh: Mesh,
  deps: CompareJobDeps,
): Promise<boolean> {
  const { req } = job;
  if (!(req.preset in PRESETS)) throw new Error(`compare: unknown preset "${String(req.preset)}"`);
  const triangles = triangleCountOf(mesh);
  // The engine the scene would use ('auto' = WASM from its threshold), falling back to TS when WASM cannot load.
  const pick = await deps.pickEngine(req.engine, triangles);
  let engine: EngineName = pick.engine.name;
  if (engine === 'wasm' && !(await makeEngine('wasm'))) engine = 'ts';
  if (pick.notice) deps.send({ type: 'notice', gen: job.gen, message: pick.notice });
  const options: MeasureOptions = {
    ...presetOptions(req.preset, null),
    camera: req.camera,
    ...(req.knobs ? { knobs: req.knobs } : {}),
    ...(req.deformAmplitude !== undefined ? { deformAmplitude: req.deformAmplitude } : {}),
  };
  let lastProgress = -Infinity;
  try {
    const r = await runComparison(mesh, options, {
      engine,
      makeEngine,
      cancelled: deps.stale,
      yieldToHost: deps.yieldToEvents,
      // At most ten progress messages a second (each is a task on the page's main thread), and always the last.
      onProgress: (progress) => {
        const t = performance.now();
        if (t - lastProgress < 100 && progress.fraction < 1) return;
        lastProgress = t;
        deps.send({ type: 'compare-progress', gen: job.gen, progress });
      },
      onRow: (row) => deps.send({ type: 'compare-row', gen: job.gen, row }),
    });
    deps.send({
      type: 'compare-done',
      gen: job.gen,
      summary: {
        triangles: r.triangles,
        engine: r.engine,
        otherEngine: r.otherEngine,
        preset: req.preset,
        elapsedMs: r.elapsedMs,
        rayCounts: r.rayCounts,
        repeats: options.repeats,
        traceRepeats: options.traceRepeats,
        minRepeats: Math.min(options.minRepeats ?? options.repeats, options.repeats),
        minTraceRepeats: Math.min(options.minTraceRepeats ?? options.traceRepeats, options.traceRepeats),
        budgetMs: Number.isFinite(r.budgetMs) ? r.budgetMs : null,
        deformAmplitude: options.deformAmplitude,
      },
    });
    return true;
  } catch (err) {
    if (!(err instanceof MeasureCancelled)) throw err;
    deps.send({ type: 'compare-cancelled', gen: job.gen });
    return false;
  }
}
