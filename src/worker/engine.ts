/**
 * The engine the worker builds scene trees with: the TypeScript core, or the WASM core (src/wasm/engine.ts, when
 * present) behind the same interface. 'auto' picks WASM for meshes of at least WASM_TRIANGLE_THRESHOLD triangles;
 * the user can force either. When WASM is asked for but cannot load, the TS core is used and the reason is given.
 * Recorded builds and rays always run the instrumented TypeScript core (src/core/record): the trees are identical
 * by the mirror rules, and only the TS code carries the recorder hooks. The scene's other rays (the fast answer of a
 * recorded ray, the heatmap) are answered by the engine that built the tree (Engine.rays): WASM when WASM built it.
 *
 * Contract expected from src/wasm/engine.ts (any one of these exports is accepted):
 *   export const WASM_TRIANGLE_THRESHOLD: number
 *   export async function createWasmEngine(): Promise<{ build(mesh: Mesh, options: BuildOptions): BVH | { bvh: BVH } }>
 *   (or loadWasmEngine / createEngine with the same shape, or an exported object `wasmEngine` with build()).
 * Optionally the engine has `rays` (see RayEngine: closestHit, anyHit, heatmap on a tree carrying leafTriangles);
 * without it the TS core answers the rays of WASM-built trees too.
 */
import { anyHit, buildBVH, closestHit, type Hit, type QueryOptions, type Ray } from '../core';
import { computeHeatmap, type HeatmapRequest, type HeatmapResult } from '../core/heatmap';
import type { BVH, BuildOptions, Mesh } from '../core/types';
import type { EngineChoice, EngineName } from './protocol';

/**
 * Answers rays on a tree that carries its leaf-order triangles (bvh.leafTriangles; the worker's mesh has gone to
 * the page). Every implementation gives the TS core's answers and counters exactly.
 */
export interface RayEngine {
  readonly name: EngineName;
  closestHit(bvh: BVH, ray: Ray, hit: Hit, options: QueryOptions): boolean;
  anyHit(bvh: BVH, ray: Ray, options: QueryOptions): boolean;
  heatmap(bvh: BVH, req: HeatmapRequest): HeatmapResult;
  /** Prepares the tree for queries ahead of the first one (its traversal entries). */
  warmUp(bvh: BVH): void;
}

export interface Engine {
  readonly name: EngineName;
  /** Builds the tree; `builder` says which core really built it (WASM hands strategies it lacks to TS). */
  build(mesh: Mesh, options: BuildOptions): { bvh: BVH; builder: EngineName };
  /** Answers the rays of the trees this engine built itself (builder === name). */
  readonly rays: RayEngine;
}

/** Queries read the tree's leaf-ordered triangle copy; the mesh itself has been transferred to the page. */
const EMPTY_MESH: Mesh = { positions: new Float32Array(0), indices: null };
/** Any ray: a warm-up only needs a query to run, not its answer. */
const WARM_UP_RAY: Ray = { ox: 0, oy: 0, oz: 0, dx: 0, dy: 0, dz: 1, tMin: 0, tMax: Infinity };

export const tsRays: RayEngine = {
  name: 'ts',
  closestHit: (bvh, ray, hit, options) => closestHit(bvh, EMPTY_MESH, ray, hit, options),
  anyHit: (bvh, ray, options) => anyHit(bvh, EMPTY_MESH, ray, options),
  heatmap: (bvh, req) => computeHeatmap(bvh, EMPTY_MESH, req),
  // The first query of a tree lays out its traversal entries (src/core/query/child-pairs.ts): do it now.
  warmUp: (bvh) => void anyHit(bvh, EMPTY_MESH, WARM_UP_RAY),
};

export const tsEngine: Engine = {
  name: 'ts',
  build: (mesh, options) => ({ bvh: buildBVH(mesh, options), builder: 'ts' }),
  rays: tsRays,
};

/** The engine's `rays` when it has the three query methods, else null. */
function raysOf(made: { rays?: unknown }): RayEngine | null {
  const r = made.rays as Partial<RayEngine> | undefined;
  if (!r || typeof r.closestHit !== 'function' || typeof r.anyHit !== 'function' || typeof r.heatmap !== 'function')
    return null;
  const q = r as RayEngine;
  return {
    name: 'wasm',
    closestHit: (bvh, ray, hit, options) => q.closestHit(bvh, ray, hit, options),
    anyHit: (bvh, ray, options) => q.anyHit(bvh, ray, options),
    heatmap: (bvh, req) => q.heatmap(bvh, req),
    warmUp: typeof r.warmUp === 'function' ? (bvh) => q.warmUp(bvh) : () => {},
  };
}

/** Accepts what a WASM engine's build() returns: a BVH, or a tree object holding one ({ bvh, builder }). */
function unwrapBuilt(r: unknown): { bvh: BVH; builder: EngineName } {
  const o = r as { bvh?: BVH; builder?: string; nodeCount?: number };
  if (o && o.bvh && typeof o.bvh.nodeCount === 'number')
    return { bvh: o.bvh, builder: o.builder === 'ts' ? 'ts' : 'wasm' };
  if (o && typeof o.nodeCount === 'number') return { bvh: r as BVH, builder: 'wasm' };
  throw new Error('the WASM engine returned something that is not a tree');
}

/**
 * preload() starts the WASM load early only for meshes at least this big: below it the scene is a small teaching
 * scene (tens of triangles), where the TS core builds and the WASM core is never needed (nothing loads that the
 * scene does not call for). Every WASM_TRIANGLE_THRESHOLD so far is far below it, so early loads are never wasted.
 */
export const PRELOAD_MIN_TRIANGLES = 1000;

/**
 * Meshes from which preload() also warms the engine up (tier-up builds of about 10 ms, memory for the mesh): for
 * smaller ones the warm-up would take longer than it saves.
 */
export const WARM_UP_MIN_TRIANGLES = 100_000;

/** Used when src/wasm/engine.ts does not say. */
export const DEFAULT_WASM_THRESHOLD = 200_000;

type WasmModule = Record<string, unknown>;
export type WasmLoader = () => Promise<WasmModule>;

// import.meta.glob (not import()) so the build does not fail while src/wasm/engine.ts does not exist yet.
const wasmModules = import.meta.glob('../wasm/engine.ts');

function defaultWasmLoader(): WasmLoader | null {
  const load = wasmModules['../wasm/engine.ts'];
  return load ? (load as WasmLoader) : null;
}

interface LoadedEngine {
  engine: Engine;
  threshold: number;
  /** The WASM engine's warm-up (src/wasm/engine.ts), when it has one. */
  warmUp?: (expectedTriangles: number) => void;
}

export interface EnginePick {
  engine: Engine;
  /** Why the choice differs from what was asked (WASM unavailable), or null. */
  notice: string | null;
}

/** Picks and loads engines; caches the WASM engine once loaded. */
export class EngineSelector {
  private wasm: Promise<LoadedEngine | string> | null = null;
  /** The largest mesh the WASM engine was warmed up for (warming again for a smaller one gains nothing). */
  private warmedFor = 0;

  constructor(private readonly loader: WasmLoader | null = defaultWasmLoader()) {}

  private loadWasm(): Promise<LoadedEngine | string> {
    if (this.wasm) return this.wasm;
    const loader = this.loader;
    this.wasm = (async () => {
      if (!loader) return 'the WASM core is not part of this build';
      try {
        const mod = await loader();
        const threshold =
          typeof mod.WASM_TRIANGLE_THRESHOLD === 'number' ? mod.WASM_TRIANGLE_THRESHOLD : DEFAULT_WASM_THRESHOLD;
        const factory = (mod.createWasmEngine ?? mod.loadWasmEngine ?? mod.createEngine) as (() => unknown) | undefined;
        const made = (factory ? await factory() : mod.wasmEngine) as { build?: unknown; rays?: unknown } | undefined;
        if (!made || typeof made.build !== 'function')
          return 'src/wasm/engine.ts exports no engine with a build() method';
        const raw = made.build.bind(made) as (mesh: Mesh, options: BuildOptions) => unknown;
        const engine: Engine = {
          name: 'wasm',
          build: (mesh, options) => unwrapBuilt(raw(mesh, options)),
          rays: raysOf(made) ?? tsRays,
        };
        const warm = (made as { warmUp?: unknown }).warmUp;
        const warmUp = typeof warm === 'function' ? (n: number) => void warm.call(made, n) : undefined;
        return { engine, threshold, warmUp };
      } catch (err) {
        return `the WASM core failed to load (${err instanceof Error ? err.message : String(err)})`;
      }
    })();
    return this.wasm;
  }

  /**
   * Starts loading (compiling, instantiating, warming) the WASM engine now, when the choice may use it, so it is
   * ready by the time the mesh has been fetched and parsed: the load runs during the fetch's waits.
   */
  preload(choice: EngineChoice, expectedTriangles: number): void {
    if (choice === 'ts' || !this.loader) return;
    if (choice !== 'wasm' && expectedTriangles < PRELOAD_MIN_TRIANGLES) return;
    void this.loadWasm().then((w) => {
      // Warm-up builds and memory for a big mesh, while its file is still downloading or parsing.
      if (typeof w !== 'string' && expectedTriangles >= WARM_UP_MIN_TRIANGLES && expectedTriangles > this.warmedFor) {
        this.warmedFor = expectedTriangles;
        w.warmUp?.(Number.isFinite(expectedTriangles) ? expectedTriangles : 0);
      }
    });
  }

  async pick(choice: EngineChoice, triangles: number): Promise<EnginePick> {
    if (choice === 'ts') return { engine: tsEngine, notice: null };
    if (choice === 'auto' && !this.loader) return { engine: tsEngine, notice: null };
    const w = await this.loadWasm();
    if (typeof w === 'string') {
      const wanted = choice === 'wasm' || triangles >= DEFAULT_WASM_THRESHOLD;
      return { engine: tsEngine, notice: wanted ? `WASM engine unavailable: ${w}; using the TypeScript core.` : null };
    }
    if (choice === 'wasm' || triangles >= w.threshold) return { engine: w.engine, notice: null };
    return { engine: tsEngine, notice: null };
  }
}
