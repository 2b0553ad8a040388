// LBVH builder (Lauterbach et al. 2009; Karras 2012), mirroring src/core/build/lbvh.ts step by step so the
// trees come out bit-identical: 30-bit Morton codes of the f64 centroids quantized in the root centroid bounds
// (10 bits per axis, x in the highest bit of each triple), a stable LSD radix sort (3 passes of 10 bits) from
// triangle-index order, then each node splits its code range at the highest differing bit (the first code with
// that bit set starts the right child, found by binary search); equal codes split at the middle (index order).
// Leaves hold their triangle indices sorted ascending; boxes are filled bottom-up from the triangle records
// (exact f32 min/max, -0 below +0 like Math.min/max).
//
// Unlike the median and binned builders, the records are not permuted: the sort moves (code, index) pairs, and
// the leaf-order triangle indices are written straight to `prims`.
//
// Memory: `scratch` holds codes and indices twice (16 B per triangle) and the 3 x 1024 histogram (12 KiB).

import { NODE_BYTES, W_LINK_OFF, W_META_OFF, LEAF_AXIS } from './layout';
import * as C from './build-common';

/** Scratch bytes buildLbvh needs for n triangles. */
export function lbvhScratchBytes(n: u32): usize {
  return <usize>n * 16 + 3 * 1024 * 4 + 64;
}

/** Spreads the low 10 bits of v so bit k lands at bit 3k (same steps as the TS core's expandBits). */
function expandBits(v: u32): u32 {
  v = (v * 0x00010001) & 0xff0000ff;
  v = (v * 0x00000101) & 0x0f00f00f;
  v = (v * 0x00000011) & 0xc30c30c3;
  v = (v * 0x00000005) & 0x49249249;
  return v;
}

/** Quantizes a centroid coordinate: floor((c - c0) * s) (the offset is >= 0), at most 1023. */
function quantize(c: f64, c0: f64, s: f64): u32 {
  const q = <i32>((c - c0) * s);
  return <u32>(q < 1023 ? q : 1023);
}

/** Ascending sort of the u32 at base[0 .. count): insertion sort when short, heapsort otherwise. */
function sortIds(base: usize, count: u32): void {
  if (count <= 24) {
    for (let i: u32 = 1; i < count; i++) {
      const v = load<u32>(base + ((<usize>i) << 2));
      let j: i32 = <i32>i - 1;
      while (j >= 0 && load<u32>(base + ((<usize>j) << 2)) > v) {
        store<u32>(base + ((<usize>(j + 1)) << 2), load<u32>(base + ((<usize>j) << 2)));
        j--;
      }
      store<u32>(base + ((<usize>(j + 1)) << 2), v);
    }
    return;
  }
  for (let i: i32 = <i32>(count >> 1) - 1; i >= 0; i--) siftDown(base, <u32>i, count);
  for (let end: u32 = count - 1; end > 0; end--) {
    const t = load<u32>(base);
    store<u32>(base, load<u32>(base + ((<usize>end) << 2)));
    store<u32>(base + ((<usize>end) << 2), t);
    siftDown(base, 0, end);
  }
}

function siftDown(base: usize, start: u32, n: u32): void {
  let root = start;
  while (true) {
    let child: u32 = 2 * root + 1;
    if (child >= n) return;
    if (child + 1 < n && load<u32>(base + ((<usize>(child + 1)) << 2)) > load<u32>(base + ((<usize>child) << 2)))
      child++;
    const r = load<u32>(base + ((<usize>root) << 2));
    const c = load<u32>(base + ((<usize>child) << 2));
    if (r >= c) return;
    store<u32>(base + ((<usize>root) << 2), c);
    store<u32>(base + ((<usize>child) << 2), r);
    root = child;
  }
}

/**
 * Builds into the regions set by beginBuild (records in triangle order, nodes, work stack); writes the leaf-order
 * triangle indices to `prims`. Returns the node count.
 */
export function buildLbvh(n: u32, maxLeaf: u32, scratch: usize, prims: usize): u32 {
  if (n == 0) return 0;
  const codesA = scratch;
  const idsA = codesA + ((<usize>n) << 2);
  const codesB = idsA + ((<usize>n) << 2);
  const idsB = codesB + ((<usize>n) << 2);
  const hist = idsB + ((<usize>n) << 2);
  // Root centroid bounds (f64, as the TS core).
  let c0x: f64 = Infinity,
    c0y: f64 = Infinity,
    c0z: f64 = Infinity,
    c1x: f64 = -Infinity,
    c1y: f64 = -Infinity,
    c1z: f64 = -Infinity;
  const recEnd = C.recs + <usize>n * C.REC_BYTES;
  for (let r = C.recs; r < recEnd; r += C.REC_BYTES) {
    const cx = 0.5 * (<f64>load<f32>(r) + <f64>load<f32>(r, 16));
    const cy = 0.5 * (<f64>load<f32>(r, 4) + <f64>load<f32>(r, 20));
    const cz = 0.5 * (<f64>load<f32>(r, 8) + <f64>load<f32>(r, 24));
    c0x = min<f64>(c0x, cx);
    c1x = max<f64>(c1x, cx);
    c0y = min<f64>(c0y, cy);
    c1y = max<f64>(c1y, cy);
    c0z = min<f64>(c0z, cz);
    c1z = max<f64>(c1z, cz);
  }
  const sx: f64 = c1x > c0x ? 1024 / (c1x - c0x) : 0;
  const sy: f64 = c1y > c0y ? 1024 / (c1y - c0y) : 0;
  const sz: f64 = c1z > c0z ? 1024 / (c1z - c0z) : 0;
  memory.fill(hist, 0, 3 * 1024 * 4);
  for (let t: u32 = 0; t < n; t++) {
    const r = C.recs + <usize>t * C.REC_BYTES;
    const qx = quantize(0.5 * (<f64>load<f32>(r) + <f64>load<f32>(r, 16)), c0x, sx);
    const qy = quantize(0.5 * (<f64>load<f32>(r, 4) + <f64>load<f32>(r, 20)), c0y, sy);
    const qz = quantize(0.5 * (<f64>load<f32>(r, 8) + <f64>load<f32>(r, 24)), c0z, sz);
    const code = (expandBits(qx) << 2) | (expandBits(qy) << 1) | expandBits(qz);
    store<u32>(codesA + ((<usize>t) << 2), code);
    store<u32>(idsA + ((<usize>t) << 2), t);
    let h = hist + ((<usize>(code & 0x3ff)) << 2);
    store<u32>(h, load<u32>(h) + 1);
    h = hist + 4096 + ((<usize>((code >>> 10) & 0x3ff)) << 2);
    store<u32>(h, load<u32>(h) + 1);
    h = hist + 8192 + ((<usize>(code >>> 20)) << 2);
    store<u32>(h, load<u32>(h) + 1);
  }
  let kIn = codesA,
    iIn = idsA,
    kOut = codesB,
    iOut = idsB;
  for (let pass: u32 = 0; pass < 3; pass++) {
    const h = hist + <usize>pass * 4096;
    let sum: u32 = 0;
    for (let i: usize = 0; i < 1024; i++) {
      const c = load<u32>(h + (i << 2));
      store<u32>(h + (i << 2), sum);
      sum += c;
    }
    const shift = pass * 10;
    for (let i: u32 = 0; i < n; i++) {
      const k = load<u32>(kIn + ((<usize>i) << 2));
      const d = h + ((<usize>((k >>> shift) & 0x3ff)) << 2);
      const pos = load<u32>(d);
      store<u32>(d, pos + 1);
      store<u32>(kOut + ((<usize>pos) << 2), k);
      store<u32>(iOut + ((<usize>pos) << 2), load<u32>(iIn + ((<usize>i) << 2)));
    }
    const tk = kIn;
    kIn = kOut;
    kOut = tk;
    const ti = iIn;
    iIn = iOut;
    iOut = ti;
  }
  const codes = kIn;
  memory.copy(prims, iIn, (<usize>n) << 2);
  C.push(0, n, -1, 0);
  while (C.sp > 0) {
    C.sp--;
    const e = C.stack + ((<usize>C.sp) << 4);
    const first = load<u32>(e);
    const count = load<u32>(e, 4);
    const parent = load<i32>(e, 8);
    const depth = load<u32>(e, 12);
    const node = C.allocNode(parent, depth);
    const o = C.nodes + <usize>node * NODE_BYTES;
    if (count <= maxLeaf) {
      sortIds(prims + ((<usize>first) << 2), count);
      store<u32>(o, first, W_LINK_OFF);
      store<u32>(o, (count << 2) | LEAF_AXIS, W_META_OFF);
      continue;
    }
    const last = first + count - 1;
    const cf = load<u32>(codes + ((<usize>first) << 2));
    const diff = cf ^ load<u32>(codes + ((<usize>last) << 2));
    let nLeft: u32;
    let axis: u32;
    if (diff == 0) {
      nLeft = count >> 1;
      axis = 0;
    } else {
      const bit = 31 - clz<u32>(diff);
      // Codes share all bits above `bit` and are sorted: the ones with `bit` clear come first.
      let lo = first + 1;
      let hi = last;
      while (lo < hi) {
        const mid = (lo + hi) >>> 1;
        if ((load<u32>(codes + ((<usize>mid) << 2)) >>> bit) & 1) hi = mid;
        else lo = mid + 1;
      }
      nLeft = lo - first;
      axis = 2 - (bit % 3);
    }
    C.writeInner(node, axis);
    C.push(first + nLeft, count - nLeft, <i32>node, depth + 1);
    C.push(first, nLeft, <i32>node, depth + 1);
  }
  boundsBottomUp(prims);
  return C.nodeCount;
}

/** Node boxes bottom-up (children follow their parent): leaves from their triangles' records, inner = union. */
function boundsBottomUp(prims: usize): void {
  for (let i: i32 = <i32>C.nodeCount - 1; i >= 0; i--) {
    const o = C.nodes + <usize>i * NODE_BYTES;
    const meta = load<u32>(o, W_META_OFF);
    let mn: v128, mx: v128;
    if (meta >= 4) {
      const first = load<u32>(o, W_LINK_OFF);
      const end = first + (meta >>> 2);
      mn = f32x4.splat(Infinity);
      mx = f32x4.splat(-Infinity);
      for (let k = first; k < end; k++) {
        const r = C.recs + <usize>load<u32>(prims + ((<usize>k) << 2)) * C.REC_BYTES;
        mn = C.minSignedZero(mn, v128.load(r));
        mx = C.maxSignedZero(mx, v128.load(r, 16));
      }
    } else {
      const l = o + NODE_BYTES;
      const r = C.nodes + <usize>load<u32>(o, W_LINK_OFF) * NODE_BYTES;
      // [minX, minY, minZ, maxX] and [maxX, maxY, maxZ, link] of each child.
      mn = C.minSignedZero(v128.load(l), v128.load(r));
      mx = C.maxSignedZero(v128.load(l, 12), v128.load(r, 12));
    }
    store<f32>(o, f32x4.extract_lane(mn, 0));
    store<f32>(o, f32x4.extract_lane(mn, 1), 4);
    store<f32>(o, f32x4.extract_lane(mn, 2), 8);
    store<f32>(o, f32x4.extract_lane(mx, 0), 12);
    store<f32>(o, f32x4.extract_lane(mx, 1), 16);
    store<f32>(o, f32x4.extract_lane(mx, 2), 20);
  }
}
