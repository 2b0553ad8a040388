/**
 * The work of a build or a refit counted in steps from the tree it made, following the core's loops
 * (src/core/build/lbvh.ts, sah-binned.ts, src/core/refit.ts). A count is the same on every run, where a timing moves
 * with the machine's load (this machine runs at load 10-30), so the lessons judge their "how much faster" questions
 * on these and show the timings beside them. A step is one triangle read in one pass, or one bin or bucket read in a
 * sweep; the steps of different passes are not equally dear, so a count predicts the order of a timing ratio, not
 * its exact value.
 */
import type { BVH } from '../core/types';

/** The LBVH sort: three radix passes of 10 bits over 30-bit codes, each with a prefix sum over its buckets. */
const RADIX_PASSES = 3;
const RADIX_BUCKETS = 1024;

/**
 * Triangles under node i. Every builder lays a subtree's triangles out contiguously in depth-first order, so they
 * run from its leftmost leaf's first to its rightmost leaf's last.
 */
export function subtreeCount(bvh: BVH, i: number): number {
  const u = bvh.u32;
  let left = i;
  while (u[8 * left + 7] < 4) left++;
  let right = i;
  while (u[8 * right + 7] < 4) right = u[8 * right + 6];
  return u[8 * right + 6] + (u[8 * right + 7] >>> 2) - u[8 * left + 6];
}

/**
 * One LBVH build: the triangles' bounds and centroids (one pass), the centroid bounds and the codes (one pass each),
 * three radix scatters and their prefix sums, a binary search over each inner node's codes (ceil log2 of its range,
 * an upper bound), and the boxes bottom-up (each leaf's triangles, each inner node's two children).
 */
export function lbvhBuildWork(bvh: BVH): number {
  const n = bvh.triangleCount;
  let w = 3 * n + RADIX_PASSES * (n + RADIX_BUCKETS);
  for (let i = 0; i < bvh.nodeCount; i++) {
    const meta = bvh.u32[8 * i + 7];
    w += meta >= 4 ? meta >>> 2 : 2 + Math.ceil(Math.log2(Math.max(1, subtreeCount(bvh, i) - 1)));
  }
  return w;
}

/**
 * One binned SAH build with `bins` bins: the triangles' bounds and centroids, one scan of the root's, then at every
 * node of more than one triangle each triangle dropped into a bin on each of the three axes and the bins swept both
 * ways on each axis (B - 1 steps a sweep, B = min(bins, count)), and at every inner node one more pass to partition
 * its triangles.
 */
export function binnedBuildWork(bvh: BVH, bins: number): number {
  const n = bvh.triangleCount;
  let w = 2 * n;
  for (let i = 0; i < bvh.nodeCount; i++) {
    const count = subtreeCount(bvh, i);
    if (count <= 1) continue;
    w += 3 * count + 3 * 2 * (Math.min(bins, count) - 1);
    if (bvh.u32[8 * i + 7] < 4) w += count;
  }
  return w;
}

/**
 * One refit: the leaf-ordered triangles gathered from the moved vertices (one pass), each leaf's box from its
 * triangles and each inner node's from its two children, and the SAH cost over every node (the quality ratio).
 */
export function refitWork(bvh: BVH): number {
  let w = bvh.triangleCount;
  for (let i = 0; i < bvh.nodeCount; i++) {
    const meta = bvh.u32[8 * i + 7];
    w += (meta >= 4 ? meta >>> 2 : 2) + 1;
  }
  return w;
}
