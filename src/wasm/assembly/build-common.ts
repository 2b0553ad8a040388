// Shared machinery of the WASM builders, mirroring src/core/build/common.ts exactly so trees come out
// bit-identical: per-triangle bounds (exact f32 min/max, kept as f32 since they are f32 values) and f64
// centroids 0.5 * (min + max); depth-first emission with an explicit work stack (a node gets its index when
// popped; right child pushed first, so the left child lands at i + 1 and the right child patches its
// parent's link when popped); leaves hold their triangle indices sorted ascending.
//
// One deviation in representation (not in result): instead of an index array into per-triangle tables, the
// WASM builders partition 32-byte RECORDS that carry each triangle's box and index with them,
//   record = [minX, minY, minZ, triangle index (u32) | maxX, maxY, maxZ, unused]   (f32 except the index)
// so every pass over a node's range reads memory sequentially instead of jumping through the index array.
// The box values are the exact f32 min/max, the centroid 0.5 * (min + max) is recomputed in f64 when needed:
// bit-identical to the TS core's f64 tables. At the end the indices are copied out as primIndices.
//
// Memory (all regions laid out by the JS glue, see src/wasm/wasm-core.ts):
//   recs      32 B per triangle (above)
//   nodes     32 B per node, capacity 2n - 1
//   stack     16 B per entry (first, count, parent, depth), capacity n + 1

import { NODE_BYTES, W_LINK_OFF, W_META_OFF, LEAF_AXIS } from './layout';
import { minSignedZero, maxSignedZero } from './minmax';
export { minSignedZero, maxSignedZero };

export const REC_BYTES: usize = 32;
export const REC_ID: usize = 12;

export let recs: usize = 0;
export let nodes: usize = 0;
export let stack: usize = 0;
export let nodeCount: u32 = 0;
export let maxDepth: u32 = 0;
export let sp: u32 = 0;

// Node box and centroid box of the node being processed (f64, like the TS scratch arrays).
export let nbx0: f64 = 0,
  nby0: f64 = 0,
  nbz0: f64 = 0,
  nbx1: f64 = 0,
  nby1: f64 = 0,
  nbz1: f64 = 0;
export let cbx0: f64 = 0,
  cby0: f64 = 0,
  cbz0: f64 = 0,
  cbx1: f64 = 0,
  cby1: f64 = 0,
  cbz1: f64 = 0;

/** Depth of the deepest node of the last build (read by the glue for BVH.maxDepth). */
export function lastMaxDepth(): u32 {
  return maxDepth;
}

/**
 * Triangle records from the f32 vertices (mirrors computePrimData). Returns -1, or the first index position
 * holding a vertex index >= vertexCount (the glue validates first; this is the memory-safety net).
 */
export function prepareRecords(pos: usize, idx: usize, n: u32, vertexCount: u32, recsPtr: usize): i32 {
  for (let t: u32 = 0; t < n; t++) {
    let a: u32, b: u32, c: u32;
    if (idx != 0) {
      const ip = idx + <usize>t * 12;
      a = load<u32>(ip);
      b = load<u32>(ip, 4);
      c = load<u32>(ip, 8);
      if (a >= vertexCount) return <i32>(3 * t);
      if (b >= vertexCount) return <i32>(3 * t + 1);
      if (c >= vertexCount) return <i32>(3 * t + 2);
    } else {
      a = 3 * t;
      b = a + 1;
      c = a + 2;
    }
    // One f32x4 per vertex (lane 3 is the next float in memory, ignored: overwritten below; the last vertex's
    // load reads 4 bytes of the region the glue always places after the positions). Positions are validated
    // finite, so the signed-zero min/max below are exactly Math.min/Math.max per axis (TS computePrimData).
    const va = v128.load(pos + <usize>a * 12),
      vb = v128.load(pos + <usize>b * 12),
      vc = v128.load(pos + <usize>c * 12);
    const r = recsPtr + <usize>t * REC_BYTES;
    v128.store(r, i32x4.replace_lane(minSignedZero(minSignedZero(va, vb), vc), 3, <i32>t));
    v128.store(r, i32x4.replace_lane(maxSignedZero(maxSignedZero(va, vb), vc), 3, 0), 16);
  }
  return -1;
}

/** Copies the record indices out as primIndices (u32 per triangle). */
export function extractPrims(recsPtr: usize, n: u32, primsPtr: usize): void {
  for (let k: u32 = 0; k < n; k++) {
    store<u32>(primsPtr + ((<usize>k) << 2), load<u32>(recsPtr + <usize>k * REC_BYTES, REC_ID));
  }
}

export function beginBuild(recsPtr: usize, nodesPtr: usize, stackPtr: usize): void {
  recs = recsPtr;
  nodes = nodesPtr;
  stack = stackPtr;
  nodeCount = 0;
  maxDepth = 0;
  sp = 0;
}

export function push(first: u32, count: u32, parent: i32, depth: u32): void {
  const e = stack + ((<usize>sp) << 4);
  store<u32>(e, first);
  store<u32>(e, count, 4);
  store<i32>(e, parent, 8);
  store<u32>(e, depth, 12);
  sp++;
}

/** Allocates the node of a popped subtree; a right child patches its parent's link word. */
export function allocNode(parent: i32, depth: u32): u32 {
  const node = nodeCount++;
  if (parent >= 0 && node != <u32>parent + 1) store<u32>(nodes + <usize>parent * NODE_BYTES, node, W_LINK_OFF);
  if (depth > maxDepth) maxDepth = depth;
  return node;
}

/** Swaps the 32-byte records at a and b. */
export function swapRecords(a: usize, b: usize): void {
  const a0 = v128.load(a),
    a1 = v128.load(a, 16);
  v128.store(a, v128.load(b));
  v128.store(a, v128.load(b, 16), 16);
  v128.store(b, a0);
  v128.store(b, a1, 16);
}

/**
 * Node bounds and centroid bounds of records [first, first+count) into nb and cb. The node box lanes take
 * minSignedZero / maxSignedZero (exactly Math.min / Math.max, so -0 orders below +0); the centroid bounds take
 * pmin / pmax like the partition passes that hand children their bounds: only differences of centroids and
 * offsets from their minimum are ever used, which do not depend on the sign of a zero. Lane 3 of each record
 * vector (the index and the spare word) is never read out.
 */
export function scanBounds(first: u32, count: u32): void {
  let mn = f32x4.splat(Infinity),
    mx = f32x4.splat(-Infinity);
  let cmn = f64x2.splat(Infinity),
    cmx = f64x2.splat(-Infinity);
  let czmn: f64 = Infinity,
    czmx: f64 = -Infinity;
  const half2 = f64x2.splat(0.5);
  const end = recs + <usize>(first + count) * REC_BYTES;
  for (let r = recs + <usize>first * REC_BYTES; r < end; r += REC_BYTES) {
    const v0 = v128.load(r),
      v1 = v128.load(r, 16);
    mn = minSignedZero(mn, v0);
    mx = maxSignedZero(mx, v1);
    const cxy = f64x2.mul(half2, f64x2.add(f64x2.promote_low_f32x4(v0), f64x2.promote_low_f32x4(v1)));
    cmn = f64x2.pmin(cmn, cxy);
    cmx = f64x2.pmax(cmx, cxy);
    const cz = 0.5 * (<f64>load<f32>(r, 8) + <f64>load<f32>(r, 24));
    if (cz < czmn) czmn = cz;
    if (cz > czmx) czmx = cz;
  }
  nbx0 = <f64>f32x4.extract_lane(mn, 0);
  nby0 = <f64>f32x4.extract_lane(mn, 1);
  nbz0 = <f64>f32x4.extract_lane(mn, 2);
  nbx1 = <f64>f32x4.extract_lane(mx, 0);
  nby1 = <f64>f32x4.extract_lane(mx, 1);
  nbz1 = <f64>f32x4.extract_lane(mx, 2);
  cbx0 = f64x2.extract_lane(cmn, 0);
  cby0 = f64x2.extract_lane(cmn, 1);
  cbz0 = czmn;
  cbx1 = f64x2.extract_lane(cmx, 0);
  cby1 = f64x2.extract_lane(cmx, 1);
  cbz1 = czmx;
}

/**
 * Writes the current node box (nb*) to `node`. Every bound there is a min or max of f32 values (records, bins or
 * the side stack), so the conversion to f32 is exact and needs no outward rounding.
 */
export function writeNodeBounds(node: u32): void {
  const o = nodes + <usize>node * NODE_BYTES;
  store<f32>(o, <f32>nbx0);
  store<f32>(o, <f32>nby0, 4);
  store<f32>(o, <f32>nbz0, 8);
  store<f32>(o, <f32>nbx1, 12);
  store<f32>(o, <f32>nby1, 16);
  store<f32>(o, <f32>nbz1, 20);
}

export function writeInner(node: u32, axis: u32): void {
  const o = nodes + <usize>node * NODE_BYTES;
  store<u32>(o, 0, W_LINK_OFF);
  store<u32>(o, axis & 3, W_META_OFF);
}

/** Makes `node` a leaf over records [first, first+count), sorting them by triangle index. */
export function makeLeaf(node: u32, first: u32, count: u32): void {
  sortRecords(recs + <usize>first * REC_BYTES, count);
  const o = nodes + <usize>node * NODE_BYTES;
  store<u32>(o, first, W_LINK_OFF);
  store<u32>(o, (count << 2) | LEAF_AXIS, W_META_OFF);
}

function idAt(base: usize, i: u32): u32 {
  return load<u32>(base + <usize>i * REC_BYTES, REC_ID);
}

/** Ascending sort of `count` records at base by triangle index: insertion sort when short, heapsort otherwise. */
export function sortRecords(base: usize, count: u32): void {
  if (count <= 24) {
    for (let i: u32 = 1; i < count; i++) {
      const p = base + <usize>i * REC_BYTES;
      const v0 = v128.load(p),
        v1 = v128.load(p, 16);
      const v = load<u32>(p, REC_ID);
      let j: i32 = <i32>i - 1;
      while (j >= 0 && idAt(base, <u32>j) > v) {
        const q = base + <usize>j * REC_BYTES;
        v128.store(q + REC_BYTES, v128.load(q));
        v128.store(q + REC_BYTES, v128.load(q, 16), 16);
        j--;
      }
      const q = base + <usize>(j + 1) * REC_BYTES;
      v128.store(q, v0);
      v128.store(q, v1, 16);
    }
    return;
  }
  // Heapsort: only long leaves (maxLeafSize > 24 or SAH leaves that stay big) get here.
  for (let i: i32 = <i32>(count >> 1) - 1; i >= 0; i--) siftDown(base, <u32>i, count);
  for (let end: u32 = count - 1; end > 0; end--) {
    swapRecords(base, base + <usize>end * REC_BYTES);
    siftDown(base, 0, end);
  }
}

function siftDown(base: usize, start: u32, n: u32): void {
  let root = start;
  while (true) {
    let child: u32 = 2 * root + 1;
    if (child >= n) return;
    if (child + 1 < n && idAt(base, child + 1) > idAt(base, child)) child++;
    if (idAt(base, root) >= idAt(base, child)) return;
    swapRecords(base + <usize>root * REC_BYTES, base + <usize>child * REC_BYTES);
    root = child;
  }
}

// Side stack of precomputed child bounds, one 96 B entry per work-stack slot below BSTACK_CAP:
//   +0 node min (f32x4, lane 3 unused)  +16 node max  +32 centroid min xy (f64x2)  +48 centroid max xy
//   +64 centroid min z (f64)  +72 centroid max z  +80 valid flag (u32)
export const BSTACK_CAP: u32 = 4096;
export const BENTRY: usize = 96;
export const BSTACK_BYTES: usize = <usize>BSTACK_CAP * BENTRY;

/** Stores fused child bounds at side-stack slot `slot` (beyond BSTACK_CAP the child rescans). */
export function storeChildBounds(
  bstack: usize,
  slot: u32,
  mn: v128,
  mx: v128,
  cmn: v128,
  cmx: v128,
  czmn: f64,
  czmx: f64,
): void {
  if (slot >= BSTACK_CAP) return;
  const e = bstack + <usize>slot * BENTRY;
  v128.store(e, mn);
  v128.store(e, mx, 16);
  v128.store(e, cmn, 32);
  v128.store(e, cmx, 48);
  store<f64>(e, czmn, 64);
  store<f64>(e, czmx, 72);
  store<u32>(e, 1, 80);
}

/** Loads the fused bounds of side-stack slot `slot` into the builder globals; false when it must rescan. */
export function loadChildBounds(bstack: usize, slot: u32): bool {
  if (slot >= BSTACK_CAP) return false;
  const e = bstack + <usize>slot * BENTRY;
  if (load<u32>(e, 80) == 0) return false;
  nbx0 = <f64>load<f32>(e);
  nby0 = <f64>load<f32>(e, 4);
  nbz0 = <f64>load<f32>(e, 8);
  nbx1 = <f64>load<f32>(e, 16);
  nby1 = <f64>load<f32>(e, 20);
  nbz1 = <f64>load<f32>(e, 24);
  cbx0 = load<f64>(e, 32);
  cby0 = load<f64>(e, 40);
  cbx1 = load<f64>(e, 48);
  cby1 = load<f64>(e, 56);
  cbz0 = load<f64>(e, 64);
  cbz1 = load<f64>(e, 72);
  return true;
}
