/**
 * Presorted primitive lists, shared by the median and full-sweep SAH builders: the triangles sorted once per axis
 * by the total order (centroid, triangle index), then kept sorted per node by stable partitions, so a node's
 * object median is O(1) and a full SAH sweep is O(count) (Wald 2007's "sort once, partition stably").
 *
 * Sorting: an LSD radix sort (3 passes of 11 bits) on the f32-rounded centroid, stable from index order, then an
 * insertion-sort fix-up with the exact f64 comparator. Rounding to f32 is monotone, so the fix-up only reorders
 * centroids that round to the same f32 (rare): O(n) in practice.
 */
import { NODE_WORDS } from '../format';
import type { BVH } from '../types';
import type { PrimData } from './common';

let keyA = new Uint32Array(0);
let keyB = new Uint32Array(0);
const hist = new Uint32Array(3 * 2048);

/** Centroid of triangle t on `axis` (exact in f64). */
export function centroidOf(bounds: Float32Array, t: number, axis: number): number {
  return 0.5 * (bounds[6 * t + axis] + bounds[6 * t + 3 + axis]);
}

/** Writes into `out` the triangle indices 0..n-1 sorted by (centroid[axis], index). */
export function sortByCentroid(pd: PrimData, axis: number, out: Uint32Array, scratch: Uint32Array): void {
  const n = pd.n;
  const b = pd.bounds;
  if (keyA.length < n) {
    keyA = new Uint32Array(n);
    keyB = new Uint32Array(n);
  }
  let kIn = keyA;
  let kOut = keyB;
  let iIn = scratch;
  let iOut = out;
  hist.fill(0);
  // Centroids rounded to f32 straight into the key buffer, then read back as bits through a Uint32 view.
  const keyF = new Float32Array(kIn.buffer, 0, n);
  // (+ 0 turns -0 into +0: the exact comparator treats them as equal, so their keys must be equal too.)
  for (let t = 0; t < n; t++) keyF[t] = 0.5 * (b[6 * t + axis] + b[6 * t + 3 + axis]) + 0;
  for (let t = 0; t < n; t++) {
    const bits = kIn[t];
    // Flip so unsigned order = float order: negatives reversed, positives above them.
    const k = bits & 0x80000000 ? ~bits >>> 0 : (bits | 0x80000000) >>> 0;
    kIn[t] = k;
    iIn[t] = t;
    hist[k & 0x7ff]++;
    hist[2048 + ((k >>> 11) & 0x7ff)]++;
    hist[4096 + (k >>> 22)]++;
  }
  for (let pass = 0; pass < 3; pass++) {
    const h = pass * 2048;
    let sum = 0;
    for (let i = 0; i < 2048; i++) {
      const c = hist[h + i];
      hist[h + i] = sum;
      sum += c;
    }
    const shift = pass * 11;
    for (let i = 0; i < n; i++) {
      const k = kIn[i];
      const d = h + ((k >>> shift) & 0x7ff);
      const pos = hist[d]++;
      kOut[pos] = k;
      iOut[pos] = iIn[i];
    }
    const tk = kIn;
    kIn = kOut;
    kOut = tk;
    const ti = iIn;
    iIn = iOut;
    iOut = ti;
  }
  // After 3 passes the result is in iIn (= scratch); copy to out.
  if (iIn !== out) out.set(iIn.subarray(0, n));
  // Exact fix-up: insertion sort by (f64 centroid, index). Only runs of equal f32 keys (kIn, now sorted and aligned
  // with out) can be out of order, so neighbours with different keys are skipped without touching the bounds.
  const keys = kIn;
  for (let i = 1; i < n; i++) {
    if (keys[i] !== keys[i - 1]) continue;
    const t = out[i];
    const c = 0.5 * (b[6 * t + axis] + b[6 * t + 3 + axis]);
    let j = i - 1;
    while (j >= 0 && keys[j] === keys[i]) {
      const u = out[j];
      const cu = 0.5 * (b[6 * u + axis] + b[6 * u + 3 + axis]);
      if (cu < c || (cu === c && u < t)) break;
      out[j + 1] = u;
      j--;
    }
    out[j + 1] = t;
  }
}

/**
 * Stable partition of list[first .. first+count): entries with mark[id] === stamp first, the others after,
 * each group in its previous order.
 */
export function stablePartition(
  list: Uint32Array,
  first: number,
  count: number,
  mark: Int32Array,
  stamp: number,
  tmp: Uint32Array,
): void {
  let l = first;
  let r = 0;
  const end = first + count;
  for (let i = first; i < end; i++) {
    const id = list[i];
    if (mark[id] === stamp) list[l++] = id;
    else tmp[r++] = id;
  }
  for (let k = 0; k < r; k++) list[l + k] = tmp[k];
}

/**
 * Fills every node's box bottom-up from the triangle bounds (children follow parents in the depth-first layout).
 * Values are f32 min/max of f32 values: exact, so no outward rounding is needed.
 */
export function boundsBottomUp(bvh: Pick<BVH, 'f32' | 'u32' | 'nodeCount' | 'primIndices'>, pd: PrimData): void {
  const f32 = bvh.f32;
  const u32 = bvh.u32;
  const b = pd.bounds;
  const prims = bvh.primIndices;
  for (let i = bvh.nodeCount - 1; i >= 0; i--) {
    const o = i * NODE_WORDS;
    const meta = u32[o + 7];
    if (meta >= 4) {
      const first = u32[o + 6];
      const end = first + (meta >>> 2);
      let x0 = Infinity,
        y0 = Infinity,
        z0 = Infinity,
        x1 = -Infinity,
        y1 = -Infinity,
        z1 = -Infinity;
      for (let k = first; k < end; k++) {
        const p = 6 * prims[k];
        x0 = Math.min(x0, b[p]);
        y0 = Math.min(y0, b[p + 1]);
        z0 = Math.min(z0, b[p + 2]);
        x1 = Math.max(x1, b[p + 3]);
        y1 = Math.max(y1, b[p + 4]);
        z1 = Math.max(z1, b[p + 5]);
      }
      f32[o] = x0;
      f32[o + 1] = y0;
      f32[o + 2] = z0;
      f32[o + 3] = x1;
      f32[o + 4] = y1;
      f32[o + 5] = z1;
    } else {
      const l = o + NODE_WORDS;
      const r = u32[o + 6] * NODE_WORDS;
      f32[o] = Math.min(f32[l], f32[r]);
      f32[o + 1] = Math.min(f32[l + 1], f32[r + 1]);
      f32[o + 2] = Math.min(f32[l + 2], f32[r + 2]);
      f32[o + 3] = Math.max(f32[l + 3], f32[r + 3]);
      f32[o + 4] = Math.max(f32[l + 4], f32[r + 4]);
      f32[o + 5] = Math.max(f32[l + 5], f32[r + 5]);
    }
  }
}

/** Exact bounds of the triangles list[first .. first+count) (for the recorder), into out (min xyz, max xyz). */
export function boundsOfList(pd: PrimData, list: Uint32Array, first: number, count: number, out: Float64Array): void {
  const b = pd.bounds;
  let x0 = Infinity,
    y0 = Infinity,
    z0 = Infinity,
    x1 = -Infinity,
    y1 = -Infinity,
    z1 = -Infinity;
  for (let k = first; k < first + count; k++) {
    const p = 6 * list[k];
    x0 = Math.min(x0, b[p]);
    y0 = Math.min(y0, b[p + 1]);
    z0 = Math.min(z0, b[p + 2]);
    x1 = Math.max(x1, b[p + 3]);
    y1 = Math.max(y1, b[p + 4]);
    z1 = Math.max(z1, b[p + 5]);
  }
  out[0] = x0;
  out[1] = y0;
  out[2] = z0;
  out[3] = x1;
  out[4] = y1;
  out[5] = z1;
}
