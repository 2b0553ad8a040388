/** The Engine (see engine.ts) backed by the pure TypeScript core in src/core. */
import { type Ray, anyHit, buildBVH, computeMetrics, refit, traceClosestBatch } from '../core/index';
import { rayFromArray } from '../core/query/traverse';
import type { RefitResult } from '../core/refit';
import type { BVH, BuildOptions, Mesh, Strategy } from '../core/types';
import type { Engine, EngineMetrics, EngineTree, TraceOptions } from './engine';

class TsTree implements EngineTree {
  constructor(
    readonly bvh: BVH,
    readonly mesh: Mesh,
  ) {}
  get strategy(): Strategy {
    return this.bvh.strategy;
  }
  get triangleCount(): number {
    return this.bvh.triangleCount;
  }
}

function asTsTree(tree: EngineTree): TsTree {
  if (!(tree instanceof TsTree)) throw new TypeError('this tree was not built by the TypeScript engine');
  return tree;
}

// Reused by traceAny: no allocation per ray.
const scratchRay: Ray = { ox: 0, oy: 0, oz: 0, dx: 0, dy: 0, dz: 0, tMin: 0, tMax: Infinity };

/** The TS engine; refit (after mesh.positions changed in place) as the WASM engine has it. */
export function createTsEngine(): Engine & { refit(tree: EngineTree): RefitResult } {
  return {
    name: 'ts',
    build(mesh: Mesh, options: BuildOptions): EngineTree {
      return new TsTree(buildBVH(mesh, options), mesh);
    },
    metrics(tree: EngineTree): EngineMetrics {
      return computeMetrics(asTsTree(tree).bvh);
    },
    traceClosest(tree, rays, outT, outPrim, options: TraceOptions): number {
      const t = asTsTree(tree);
      return traceClosestBatch(t.bvh, t.mesh, rays, outT, outPrim, options);
    },
    traceAny(tree, rays, outHit, options: TraceOptions): number {
      const t = asTsTree(tree);
      const n = (rays.length / 6) | 0;
      let hits = 0;
      for (let i = 0; i < n; i++) {
        const hit = anyHit(t.bvh, t.mesh, rayFromArray(scratchRay, rays, 6 * i), options);
        outHit[i] = hit ? 1 : 0;
        if (hit) hits++;
      }
      return hits;
    },
    prepare(tree: EngineTree): void {
      // One batch ray lays out the tree's child-pair entries and leaf-order triangles (cached per tree).
      const t = asTsTree(tree);
      traceClosestBatch(t.bvh, t.mesh, prepareRay, new Float64Array(1), new Int32Array(1));
    },
    refit(tree: EngineTree): RefitResult {
      const t = asTsTree(tree);
      return refit(t.bvh, t.mesh);
    },
    dispose(): void {},
  };
}

const prepareRay = new Float64Array([0, 0, 0, 0, 0, 1]);
