// Median builder, mirroring src/core/build/median.ts rule by rule (see its "Mirror rules"): widest axis of
// the centroid bounds (strict >, x first), object median by the total order (centroid[axis], triangle index),
// left child = first floor(count / 2) (only the sets matter: leaves are sorted by triangle index).

import { NODE_BYTES } from './layout';
import * as C from './build-common';

// Large nodes are split by a histogram select (a radix select on the key; the TS core uses a plain quickselect):
// bucket(c) = floor((c - kmin) * H / extent) is monotone in c, so buckets below the median's bucket m are all
// left and buckets above all right. One counting pass finds m; one partition pass moves buckets < m to the front
// (recording where bucket-m records land, in descending order) and accumulates both children's node and centroid
// bounds (handed over on the side stack of build-common.ts, so children skip scanBounds); the quickselect then
// only runs on bucket m. Small nodes (and extents too small for H / extent) use the quickselect alone.
const HIST_MIN: u32 = 8;
const HIST_MAX: u32 = 4096;
const HIST_OFF: usize = 0;
const MBSTACK_OFF: usize = <usize>HIST_MAX * 4;

/** Scratch bytes buildMedian needs after the n f64 keys (the glue reserves binnedScratchBytes, which is larger). */
export const MEDIAN_SCRATCH_BYTES: usize = MBSTACK_OFF + C.BSTACK_BYTES;

/** Byte offset of a record's spare word (7): the counting pass leaves each record's bucket there. */
const REC_BUCKET: usize = 28;

/** floor((c - kmin) * k) clamped to H1, for c = the record's centroid on the axis at byte offset aoff. */
function bucketOf(r: usize, aoff: usize, kmin: f64, k: f64, H1: i32): u32 {
  // Truncation is floor here: the scaled offset is >= 0 (and at most about H).
  const b = <i32>((0.5 * (<f64>load<f32>(r + aoff) + <f64>load<f32>(r + aoff, 16)) - kmin) * k);
  return <u32>(b < H1 ? b : H1);
}

/**
 * Builds into the regions set by beginBuild; `keys` holds n f64 (centroid on the split axis, per record), followed
 * by MEDIAN_SCRATCH_BYTES (16-byte aligned). Returns the node count.
 */
export function buildMedian(n: u32, maxLeaf: u32, keys: usize): u32 {
  if (n == 0) return 0;
  const scratch = (keys + ((<usize>n) << 3) + 15) & ~(<usize>15);
  const hist = scratch + HIST_OFF;
  const bstack = scratch + MBSTACK_OFF;
  store<u32>(bstack, 0, 80); // the root scans its own bounds
  C.push(0, n, -1, 0);
  while (C.sp > 0) {
    C.sp--;
    const e = C.stack + ((<usize>C.sp) << 4);
    const first = load<u32>(e);
    const count = load<u32>(e, 4);
    const parent = load<i32>(e, 8);
    const depth = load<u32>(e, 12);
    const node = C.allocNode(parent, depth);
    if (!C.loadChildBounds(bstack, C.sp)) C.scanBounds(first, count);
    C.writeNodeBounds(node);
    if (count <= maxLeaf) {
      C.makeLeaf(node, first, count);
      continue;
    }
    const ex = C.cbx1 - C.cbx0;
    const ey = C.cby1 - C.cby0;
    const ez = C.cbz1 - C.cbz0;
    let axis: u32 = 0;
    let best = ex;
    if (ey > best) {
      axis = 1;
      best = ey;
    }
    if (ez > best) {
      axis = 2;
      best = ez;
    }
    const kmin = axis == 0 ? C.cbx0 : axis == 1 ? C.cby0 : C.cbz0;
    const half = count >> 1;
    const end = first + count;
    const aoff = (<usize>axis) << 2;
    C.writeInner(node, axis);
    let H: u32 = count >> 2;
    if (H > HIST_MAX) H = HIST_MAX;
    const k: f64 = <f64>H / best;
    if (count <= HIST_MIN || !(k < Infinity)) {
      for (let i = first; i < end; i++) {
        const r = C.recs + <usize>i * C.REC_BYTES + aoff;
        store<f64>(keys + ((<usize>i) << 3), 0.5 * (<f64>load<f32>(r) + <f64>load<f32>(r, 16)));
      }
      selectNth(keys, C.recs, <i32>first, <i32>(end - 1), <i32>(first + half));
      // The children rescan their bounds.
      if (C.sp < C.BSTACK_CAP) store<u32>(bstack + <usize>C.sp * C.BENTRY, 0, 80);
      if (C.sp + 1 < C.BSTACK_CAP) store<u32>(bstack + <usize>(C.sp + 1) * C.BENTRY, 0, 80);
      C.push(first + half, count - half, <i32>node, depth + 1);
      C.push(first, half, <i32>node, depth + 1);
      continue;
    }
    const H1 = <i32>H - 1;
    memory.fill(hist, 0, (<usize>H) << 2);
    const rBegin = C.recs + <usize>first * C.REC_BYTES;
    const rEnd = rBegin + <usize>count * C.REC_BYTES;
    for (let r = rBegin; r < rEnd; r += C.REC_BYTES) {
      const b = bucketOf(r, aoff, kmin, k, H1);
      store<u32>(r, b, REC_BUCKET);
      const h = hist + ((<usize>b) << 2);
      store<u32>(h, load<u32>(h) + 1);
    }
    let m: u32 = 0;
    let below: u32 = 0;
    while (below + load<u32>(hist + ((<usize>m) << 2)) <= half) {
      below += load<u32>(hist + ((<usize>m) << 2));
      m++;
    }
    // Partition: records of buckets < m to the front; the slots where bucket-m records land are listed (u32,
    // descending) in the keys region, which is free until the quickselect below.
    const mid = keys + ((<usize>first) << 3);
    let nm: usize = 0;
    const inf4 = f32x4.splat(Infinity),
      ninf4 = f32x4.splat(-Infinity);
    const inf2 = f64x2.splat(Infinity),
      ninf2 = f64x2.splat(-Infinity);
    let aMinL = inf4,
      aMaxL = ninf4,
      aMinR = inf4,
      aMaxR = ninf4;
    let cMinL = inf2,
      cMaxL = ninf2,
      cMinR = inf2,
      cMaxR = ninf2;
    let zMinL: f64 = Infinity,
      zMaxL: f64 = -Infinity,
      zMinR: f64 = Infinity,
      zMaxR: f64 = -Infinity;
    const half2 = f64x2.splat(0.5);
    let i = rBegin;
    let j = rEnd - C.REC_BYTES;
    while (i <= j) {
      const v0 = v128.load(i),
        v1 = v128.load(i, 16);
      const b = load<u32>(i, REC_BUCKET);
      if (b < m) {
        const cxy = f64x2.mul(half2, f64x2.add(f64x2.promote_low_f32x4(v0), f64x2.promote_low_f32x4(v1)));
        const czv = 0.5 * (<f64>load<f32>(i, 8) + <f64>load<f32>(i, 24));
        aMinL = C.minSignedZero(aMinL, v0);
        aMaxL = C.maxSignedZero(aMaxL, v1);
        cMinL = f64x2.pmin(cMinL, cxy);
        cMaxL = f64x2.pmax(cMaxL, cxy);
        if (czv < zMinL) zMinL = czv;
        if (czv > zMaxL) zMaxL = czv;
        i += C.REC_BYTES;
      } else {
        // The record moves to j (the one from j is examined next).
        v128.store(i, v128.load(j));
        v128.store(i, v128.load(j, 16), 16);
        v128.store(j, v0);
        v128.store(j, v1, 16);
        if (b == m) {
          store<u32>(mid + (nm << 2), <u32>((j - C.recs) / C.REC_BYTES));
          nm++;
        } else {
          const cxy = f64x2.mul(half2, f64x2.add(f64x2.promote_low_f32x4(v0), f64x2.promote_low_f32x4(v1)));
          const czv = 0.5 * (<f64>load<f32>(j, 8) + <f64>load<f32>(j, 24));
          aMinR = C.minSignedZero(aMinR, v0);
          aMaxR = C.maxSignedZero(aMaxR, v1);
          cMinR = f64x2.pmin(cMinR, cxy);
          cMaxR = f64x2.pmax(cMaxR, cxy);
          if (czv < zMinR) zMinR = czv;
          if (czv > zMaxR) zMaxR = czv;
        }
        j -= C.REC_BYTES;
      }
    }
    // Gather bucket m right behind the left records: its slots, read ascending, are each >= their target, and a
    // target never holds a bucket-m record not yet moved.
    const midFirst = <u32>((i - C.recs) / C.REC_BYTES);
    for (let q: usize = 0; q < nm; q++) {
      const s = load<u32>(mid + ((nm - 1 - q) << 2));
      const t = midFirst + <u32>q;
      if (s != t) C.swapRecords(C.recs + <usize>t * C.REC_BYTES, C.recs + <usize>s * C.REC_BYTES);
    }
    const midEnd = midFirst + <u32>nm;
    const nth = first + half;
    if (nm > 1) {
      for (let q = midFirst; q < midEnd; q++) {
        const r = C.recs + <usize>q * C.REC_BYTES + aoff;
        store<f64>(keys + ((<usize>q) << 3), 0.5 * (<f64>load<f32>(r) + <f64>load<f32>(r, 16)));
      }
      selectNth(keys, C.recs, <i32>midFirst, <i32>(midEnd - 1), <i32>nth);
    }
    for (let q = midFirst; q < midEnd; q++) {
      const r = C.recs + <usize>q * C.REC_BYTES;
      const v0 = v128.load(r),
        v1 = v128.load(r, 16);
      const cxy = f64x2.mul(half2, f64x2.add(f64x2.promote_low_f32x4(v0), f64x2.promote_low_f32x4(v1)));
      const czv = 0.5 * (<f64>load<f32>(r, 8) + <f64>load<f32>(r, 24));
      if (q < nth) {
        aMinL = C.minSignedZero(aMinL, v0);
        aMaxL = C.maxSignedZero(aMaxL, v1);
        cMinL = f64x2.pmin(cMinL, cxy);
        cMaxL = f64x2.pmax(cMaxL, cxy);
        if (czv < zMinL) zMinL = czv;
        if (czv > zMaxL) zMaxL = czv;
      } else {
        aMinR = C.minSignedZero(aMinR, v0);
        aMaxR = C.maxSignedZero(aMaxR, v1);
        cMinR = f64x2.pmin(cMinR, cxy);
        cMaxR = f64x2.pmax(cMaxR, cxy);
        if (czv < zMinR) zMinR = czv;
        if (czv > zMaxR) zMaxR = czv;
      }
    }
    // Right child goes to work-stack slot sp, left child to sp + 1 (pushed below in that order).
    C.storeChildBounds(bstack, C.sp, aMinR, aMaxR, cMinR, cMaxR, zMinR, zMaxR);
    C.storeChildBounds(bstack, C.sp + 1, aMinL, aMaxL, cMinL, cMaxL, zMinL, zMaxL);
    C.push(first + half, count - half, <i32>node, depth + 1);
    C.push(first, half, <i32>node, depth + 1);
  }
  return C.nodeCount;
}

function kAt(key: usize, i: i32): f64 {
  return load<f64>(key + ((<usize>i) << 3));
}
function iAt(recs: usize, i: i32): u32 {
  return load<u32>(recs + <usize>i * C.REC_BYTES, C.REC_ID);
}
function less(key: usize, idx: usize, a: i32, b: i32): bool {
  const ka = kAt(key, a),
    kb = kAt(key, b);
  return ka < kb || (ka == kb && iAt(idx, a) < iAt(idx, b));
}
function swap(key: usize, idx: usize, a: i32, b: i32): void {
  const pa = key + ((<usize>a) << 3),
    pb = key + ((<usize>b) << 3);
  const tk = load<f64>(pa);
  store<f64>(pa, load<f64>(pb));
  store<f64>(pb, tk);
  C.swapRecords(idx + <usize>a * C.REC_BYTES, idx + <usize>b * C.REC_BYTES);
}

/** Quickselect over [lo, hi] so position k holds the k-th element of the total order (key, triangle index). `idx` = records. */
export function selectNth(key: usize, idx: usize, lo: i32, hi: i32, k: i32): void {
  while (hi > lo) {
    const m = (lo + hi) >>> 1;
    if (less(key, idx, m, lo)) swap(key, idx, m, lo);
    if (less(key, idx, hi, m)) {
      swap(key, idx, hi, m);
      if (less(key, idx, m, lo)) swap(key, idx, m, lo);
    }
    const pk = kAt(key, m);
    const pi = iAt(idx, m);
    let i = lo;
    let j = hi;
    while (i <= j) {
      while (kAt(key, i) < pk || (kAt(key, i) == pk && iAt(idx, i) < pi)) i++;
      while (kAt(key, j) > pk || (kAt(key, j) == pk && iAt(idx, j) > pi)) j--;
      if (i <= j) {
        swap(key, idx, i, j);
        i++;
        j--;
      }
    }
    if (k <= j) hi = j;
    else if (k >= i) lo = i;
    else return;
  }
}
