/**
 * The engine the worker builds scene trees with: the TypeScript core, or the WASM core (src/wasm/engine.ts) behind
 * the same interface. 'auto' picks WASM for meshes of at least WASM_TRIANGLE_THRESHOLD triangles; the user can force
 * either. When WASM cannot load, the TS core is used and the reason is given (in auto mode too, whatever the size:
 * the page says so in its stats and status line).
 * Recorded builds and rays always run the instrumented TypeScript core (src/core/record): the trees are identical
 * by the mirror rules, and only the TS code carries the recorder hooks. The scene's other rays (the fast answer of a
 * recorded ray, the heatmap) are answered by the scene's engine (Engine.rays): WASM when the WASM engine was picked,
 * whichever core built the tree (the queries read any tree in the shared node format).
 */
import { anyHit, buildBVH, closestHit, type Hit, type QueryOptions, type Ray } from '../core';
import { invalidateTraversalCache, traversalEntryBytes } from '../core/query/traverse';
import { computeHeatmap, type HeatmapRequest, type HeatmapResult } from '../core/heatmap';
import type { BVH, BuildOptions, Mesh } from '../core/types';
import type { EngineChoice, EngineName } from './protocol';
import type * as WasmEngineModule from '../wasm/engine';
import type { WasmTree } from '../wasm/engine';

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
  /** Bytes of the traversal entries this engine laid out for the tree (0 before its first query). */
  traversalBytes(bvh: BVH): number;
  /**
   * Code that changes a scene tree in place (a refit moves its boxes and its leaf triangle copy) must call this,
   * or a WASM engine would keep answering from its resident copy of the old tree.
   */
  treeChanged(bvh: BVH): void;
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

/**
 * The worker's trees must carry their leaf-order triangles: without them a query would gather the copy from the
 * empty mesh and every ray would miss, silently. A tree that lacks them is a bug in the code that made it: say so.
 */
export function requireLeafTriangles(bvh: BVH): BVH {
  const tris = bvh.leafTriangles;
  if (tris === undefined || tris.length !== 9 * bvh.primIndices.length)
    throw new Error('the tree lacks its leaf-order triangle copy (bvh.leafTriangles): its rays cannot be answered');
  return bvh;
}

export const tsRays: RayEngine = {
  name: 'ts',
  closestHit: (bvh, ray, hit, options) => closestHit(requireLeafTriangles(bvh), EMPTY_MESH, ray, hit, options),
  anyHit: (bvh, ray, options) => anyHit(requireLeafTriangles(bvh), EMPTY_MESH, ray, options),
  heatmap: (bvh, req) => computeHeatmap(requireLeafTriangles(bvh), EMPTY_MESH, req),
  // The first query of a tree lays out its traversal entries (src/core/query/child-pairs.ts): do it now.
  warmUp: (bvh) => void anyHit(requireLeafTriangles(bvh), EMPTY_MESH, WARM_UP_RAY),
  traversalBytes: (bvh) => traversalEntryBytes(bvh),
  treeChanged: (bvh) => invalidateTraversalCache(bvh),
};

export const tsEngine: Engine = {
  name: 'ts',
  build: (mesh, options) => ({ bvh: buildBVH(mesh, options), builder: 'ts' }),
  rays: tsRays,
};

/** What the worker needs from src/wasm/engine.ts. */
export interface WasmModule {
  WASM_TRIANGLE_THRESHOLD: number;
  createWasmEngine: typeof WasmEngineModule.createWasmEngine;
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

export type WasmLoader = () => Promise<WasmModule>;

const defaultWasmLoader: WasmLoader = () => import('../wasm/engine');

interface LoadedEngine {
  engine: Engine;
  threshold: number;
  /** The WASM engine's warm-up (src/wasm/engine.ts), when it has one. */
  warmUp?: (expectedTriangles: number) => void;
}

export interface EnginePick {
  engine: Engine;
  /** Why the choice differs from what was asked or what auto would pick (WASM unavailable), or null. */
  notice: string | null;
}

/** Picks and loads engines; caches the WASM engine once loaded. */
export class EngineSelector {
  private wasm: Promise<LoadedEngine | string> | null = null;
  /** The largest mesh the WASM engine was warmed up for (warming again for a smaller one gains nothing). */
  private warmedFor = 0;

  /** loader null: a build without the WASM core (tests of the TS-only paths); auto then picks TS and says nothing. */
  constructor(private readonly loader: WasmLoader | null = defaultWasmLoader) {}

  private loadWasm(): Promise<LoadedEngine | string> {
    if (this.wasm) return this.wasm;
    const loader = this.loader;
    this.wasm = (async () => {
      if (!loader) return 'the WASM core is not part of this build';
      try {
        const mod = await loader();
        const made = await mod.createWasmEngine();
        const rays = made.rays;
        const engine: Engine = {
          name: 'wasm',
          build: (mesh, options) => {
            const tree = made.build(mesh, options) as WasmTree;
            return { bvh: tree.bvh, builder: tree.builder };
          },
          rays: {
            name: 'wasm',
            closestHit: (bvh, ray, hit, options) => rays.closestHit(bvh, ray, hit, options),
            anyHit: (bvh, ray, options) => rays.anyHit(bvh, ray, options),
            heatmap: (bvh, req) => rays.heatmap(bvh, req),
            warmUp: (bvh) => rays.warmUp(bvh),
            traversalBytes: (bvh) => rays.traversalBytes(bvh),
            treeChanged: (bvh) => rays.treeChanged(bvh),
          },
        };
        return { engine, threshold: mod.WASM_TRIANGLE_THRESHOLD, warmUp: (n: number) => void made.warmUp(n) };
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
      // Said in auto mode too, at any size: the failed module cannot tell its threshold, and a silent fallback
      // would leave the stats claiming a choice that was never made.
      return { engine: tsEngine, notice: `WASM engine unavailable: ${w}; using the TypeScript core.` };
    }
    if (choice === 'wasm' || triangles >= w.threshold) return { engine: w.engine, notice: null };
    return { engine: tsEngine, notice: null };
  }
}
