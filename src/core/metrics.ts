/**
 * Tree metrics: SAH cost normalized by the root area, node/leaf/triangle counts, depths, leaf-size histogram, bytes.
 *
 * SAH cost = (C_trav * sum over inner nodes of area + C_tri * sum over leaves of area * triangle count) / root area
 * (MacDonald and Booth 1990). When the root box has zero area (all triangles on one point or one line) every box
 * has zero area and the cost is taken as its limit for a uniformly shrinking tree: C_trav * inner + C_tri * sum count.
 */
import { NODE_WORDS } from './format';
import type { BVH } from './types';

export interface BVHMetrics {
  triangles: number;
  nodes: number;
  leaves: number;
  maxDepth: number;
  /** Mean depth of the leaves (root = depth 0), unweighted. */
  meanLeafDepth: number;
  sahCost: number;
  /** Bytes held by the tree: nodes + primIndices + the leaf-ordered triangle copy when present. */
  bytes: number;
  /** leafSizeHistogram[k] = number of leaves holding k triangles. */
  leafSizeHistogram: number[];
}

function boxHalfArea(f32: Float32Array, o: number): number {
  const dx = f32[o + 3] - f32[o];
  const dy = f32[o + 4] - f32[o + 1];
  const dz = f32[o + 5] - f32[o + 2];
  return dx * dy + dy * dz + dz * dx;
}

/** SAH cost of the tree, normalized by the root area (0 for an empty tree). */
export function sahCost(bvh: BVH): number {
  const n = bvh.nodeCount;
  if (n === 0) return 0;
  const f32 = bvh.f32;
  const u32 = bvh.u32;
  const ct = bvh.costTraversal;
  const ci = bvh.costTriangle;
  let inner = 0;
  let leaf = 0;
  let innerCount = 0;
  let primSum = 0;
  for (let i = 0; i < n; i++) {
    const o = i * NODE_WORDS;
    const count = u32[o + 7] >>> 2;
    const a = boxHalfArea(f32, o);
    if (count === 0) {
      inner += a;
      innerCount++;
    } else {
      leaf += a * count;
      primSum += count;
    }
  }
  const root = boxHalfArea(f32, 0);
  if (root > 0) return (ct * inner + ci * leaf) / root;
  return ct * innerCount + ci * primSum;
}

/** All metrics of a tree in one pass (depths via an explicit stack over the depth-first layout). */
export function computeMetrics(bvh: BVH): BVHMetrics {
  const n = bvh.nodeCount;
  const u32 = bvh.u32;
  const hist: number[] = [];
  let leaves = 0;
  let maxDepth = 0;
  let depthSum = 0;
  if (n > 0) {
    // Depth of each node: children of node i are i + 1 and link(i); parents always precede children.
    const depth = new Int32Array(n);
    for (let i = 0; i < n; i++) {
      const o = i * NODE_WORDS;
      const count = u32[o + 7] >>> 2;
      const d = depth[i];
      if (count === 0) {
        depth[i + 1] = d + 1;
        depth[u32[o + 6]] = d + 1;
      } else {
        leaves++;
        depthSum += d;
        if (d > maxDepth) maxDepth = d;
        while (hist.length <= count) hist.push(0);
        hist[count]++;
      }
    }
  }
  const bytes =
    bvh.buffer.byteLength + bvh.primIndices.byteLength + (bvh.leafTriangles ? bvh.leafTriangles.byteLength : 0);
  return {
    triangles: bvh.triangleCount,
    nodes: n,
    leaves,
    maxDepth,
    meanLeafDepth: leaves > 0 ? depthSum / leaves : 0,
    sahCost: sahCost(bvh),
    bytes,
    leafSizeHistogram: hist,
  };
}
