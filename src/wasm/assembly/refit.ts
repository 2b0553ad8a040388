// Refit: recompute every node box bottom-up after the vertices moved, keeping the topology.
// Children always sit after their parent (depth-first layout), so one reverse sweep over the nodes
// sees both children of a node before the node itself (refitFromLeafIndices, at the end of this file).
// Min/max of f32 values are exact, so no outward rounding is needed here.

import { NODE_BYTES, W_LINK_OFF, W_META_OFF } from './layout';
import { minSignedZero, maxSignedZero } from './minmax';

/** Index of the first NaN or infinite float among `count` f32 at ptr, or -1. */
export function firstNonFinite(ptr: usize, count: u32): i32 {
  for (let i: u32 = 0; i < count; i++) {
    const x = load<f32>(ptr + ((<usize>i) << 2));
    if (x - x != 0) return <i32>i;
  }
  return -1;
}

function halfAreaAt(o: usize): f64 {
  const dx = <f64>load<f32>(o, 12) - <f64>load<f32>(o);
  const dy = <f64>load<f32>(o, 16) - <f64>load<f32>(o, 4);
  const dz = <f64>load<f32>(o, 20) - <f64>load<f32>(o, 8);
  return dx * dy + dy * dz + dz * dx;
}

/** SAH cost exactly as sahCost() of src/core/metrics.ts (same summation order, same zero-area fallback). */
export function sahCostOf(nodes: usize, nodeCount: u32, ct: f64, ci: f64): f64 {
  if (nodeCount == 0) return 0;
  let inner: f64 = 0,
    leaf: f64 = 0,
    innerCount: f64 = 0,
    primSum: f64 = 0;
  for (let i: u32 = 0; i < nodeCount; i++) {
    const o = nodes + <usize>i * NODE_BYTES;
    const count = load<u32>(o, W_META_OFF) >>> 2;
    const a = halfAreaAt(o);
    if (count == 0) {
      inner += a;
      innerCount += 1;
    } else {
      leaf += a * <f64>count;
      primSum += <f64>count;
    }
  }
  const root = halfAreaAt(nodes);
  if (root > 0) return (ct * inner + ci * leaf) / root;
  return ct * innerCount + ci * primSum;
}

/**
 * Leaf-order vertex indices: lidx[3k + j] = vertex j of triangle prims[k] (idx = 0: non-indexed). Built once per
 * resident tree so each refit reads them sequentially instead of chasing prims -> indices.
 */
export function leafVertexIndices(idx: usize, prims: usize, triCount: u32, lidx: usize): void {
  for (let k: u32 = 0; k < triCount; k++) {
    const p = load<u32>(prims + ((<usize>k) << 2));
    const dst = lidx + <usize>k * 12;
    for (let j: u32 = 0; j < 3; j++) {
      store<u32>(dst + ((<usize>j) << 2), idx != 0 ? load<u32>(idx + ((<usize>p * 3 + j) << 2)) : p * 3 + j);
    }
  }
}

/**
 * Refit straight from the vertex positions, through the leaf-order vertex indices of leafVertexIndices: each leaf
 * copies its triangles' vertices into the leaf-order triangle copy `tri` (36 B per primitive slot, as trace.ts
 * gatherTriangles) and takes their bounds; inner nodes take the union of their children. SIMD boxes: each vertex
 * is one f32x4 load (lane 3 = the next float in memory, never used), leaves and inner nodes
 * accumulate with minSignedZero / maxSignedZero (exactly Math.min / Math.max per lane, as src/core/refit.ts; the
 * glue has checked the positions are finite). Each node box is written with one 16-byte and one 8-byte store.
 * The traversal entries that copy the boxes (aux.ts) are brought up to date by the glue before the next query.
 */
export function refitFromLeafIndices(nodes: usize, nodeCount: u32, pos: usize, lidx: usize, tri: usize): void {
  const inf = f32x4.splat(Infinity);
  const ninf = f32x4.splat(-Infinity);
  for (let i: i32 = <i32>nodeCount - 1; i >= 0; i--) {
    const base = nodes + <usize>i * NODE_BYTES;
    const meta = load<u32>(base, W_META_OFF);
    const link = load<u32>(base, W_LINK_OFF);
    const count = meta >>> 2;
    let mn: v128, mx: v128;
    if (count != 0) {
      mn = inf;
      mx = ninf;
      const vEnd = (link + count) * 3;
      for (let v: u32 = link * 3; v < vEnd; v++) {
        // Reads 4 bytes past the vertex (inside linear memory: the glue places more regions after positions).
        const p = v128.load(pos + <usize>load<u32>(lidx + ((<usize>v) << 2)) * 12);
        const dst = tri + <usize>v * 12;
        v128.store64_lane(dst, p, 0);
        v128.store32_lane(dst, p, 2, 8);
        mn = minSignedZero(mn, p);
        mx = maxSignedZero(mx, p);
      }
    } else {
      const a = base + NODE_BYTES;
      const b = nodes + <usize>link * NODE_BYTES;
      // Lanes 0..2 of the +0 vectors are the minima, lane 3 and lanes 0..1 of the +16 vectors the maxima.
      const a0 = v128.load(a),
        b0 = v128.load(b);
      const a1 = v128.load(a, 16),
        b1 = v128.load(b, 16);
      mn = minSignedZero(a0, b0);
      const hi0 = maxSignedZero(a0, b0);
      const hi1 = maxSignedZero(a1, b1);
      // mx = (maxX, maxY, maxZ, _) gathered from hi0 lane 3 and hi1 lanes 0, 1.
      mx = v128.shuffle<f32>(hi0, hi1, 3, 4, 5, 5);
    }
    // Words 0..3 = minX, minY, minZ, maxX; words 4..5 = maxY, maxZ (words 6..7, link and meta, untouched).
    v128.store(base, v128.shuffle<f32>(mn, mx, 0, 1, 2, 4));
    v128.store64_lane(base, v128.shuffle<f32>(mx, mx, 1, 2, 1, 2), 0, 16);
  }
}
