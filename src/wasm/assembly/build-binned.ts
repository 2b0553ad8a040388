// Binned SAH builder (Wald 2007), mirroring src/core/build/sah-binned.ts rule by rule (see its "Mirror rules"):
// B = min(bins, count) bins per axis with k = B / extent, bin(c) = min(B - 1, floor((c - cmin) * k)) in f64; candidates i = 1 .. B-1
// with cost HA(left) * nLeft + HA(right) * nRight, strict < scanning axes 0..2 then i ascending; leaf when
// count <= maxLeafSize and ct*... (rule 7); fallback object median by triangle index when no candidate exists.
//
// Bin boxes are kept as f32 (their values are f32 vertex coordinates, so min/max are exact) in two v128 per bin.
// With `simd` = 1 a triangle's box enters a bin with f32x4.pmin / pmax; with simd = 0 the same update is done lane
// by lane (kept so the benchmark can measure what SIMD buys: bench/wasm-bench.ts).
// Signed zeros: values that end up in the tree (node bounds) use minSignedZero / maxSignedZero, which order -0 below +0 like the
// TS core's Math.min/max (its rule 1), so they do not depend on the order records are visited in. Bin boxes and
// centroid bounds only feed areas, extents and (c - cmin) * k, where the sign of a zero changes no result, so
// they use pmin / pmax (one instruction each on x86; f32x4.min is a multi-instruction sequence there).
//
// Pass fusion (same result, fewer passes over memory): the binning pass stores each record's three bin indices
// (one byte per axis) in the record's spare word, so the partition pass reads the chosen axis's bin instead of
// recomputing it; the partition pass also accumulates both children's node bounds and centroid bounds, handed to
// the children through a side stack, so a child skips its own scanBounds. Children deeper than BSTACK_CAP rescan.

import * as C from './build-common';

const MAX_BINS: i32 = 256; // bin indices must fit one byte each (packed in record word 7)
/** Byte offset of the packed bin indices (x | y << 8 | z << 16) in a record (its otherwise unused word 7). */
const REC_BINS: usize = 28;
// Scratch layout (byte offsets from the `scratch` argument): bins, counts, right costs.
const BIN_BYTES: usize = 32;
// Two sets of bins and counts: consecutive records (often in the same bin) alternate between them, so one
// record's read-modify-write of a bin does not wait for the previous record's; merged before the sweep.
const BINS2_OFF: usize = <usize>(3 * MAX_BINS) * BIN_BYTES;
const COUNTS_OFF: usize = 2 * BINS2_OFF;
const COUNTS2_OFF: usize = COUNTS_OFF + <usize>(3 * MAX_BINS) * 4;
/** Nodes with at least this many triangles bin into two alternating sets. */
const TWO_SET_MIN: u32 = 64;
const RIGHT_OFF: usize = COUNTS2_OFF + <usize>(3 * MAX_BINS) * 4;
const BSTACK_OFF: usize = RIGHT_OFF + <usize>MAX_BINS * 8;
export const BINNED_SCRATCH_BYTES: usize = BSTACK_OFF + <usize>C.BSTACK_BYTES;

// Fused accumulators of the partition pass (L = left child, R = right child).
let lMin: v128 = f32x4.splat(0),
  lMax: v128 = f32x4.splat(0),
  rMin: v128 = f32x4.splat(0),
  rMax: v128 = f32x4.splat(0);
let lcMin: v128 = f64x2.splat(0),
  lcMax: v128 = f64x2.splat(0),
  rcMin: v128 = f64x2.splat(0),
  rcMax: v128 = f64x2.splat(0);
let lczMin: f64 = 0,
  lczMax: f64 = 0,
  rczMin: f64 = 0,
  rczMax: f64 = 0;

function halfArea(dx: f64, dy: f64, dz: f64): f64 {
  return dx * dy + dy * dz + dz * dx;
}

/** HA(box) * n for a box given as f32x4 min and max (lanes 0..2), extents in f64 (rule 3 of the TS core). */
function boxCost(mn: v128, mx: v128, n: u32): f64 {
  const dxy = f64x2.sub(f64x2.promote_low_f32x4(mx), f64x2.promote_low_f32x4(mn));
  const dx = f64x2.extract_lane(dxy, 0),
    dy = f64x2.extract_lane(dxy, 1);
  const dz = <f64>f32x4.extract_lane(mx, 2) - <f64>f32x4.extract_lane(mn, 2);
  return (dx * dy + dy * dz + dz * dx) * <f64>n;
}

function binOf(c: f64, cmin: f64, k: f64, B1: i32): i32 {
  // Truncation is floor here: the scaled offset is >= 0 and finite (k <= 256 / the smallest f32 centroid gap).
  const b = <i32>((c - cmin) * k);
  return b < B1 ? b : B1;
}

function addToBin(bin: usize, r: usize, simd: bool): void {
  if (simd) {
    v128.store(bin, f32x4.pmin(v128.load(bin), v128.load(r)));
    v128.store(bin, f32x4.pmax(v128.load(bin, 16), v128.load(r, 16)), 16);
  } else {
    store<f32>(bin, min<f32>(load<f32>(bin), load<f32>(r)));
    store<f32>(bin, min<f32>(load<f32>(bin, 4), load<f32>(r, 4)), 4);
    store<f32>(bin, min<f32>(load<f32>(bin, 8), load<f32>(r, 8)), 8);
    store<f32>(bin, max<f32>(load<f32>(bin, 16), load<f32>(r, 16)), 16);
    store<f32>(bin, max<f32>(load<f32>(bin, 20), load<f32>(r, 20)), 20);
    store<f32>(bin, max<f32>(load<f32>(bin, 24), load<f32>(r, 24)), 24);
  }
}

/** Builds into the regions set by beginBuild; `scratch` holds BINNED_SCRATCH_BYTES. Returns the node count. */
export function buildBinned(n: u32, maxLeaf: u32, Bmax: i32, ct: f64, ci: f64, scratch: usize, simd: i32): u32 {
  if (n == 0) return 0;
  const bins = scratch;
  const counts = scratch + COUNTS_OFF;
  const rightCost = scratch + RIGHT_OFF;
  const bstack = scratch + BSTACK_OFF;
  const inf = f32x4.splat(Infinity);
  const ninf = f32x4.splat(-Infinity);
  store<u32>(bstack, 0, 80); // the root scans its own bounds
  C.push(0, n, -1, 0);
  while (C.sp > 0) {
    C.sp--;
    const se = C.stack + ((<usize>C.sp) << 4);
    const first = load<u32>(se);
    const count = load<u32>(se, 4);
    const parent = load<i32>(se, 8);
    const depth = load<u32>(se, 12);
    const node = C.allocNode(parent, depth);
    if (!C.loadChildBounds(bstack, C.sp)) C.scanBounds(first, count);
    C.writeNodeBounds(node);
    if (count == 1) {
      C.makeLeaf(node, first, count);
      continue;
    }
    const rBegin = C.recs + <usize>first * C.REC_BYTES;
    const rEnd = rBegin + <usize>count * C.REC_BYTES;
    const cminX = C.cbx0,
      cminY = C.cby0,
      cminZ = C.cbz0;
    const eX = C.cbx1 - cminX,
      eY = C.cby1 - cminY,
      eZ = C.cbz1 - cminZ;
    // Small nodes use fewer bins (count of them), as the TS core does (its rule 5).
    const B: i32 = <i32>count < Bmax ? <i32>count : Bmax;
    const B1 = B - 1;
    const kX: f64 = eX > 0 ? <f64>B / eX : 0;
    const kY: f64 = eY > 0 ? <f64>B / eY : 0;
    const kZ: f64 = eZ > 0 ? <f64>B / eZ : 0;
    // The second bin set pays off only on long runs; small nodes (most of them) use one set and skip its
    // clearing and merge.
    const twoSets = simd && count >= TWO_SET_MIN;
    for (let i: i32 = 0; i < 3 * B; i++) {
      const b = bins + <usize>i * BIN_BYTES;
      v128.store(b, inf);
      v128.store(b, ninf, 16);
      store<u32>(counts + ((<usize>i) << 2), 0);
    }
    if (twoSets) {
      for (let i: i32 = 0; i < 3 * B; i++) {
        const b = bins + BINS2_OFF + <usize>i * BIN_BYTES;
        v128.store(b, inf);
        v128.store(b, ninf, 16);
        store<u32>(counts + (COUNTS2_OFF - COUNTS_OFF) + ((<usize>i) << 2), 0);
      }
    }
    if (simd) {
      // x and y bins in one f64x2 (the same IEEE operations as the scalar path, lane by lane); z scalar.
      const cmin2 = f64x2(cminX, cminY);
      const k2 = f64x2(kX, kY);
      const half = f64x2.splat(0.5);
      const B1v = i32x4.splat(B1);
      let set: usize = 0;
      for (let r = rBegin; r < rEnd; r += C.REC_BYTES) {
        const v0 = v128.load(r),
          v1 = v128.load(r, 16);
        const cxy = f64x2.mul(half, f64x2.add(f64x2.promote_low_f32x4(v0), f64x2.promote_low_f32x4(v1)));
        // Truncation is floor here: the scaled offset is >= 0.
        const bxy = i32x4.min_s(i32x4.trunc_sat_f64x2_s_zero(f64x2.mul(f64x2.sub(cxy, cmin2), k2)), B1v);
        const bx = i32x4.extract_lane(bxy, 0);
        const byRaw = i32x4.extract_lane(bxy, 1);
        const bzRaw = binOf(0.5 * (<f64>load<f32>(r, 8) + <f64>load<f32>(r, 24)), cminZ, kZ, B1);
        store<u32>(r, (<u32>bx) | ((<u32>byRaw) << 8) | ((<u32>bzRaw) << 16), REC_BINS);
        const by = byRaw + B;
        const bz = bzRaw + 2 * B;
        const cnt = counts + (set ? COUNTS2_OFF - COUNTS_OFF : 0);
        const cx = cnt + ((<usize>bx) << 2),
          cy = cnt + ((<usize>by) << 2),
          cz = cnt + ((<usize>bz) << 2);
        store<u32>(cx, load<u32>(cx) + 1);
        store<u32>(cy, load<u32>(cy) + 1);
        store<u32>(cz, load<u32>(cz) + 1);
        const bs = bins + (set ? BINS2_OFF : 0);
        let b = bs + <usize>bx * BIN_BYTES;
        v128.store(b, f32x4.pmin(v128.load(b), v0));
        v128.store(b, f32x4.pmax(v128.load(b, 16), v1), 16);
        b = bs + <usize>by * BIN_BYTES;
        v128.store(b, f32x4.pmin(v128.load(b), v0));
        v128.store(b, f32x4.pmax(v128.load(b, 16), v1), 16);
        b = bs + <usize>bz * BIN_BYTES;
        v128.store(b, f32x4.pmin(v128.load(b), v0));
        v128.store(b, f32x4.pmax(v128.load(b, 16), v1), 16);
        set ^= <usize>twoSets;
      }
      // Merge set 2 into set 1.
      for (let i: i32 = 0; twoSets && i < 3 * B; i++) {
        const b = bins + <usize>i * BIN_BYTES;
        v128.store(b, f32x4.pmin(v128.load(b), v128.load(b + BINS2_OFF)));
        v128.store(b, f32x4.pmax(v128.load(b, 16), v128.load(b + BINS2_OFF, 16)), 16);
        const c = counts + ((<usize>i) << 2);
        store<u32>(c, load<u32>(c) + load<u32>(c + (COUNTS2_OFF - COUNTS_OFF)));
      }
    } else {
      for (let r = rBegin; r < rEnd; r += C.REC_BYTES) {
        const bx = binOf(0.5 * (<f64>load<f32>(r) + <f64>load<f32>(r, 16)), cminX, kX, B1);
        const byRaw = binOf(0.5 * (<f64>load<f32>(r, 4) + <f64>load<f32>(r, 20)), cminY, kY, B1);
        const bzRaw = binOf(0.5 * (<f64>load<f32>(r, 8) + <f64>load<f32>(r, 24)), cminZ, kZ, B1);
        store<u32>(r, (<u32>bx) | ((<u32>byRaw) << 8) | ((<u32>bzRaw) << 16), REC_BINS);
        const by = byRaw + B;
        const bz = bzRaw + 2 * B;
        const cx = counts + ((<usize>bx) << 2),
          cy = counts + ((<usize>by) << 2),
          cz = counts + ((<usize>bz) << 2);
        store<u32>(cx, load<u32>(cx) + 1);
        store<u32>(cy, load<u32>(cy) + 1);
        store<u32>(cz, load<u32>(cz) + 1);
        addToBin(bins + <usize>bx * BIN_BYTES, r, false);
        addToBin(bins + <usize>by * BIN_BYTES, r, false);
        addToBin(bins + <usize>bz * BIN_BYTES, r, false);
      }
    }
    let bestCost: f64 = Infinity;
    let bestAxis: i32 = -1;
    let bestSplit: i32 = 0;
    for (let a: i32 = 0; a < 3; a++) {
      const e = a == 0 ? eX : a == 1 ? eY : eZ;
      if (!(e > 0)) continue;
      const base = bins + <usize>(a * B) * BIN_BYTES;
      const cbase = counts + ((<usize>(a * B)) << 2);
      // Suffix sweep: rightCost[i] = HA(bins [i, B)) * n(bins [i, B)). The running box is one f32x4 pair (lane 3
      // unused); min/max of f32 values are exact and the extents are taken in f64, as the TS core does.
      let rMn = f32x4.splat(Infinity),
        rMx = f32x4.splat(-Infinity);
      let nr: u32 = 0;
      for (let i: i32 = B1; i >= 1; i--) {
        const o = base + <usize>i * BIN_BYTES;
        nr += load<u32>(cbase + ((<usize>i) << 2));
        rMn = f32x4.pmin(rMn, v128.load(o));
        rMx = f32x4.pmax(rMx, v128.load(o, 16));
        store<f64>(rightCost + ((<usize>i) << 3), nr > 0 ? boxCost(rMn, rMx, nr) : 0);
      }
      let lMn = f32x4.splat(Infinity),
        lMx = f32x4.splat(-Infinity);
      let nl: u32 = 0;
      for (let i: i32 = 1; i <= B1; i++) {
        const o = base + <usize>(i - 1) * BIN_BYTES;
        nl += load<u32>(cbase + ((<usize>(i - 1)) << 2));
        lMn = f32x4.pmin(lMn, v128.load(o));
        lMx = f32x4.pmax(lMx, v128.load(o, 16));
        if (nl == 0 || nl == count) continue;
        const cost = boxCost(lMn, lMx, nl) + load<f64>(rightCost + ((<usize>i) << 3));
        if (cost < bestCost) {
          bestCost = cost;
          bestAxis = a;
          bestSplit = i;
        }
      }
    }
    const ha = halfArea(C.nbx1 - C.nbx0, C.nby1 - C.nby0, C.nbz1 - C.nbz0);
    const leafU = ci * <f64>count * ha;
    const splitU = ct * ha + ci * bestCost;
    if (count <= maxLeaf && (bestAxis < 0 || leafU <= splitU)) {
      C.makeLeaf(node, first, count);
      continue;
    }
    let nLeft: u32;
    if (bestAxis < 0) {
      // All centroids coincide: object median by triangle index.
      C.sortRecords(rBegin, count);
      nLeft = count >> 1;
      C.writeInner(node, 0);
    } else {
      const shift = (<u32>bestAxis) << 3;
      const split = <u32>bestSplit;
      const inf4 = f32x4.splat(Infinity),
        ninf4 = f32x4.splat(-Infinity);
      const inf2 = f64x2.splat(Infinity),
        ninf2 = f64x2.splat(-Infinity);
      // Accumulators kept in locals so they live in registers through the loop.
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
      const half = f64x2.splat(0.5);
      let i = rBegin;
      let j = rEnd - C.REC_BYTES;
      while (i <= j) {
        const v0 = v128.load(i),
          v1 = v128.load(i, 16);
        const czv = 0.5 * (<f64>load<f32>(i, 8) + <f64>load<f32>(i, 24));
        const cxy = f64x2.mul(half, f64x2.add(f64x2.promote_low_f32x4(v0), f64x2.promote_low_f32x4(v1)));
        const bin = (load<u32>(i, REC_BINS) >>> shift) & 255;
        if (bin < split) {
          aMinL = C.minSignedZero(aMinL, v0);
          aMaxL = C.maxSignedZero(aMaxL, v1);
          cMinL = f64x2.pmin(cMinL, cxy);
          cMaxL = f64x2.pmax(cMaxL, cxy);
          if (czv < zMinL) zMinL = czv;
          if (czv > zMaxL) zMaxL = czv;
          i += C.REC_BYTES;
        } else {
          // The record moves to j and belongs to the right child; the one from j is examined next.
          v128.store(i, v128.load(j));
          v128.store(i, v128.load(j, 16), 16);
          v128.store(j, v0);
          v128.store(j, v1, 16);
          aMinR = C.minSignedZero(aMinR, v0);
          aMaxR = C.maxSignedZero(aMaxR, v1);
          cMinR = f64x2.pmin(cMinR, cxy);
          cMaxR = f64x2.pmax(cMaxR, cxy);
          if (czv < zMinR) zMinR = czv;
          if (czv > zMaxR) zMaxR = czv;
          j -= C.REC_BYTES;
        }
      }
      lMin = aMinL;
      lMax = aMaxL;
      rMin = aMinR;
      rMax = aMaxR;
      lcMin = cMinL;
      lcMax = cMaxL;
      rcMin = cMinR;
      rcMax = cMaxR;
      lczMin = zMinL;
      lczMax = zMaxL;
      rczMin = zMinR;
      rczMax = zMaxR;
      nLeft = <u32>((i - rBegin) / C.REC_BYTES);
      C.writeInner(node, bestAxis);
      // Right child goes to work-stack slot sp, left child to sp + 1 (pushed below in that order).
      C.storeChildBounds(bstack, C.sp, rMin, rMax, rcMin, rcMax, rczMin, rczMax);
      C.storeChildBounds(bstack, C.sp + 1, lMin, lMax, lcMin, lcMax, lczMin, lczMax);
      C.push(first + nLeft, count - nLeft, <i32>node, depth + 1);
      C.push(first, nLeft, <i32>node, depth + 1);
      continue;
    }
    // Fallback split: the children rescan.
    if (C.sp < C.BSTACK_CAP) store<u32>(bstack + <usize>C.sp * C.BENTRY, 0, 80);
    if (C.sp + 1 < C.BSTACK_CAP) store<u32>(bstack + <usize>(C.sp + 1) * C.BENTRY, 0, 80);
    C.push(first + nLeft, count - nLeft, <i32>node, depth + 1);
    C.push(first, nLeft, <i32>node, depth + 1);
  }
  return C.nodeCount;
}

/** Scratch bytes buildBinned needs (the glue reserves this much after the work stack). */
export function binnedScratchBytes(): usize {
  return BINNED_SCRATCH_BYTES;
}
