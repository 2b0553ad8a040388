/**
 * The WASM core as an Engine (src/cli/engine.ts): what `bvhlab stats|trace|bench --core wasm` and the worker use.
 * Builds ('median', 'sah-binned'), refits, batch traces, and the worker's exact per-ray queries and heatmaps (rays)
 * run in WebAssembly (src/wasm/wasm-core.ts); the trees are plain BVH objects in the shared node format, so they
 * interoperate with the TypeScript core.
 *
 * The strategy the WASM core does not build ('sah-sweep') is built by the TypeScript core and then traced
 * in WASM; such a tree reports builder = 'ts'.
 */
import { buildBVH } from '../core/build/index';
import type { HeatmapRequest, HeatmapResult } from '../core/heatmap';
import { computeMetrics } from '../core/metrics';
import type { Hit, Ray } from '../core/query/traverse';
import type { RefitResult } from '../core/refit';
import type { BuildOptions, BVH, Mesh, Strategy } from '../core/types';
import type { Engine, EngineMetrics, EngineTree, TraceOptions } from '../cli/engine';
import type { LoadOptions } from './load';
import { createWasmCore, type WasmCore, type WasmQueryOptions } from './wasm-core';

/**
 * Mesh size (triangles) from which the worker should use the WASM engine: WASM was faster than the TS engine on
 * "build (sah-binned) + trace 4096 incoherent rays" at every size measured. `npx tsx bench/wasm-bench.ts --only
 * threshold` (2-core shared machine, load ~10, medians of 12 rounds after 3 warm-up rounds), WASM / TS time:
 *   12 tris 1.00 / 5.33 ms, 30 tris 1.07 / 2.06 ms, 132 tris 1.57 / 2.87 ms, 506 tris 2.26 / 10.50 ms,
 *   2070 tris 7.42 / 23.49 ms, 8190 tris 16.0 / 39.3 ms, 32760 tris 69 / 209 ms, 131044 tris 197 / 440 ms.
 * So the crossover lies below 12 triangles; 32 keeps the tiny teaching scenes (where both take about a millisecond
 * and the TS core can also record the build) on the TS engine. The one-time module load (13 KB) is not included.
 */
export const WASM_TRIANGLE_THRESHOLD = 32;

/** Strategies built inside WASM (the others fall back to the TS builder, see builder). */
export const WASM_STRATEGIES: readonly Strategy[] = ['median', 'sah-binned', 'lbvh'];

export class WasmTree implements EngineTree {
  constructor(
    readonly bvh: BVH,
    readonly mesh: Mesh,
    /** Which core built the tree ('ts' for strategies WASM does not build). */
    readonly builder: 'wasm' | 'ts',
  ) {}
  get strategy(): Strategy {
    return this.bvh.strategy;
  }
  get triangleCount(): number {
    return this.bvh.triangleCount;
  }
}

function asWasmTree(tree: EngineTree): WasmTree {
  if (!(tree instanceof WasmTree)) throw new TypeError('this tree was not built by the WASM engine');
  return tree;
}

/**
 * Exact single-ray queries and heatmaps in WASM on trees that carry their leaf-order triangles (bvh.leafTriangles),
 * so no mesh is needed: what the worker answers the page's rays with when WASM built the scene's tree. Same answers
 * and counters as the TS core's closestHit / anyHit / computeHeatmap (src/wasm/assembly/rays.ts).
 */
export interface WasmRays {
  readonly name: 'wasm';
  closestHit(bvh: BVH, ray: Ray, hit: Hit, options?: WasmQueryOptions): boolean;
  anyHit(bvh: BVH, ray: Ray, options?: WasmQueryOptions): boolean;
  heatmap(bvh: BVH, req: HeatmapRequest): HeatmapResult;
  /**
   * Makes the tree resident and lays out its traversal entries now (what the first query would do: about 0.4 s of
   * fresh memory for a 2M-triangle tree), so the worker can do it while the user looks at the new scene.
   */
  warmUp(bvh: BVH): void;
  /** Bytes of the traversal entries laid out in linear memory for the tree (0 before its first query). */
  traversalBytes(bvh: BVH): number;
  /**
   * The tree was changed in place by other code (a TS refit): drop its resident copy, so the next query uploads
   * it again (otherwise it would trace the old boxes and triangles).
   */
  treeChanged(bvh: BVH): void;
}

/** Any ray: warmUp only needs a query to run, not its answer. */
const WARM_UP_RAY: Ray = { ox: 0, oy: 0, oz: 0, dx: 0, dy: 0, dz: 1, tMin: 0, tMax: Infinity };

/**
 * Triangles of the warm-up builds: enough loop iterations for V8 to tier the builders' functions up from the
 * baseline compiler (Liftoff) to the optimizing one (TurboFan) before the real build, a few ms each.
 */
export const WARM_UP_TRIANGLES = 16_384;

/** About how many bytes of linear memory a build of n triangles uses (wasm-core.ts layout: scene + scratch). */
export function buildBytesFor(triangles: number): number {
  // positions (~6 B/tri for a closed mesh), indices 12, prims 4, nodes 64 (2n - 1 nodes of 32 B), leaf-order
  // triangles 36, records 32, work stack 16, median keys 8, plus slack.
  return Math.ceil(triangles * 180) + (1 << 20);
}

/** A seeded soup of small random triangles in the unit cube (the same every time). */
function warmUpMesh(n: number): Mesh {
  let s = 0x9e3779b9;
  const rnd = () => (s = (Math.imul(s, 1664525) + 1013904223) >>> 0) / 2 ** 32;
  const positions = new Float32Array(9 * n);
  for (let t = 0; t < n; t++) {
    const x = rnd();
    const y = rnd();
    const z = rnd();
    for (let v = 0; v < 3; v++) {
      positions[9 * t + 3 * v] = x + 0.01 * rnd();
      positions[9 * t + 3 * v + 1] = y + 0.01 * rnd();
      positions[9 * t + 3 * v + 2] = z + 0.01 * rnd();
    }
  }
  return { positions, indices: null };
}

export interface WarmUpReport {
  /** Time of the warm-up builds. */
  buildsMs: number;
  /** Time of growing and first-touching the memory for the expected mesh. */
  memoryMs: number;
}

export interface WasmEngine extends Engine {
  readonly name: 'wasm';
  /**
   * Gets the engine ready for a first build of about `expectedTriangles` triangles (0: unknown): runs small builds
   * with every WASM strategy (so the hot functions are compiled by the optimizing tier) and grows the memory to what
   * that build needs, touching each page (so the build does not pay for either). Meant to run while the mesh is
   * still downloading or parsing. Returns what it took.
   */
  warmUp(expectedTriangles?: number): WarmUpReport;
  /** The core underneath, for BVH-level calls (build/trace/refit any BVH object, TS-built ones included). */
  readonly core: WasmCore;
  /** Per-ray queries and heatmaps for the worker (see WasmRays). */
  readonly rays: WasmRays;
  /** Refit the tree after mesh.positions changed in place (same triangles). */
  refit(tree: EngineTree): RefitResult;
}

export async function createWasmEngine(options?: LoadOptions): Promise<WasmEngine> {
  const core = await createWasmCore(options);
  const rays: WasmRays = {
    name: 'wasm',
    closestHit: (bvh, ray, hit, options) => core.closestHit(bvh, null, ray, hit, options),
    anyHit: (bvh, ray, options) => core.anyHit(bvh, null, ray, options),
    heatmap: (bvh, req) => core.heatmap(bvh, null, req),
    warmUp: (bvh) => void core.anyHit(bvh, null, WARM_UP_RAY),
    traversalBytes: (bvh) => core.traversalBytes(bvh),
    treeChanged: (bvh) => core.release(bvh),
  };
  const warmUp = (expectedTriangles = 0): WarmUpReport => {
    const t0 = performance.now();
    const mesh = warmUpMesh(WARM_UP_TRIANGLES);
    for (const strategy of WASM_STRATEGIES) core.release(core.build(mesh, { strategy, maxLeafSize: 4 }));
    const t1 = performance.now();
    if (expectedTriangles > 0) core.preallocate(buildBytesFor(expectedTriangles));
    return { buildsMs: t1 - t0, memoryMs: performance.now() - t1 };
  };
  return {
    name: 'wasm',
    core,
    rays,
    warmUp,
    build(mesh: Mesh, buildOptions: BuildOptions): EngineTree {
      const strategy = buildOptions.strategy ?? 'sah-binned';
      if (WASM_STRATEGIES.includes(strategy)) return new WasmTree(core.build(mesh, buildOptions), mesh, 'wasm');
      return new WasmTree(buildBVH(mesh, buildOptions), mesh, 'ts');
    },
    metrics(tree: EngineTree): EngineMetrics {
      return computeMetrics(asWasmTree(tree).bvh);
    },
    traceClosest(tree, rays, outT, outPrim, traceOptions: TraceOptions): number {
      const t = asWasmTree(tree);
      return core.traceClosest(t.bvh, t.mesh, rays, outT, outPrim, traceOptions);
    },
    traceAny(tree, rays, outHit, traceOptions: TraceOptions): number {
      const t = asWasmTree(tree);
      return core.traceAny(t.bvh, t.mesh, rays, outHit, traceOptions);
    },
    refit(tree: EngineTree): RefitResult {
      const t = asWasmTree(tree);
      return core.refit(t.bvh, t.mesh);
    },
    prepare(tree: EngineTree): void {
      const t = asWasmTree(tree);
      core.prepareQueries(t.bvh, t.mesh);
    },
    dispose(tree: EngineTree): void {
      core.release(asWasmTree(tree).bvh);
    },
  };
}
