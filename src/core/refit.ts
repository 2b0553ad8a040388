/**
 * Refit: after the vertices move (same triangles, same topology), recompute every box bottom-up in O(n) and
 * refresh the leaf-ordered triangle copy. In the depth-first layout children always follow their parent, so one
 * backward sweep over the nodes visits children before parents.
 */
import { gatherLeafTriangles } from './build/common';
import { NODE_WORDS } from './format';
import { sahCost } from './metrics';
import { invalidateTraversalCache } from './query/traverse';
import type { BVH, Mesh } from './types';
import { triangleCountOf, validateMesh } from './validate';

export interface RefitResult {
  sahCost: number;
  buildSahCost: number;
  /** sahCost / buildSahCost: how much the tree degraded since it was built (1 = as good as built). */
  qualityRatio: number;
}

export function refit(bvh: BVH, mesh: Mesh): RefitResult {
  validateMesh(mesh);
  if (triangleCountOf(mesh) !== bvh.triangleCount) {
    throw new RangeError(
      `refit needs the same triangles: tree has ${bvh.triangleCount}, mesh ${triangleCountOf(mesh)}`,
    );
  }
  const tris = gatherLeafTriangles(
    mesh,
    bvh.primIndices,
    bvh.leafTriangles && bvh.leafTriangles.length === 9 * bvh.triangleCount
      ? bvh.leafTriangles
      : new Float32Array(9 * bvh.triangleCount),
  );
  bvh.leafTriangles = tris;
  refitBounds(bvh, tris);
  invalidateTraversalCache(bvh);
  const cost = sahCost(bvh);
  const buildCost = bvh.buildSahCost ?? cost;
  return { sahCost: cost, buildSahCost: buildCost, qualityRatio: buildCost > 0 ? cost / buildCost : 1 };
}

/** Recomputes all boxes from the leaf-ordered triangles (f32 values: min/max are exact, no rounding needed). */
export function refitBounds(bvh: BVH, tris: Float32Array): void {
  const f32 = bvh.f32;
  const u32 = bvh.u32;
  for (let i = bvh.nodeCount - 1; i >= 0; i--) {
    const o = i * NODE_WORDS;
    const meta = u32[o + 7];
    let x0: number, y0: number, z0: number, x1: number, y1: number, z1: number;
    if (meta >= 4) {
      const first = u32[o + 6];
      const end = first + (meta >>> 2);
      x0 = y0 = z0 = Infinity;
      x1 = y1 = z1 = -Infinity;
      for (let v = 9 * first; v < 9 * end; v += 3) {
        const x = tris[v];
        const y = tris[v + 1];
        const z = tris[v + 2];
        x0 = Math.min(x0, x);
        x1 = Math.max(x1, x);
        y0 = Math.min(y0, y);
        y1 = Math.max(y1, y);
        z0 = Math.min(z0, z);
        z1 = Math.max(z1, z);
      }
    } else {
      const l = o + NODE_WORDS;
      const r = u32[o + 6] * NODE_WORDS;
      x0 = Math.min(f32[l], f32[r]);
      y0 = Math.min(f32[l + 1], f32[r + 1]);
      z0 = Math.min(f32[l + 2], f32[r + 2]);
      x1 = Math.max(f32[l + 3], f32[r + 3]);
      y1 = Math.max(f32[l + 4], f32[r + 4]);
      z1 = Math.max(f32[l + 5], f32[r + 5]);
    }
    f32[o] = x0;
    f32[o + 1] = y0;
    f32[o + 2] = z0;
    f32[o + 3] = x1;
    f32[o + 4] = y1;
    f32[o + 5] = z1;
  }
}
