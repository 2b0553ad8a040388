/**
 * The WASM core as an Engine (src/cli/engine.ts): what `bvhlab stats|trace|bench --core wasm` and the worker use.
 * Builds ('median', 'sah-binned'), refits and batch traces run in WebAssembly (src/wasm/wasm-core.ts); the trees
 * are plain BVH objects in the shared node format, so they interoperate with the TypeScript core.
 *
 * Strategies the WASM core does not build ('sah-sweep', 'lbvh') are built by the TypeScript core and then traced
 * in WASM; such a tree reports builder = 'ts'.
 */
import { buildBVH } from '../core/build/index';
import { computeMetrics } from '../core/metrics';
import type { RefitResult } from '../core/refit';
import type { BuildOptions, BVH, Mesh, Strategy } from '../core/types';
import type { Engine, EngineMetrics, EngineTree, TraceOptions } from '../cli/engine';
import type { LoadOptions } from './load';
import { createWasmCore, type WasmCore } from './wasm-core';

/**
 * Mesh size (triangles) from which the WASM engine beats the TypeScript engine on "build (sah-binned) + trace a
 * batch of 4096 incoherent rays". Measured with `npx tsx bench/wasm-bench.ts --threshold` on the 2-core shared
 * machine (noisy; medians of interleaved runs), procedural spheres of 128 .. 65k triangles: WASM was already faster
 * at the smallest size tried (see the bench output table "threshold"), its fixed cost being two memcpy's and one
 * call, so the crossover lies below 128 triangles. The constant keeps a margin above it: below this size both
 * engines take well under a millisecond and the TS engine avoids loading the module at all.
 */
export const WASM_TRIANGLE_THRESHOLD = 2048;

/** Strategies built inside WASM (the others fall back to the TS builder, see builder). */
export const WASM_STRATEGIES: readonly Strategy[] = ['median', 'sah-binned'];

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

export interface WasmEngine extends Engine {
  readonly name: 'wasm';
  /** The core underneath, for BVH-level calls (build/trace/refit any BVH object, TS-built ones included). */
  readonly core: WasmCore;
  /** Refit the tree after mesh.positions changed in place (same triangles). */
  refit(tree: EngineTree): RefitResult;
}

export async function createWasmEngine(options?: LoadOptions): Promise<WasmEngine> {
  const core = await createWasmCore(options);
  return {
    name: 'wasm',
    core,
    build(mesh: Mesh, buildOptions: BuildOptions): EngineTree {
      const strategy = buildOptions.strategy ?? 'sah-binned';
      if (WASM_STRATEGIES.includes(strategy)) return new WasmTree(core.build(mesh, buildOptions), mesh, 'wasm');
      return new WasmTree(buildBVH(mesh, buildOptions), mesh, 'ts');
    },
    metrics(tree: EngineTree): EngineMetrics {
      const m = computeMetrics(asWasmTree(tree).bvh);
      return {
        triangles: m.triangles,
        nodes: m.nodes,
        leaves: m.leaves,
        maxDepth: m.maxDepth,
        meanLeafDepth: m.meanLeafDepth,
        sahCost: m.sahCost,
        bytes: m.bytes,
      };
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
    dispose(tree: EngineTree): void {
      core.release(asWasmTree(tree).bvh);
    },
  };
}
