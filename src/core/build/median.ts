/**
 * Median builder: object median of the triangle centroids on the widest axis of the node's centroid bounds.
 *
 * Mirror rules (the WASM builder must follow these exactly to produce an identical tree):
 *  1. All arithmetic in f64 from the f32 vertex values. Triangle bounds = exact min/max of its 3 vertices per axis;
 *     centroid = 0.5 * (triMin + triMax) per axis. Every min/max of bounds orders -0 below +0 (JS Math.min/max,
 *     wasm f64.min/max), so stored box words never depend on the order triangles are visited in.
 *  2. Nodes are emitted depth-first, pre-order (node, left subtree, right subtree); root = node 0.
 *  3. A node covering `count` triangles becomes a leaf when count <= maxLeafSize. Its primIndices range holds its
 *     triangle indices sorted ascending.
 *  4. Otherwise: node centroid bounds = exact min/max of its centroids. axis = the axis with the largest extent
 *     (cmax - cmin); ties go to the lowest axis (compare with strict >, x first).
 *  5. Order the node's triangles by the total order (centroid[axis], then triangle index). The left child gets the
 *     first floor(count / 2) of them, the right child the rest. (Only the SET in each half matters: rule 3 fixes the
 *     final order inside leaves; the order inside inner ranges is irrelevant.)
 *  6. When all centroids coincide (extent 0 on all axes) this is axis 0 ordered by triangle index alone: the
 *     same rule, reported to the recorder as 'fallback-median'. The tree stays balanced: depth = ceil(log2(n / leaf)).
 *  7. Node bounds = exact min/max over its triangles' vertices, stored as f32 (exact).
 *  8. Word 7 of an inner node = its split axis.
 *
 * Implementation: per node, a quickselect (Hoare 1961, "FIND"; median-of-3 pivots) with the total order of rule 5
 * moves the floor(count/2) smallest triangles to the front, on centroids kept in three flat arrays permuted with the
 * triangle indices (sequential memory, no per-node sort); boxes are filled bottom-up at the end.
 */
import type { BVH, Mesh } from '../types';
import { BuildState, computePrimData, emptyBVH, type PrimData, type ResolvedOptions } from './common';
import { boundsBottomUp, boundsOfList } from './presort';

const nodeBox = new Float64Array(6);

// Centroids per slot (one array per axis), permuted in lockstep with the slot's triangle index. Grow-only scratch.
let cen0 = new Float64Array(0);
let cen1 = new Float64Array(0);
let cen2 = new Float64Array(0);

export function buildMedian(mesh: Mesh, opts: ResolvedOptions, primData?: PrimData): BVH {
  const pd = primData ?? computePrimData(mesh);
  const n = pd.n;
  if (n === 0) return emptyBVH(opts);
  const b = pd.bounds;
  if (cen0.length < n) {
    cen0 = new Float64Array(n);
    cen1 = new Float64Array(n);
    cen2 = new Float64Array(n);
  }
  const c0 = cen0;
  const c1 = cen1;
  const c2 = cen2;
  const idx = new Uint32Array(n);
  for (let t = 0; t < n; t++) {
    const o = 6 * t;
    idx[t] = t;
    c0[t] = 0.5 * (b[o] + b[o + 3]);
    c1[t] = 0.5 * (b[o + 1] + b[o + 4]);
    c2[t] = 0.5 * (b[o + 2] + b[o + 5]);
  }
  const st = new BuildState(n, opts, pd, idx);
  const rec = opts.recorder;
  const maxLeaf = opts.maxLeafSize;
  st.push(0, n, -1, 0);
  while (st.sp > 0) {
    const s = --st.sp;
    const first = st.stFirst[s];
    const count = st.stCount[s];
    const parent = st.stParent[s];
    const depth = st.stDepth[s];
    const node = st.allocNode(parent, depth);
    if (rec !== null) {
      boundsOfList(pd, idx, first, count, nodeBox);
      rec.nodeCreated(node, parent, depth, nodeBox, first, count);
    }
    if (count <= maxLeaf) {
      st.makeLeaf(node, first, count);
      if (rec !== null) rec.leafMade(node, first, count, depth);
      continue;
    }
    // Centroid extents (rule 4). Only differences are compared, so plain comparisons are exact here.
    const end = first + count;
    let x0 = c0[first],
      x1 = x0,
      y0 = c1[first],
      y1 = y0,
      z0 = c2[first],
      z1 = z0;
    for (let i = first + 1; i < end; i++) {
      const x = c0[i];
      const y = c1[i];
      const z = c2[i];
      if (x < x0) x0 = x;
      else if (x > x1) x1 = x;
      if (y < y0) y0 = y;
      else if (y > y1) y1 = y;
      if (z < z0) z0 = z;
      else if (z > z1) z1 = z;
    }
    const ex = x1 - x0;
    const ey = y1 - y0;
    const ez = z1 - z0;
    let axis = 0;
    let best = ex;
    if (ey > best) {
      axis = 1;
      best = ey;
    }
    if (ez > best) {
      axis = 2;
      best = ez;
    }
    if (best === 0 && !opts.coincidentFallback) {
      // The teaching variant without rule 6: no centroid separates these triangles, so they stay in one leaf.
      st.makeLeaf(node, first, count);
      if (rec !== null) rec.leafMade(node, first, count, depth);
      continue;
    }
    const half = count >> 1;
    const key = axis === 0 ? c0 : axis === 1 ? c1 : c2;
    selectNth(idx, key, c0, c1, c2, first, end - 1, first + half);
    st.makeInner(node, axis);
    if (rec !== null) {
      // The median triangle: the smallest of the right half, in the total order.
      let m = first + half;
      for (let i = m + 1; i < end; i++) if (before(key, idx, i, m)) m = i;
      rec.splitChosen(node, axis, key[m], NaN, NaN, best > 0 ? 'median' : 'fallback-median');
    }
    st.push(first + half, count - half, node, depth + 1);
    st.push(first, half, node, depth + 1);
  }
  const bvh = st.finish(opts);
  boundsBottomUp(bvh, pd);
  return bvh;
}

/** Total order of rule 5: slot i before slot j by (key, triangle index). */
function before(key: Float64Array, idx: Uint32Array, i: number, j: number): boolean {
  const a = key[i];
  const c = key[j];
  return a < c || (a === c && idx[i] < idx[j]);
}

function swap(idx: Uint32Array, c0: Float64Array, c1: Float64Array, c2: Float64Array, i: number, j: number): void {
  const t = idx[i];
  idx[i] = idx[j];
  idx[j] = t;
  let v = c0[i];
  c0[i] = c0[j];
  c0[j] = v;
  v = c1[i];
  c1[i] = c1[j];
  c1[j] = v;
  v = c2[i];
  c2[i] = c2[j];
  c2[j] = v;
}

/**
 * Rearranges slots lo..hi (inclusive) so the slots before `nth` hold the (nth - lo) smallest in the total order
 * (key, index) and slot nth the next one. Keys are distinct in that order, so Hoare's partition needs no care for
 * equal elements. Expected O(count); after too many rounds (adversarial input) the range is sorted instead.
 */
function selectNth(
  idx: Uint32Array,
  key: Float64Array,
  c0: Float64Array,
  c1: Float64Array,
  c2: Float64Array,
  lo: number,
  hi: number,
  nth: number,
): void {
  let rounds = 0;
  const maxRounds = 4 * (32 - Math.clz32(hi - lo + 1)) + 8;
  while (hi - lo > 12) {
    if (++rounds > maxRounds) {
      sortSlots(idx, key, c0, c1, c2, lo, hi);
      return;
    }
    // Median of three as the pivot, copied out (swaps move the slots, not the pivot value).
    const mid = (lo + hi) >>> 1;
    if (before(key, idx, mid, lo)) swap(idx, c0, c1, c2, mid, lo);
    if (before(key, idx, hi, mid)) {
      swap(idx, c0, c1, c2, hi, mid);
      if (before(key, idx, mid, lo)) swap(idx, c0, c1, c2, mid, lo);
    }
    const pk = key[mid];
    const pi = idx[mid];
    let i = lo;
    let j = hi;
    while (i <= j) {
      for (;;) {
        const k = key[i];
        if (k < pk || (k === pk && idx[i] < pi)) i++;
        else break;
      }
      for (;;) {
        const k = key[j];
        if (pk < k || (k === pk && pi < idx[j])) j--;
        else break;
      }
      if (i <= j) {
        if (i < j) swap(idx, c0, c1, c2, i, j);
        i++;
        j--;
      }
    }
    // Now slots lo..j precede the pivot, i..hi follow it, and any slot in between is the pivot itself.
    if (nth <= j) hi = j;
    else if (nth >= i) lo = i;
    else return;
  }
  // Small range: insertion sort.
  for (let i = lo + 1; i <= hi; i++) {
    let j = i;
    while (j > lo && before(key, idx, j, j - 1)) {
      swap(idx, c0, c1, c2, j, j - 1);
      j--;
    }
  }
}

/** Fallback of selectNth: sorts slots lo..hi by (key, index), moving all the slot arrays. */
function sortSlots(
  idx: Uint32Array,
  key: Float64Array,
  c0: Float64Array,
  c1: Float64Array,
  c2: Float64Array,
  lo: number,
  hi: number,
): void {
  const m = hi - lo + 1;
  const order: number[] = [];
  for (let i = 0; i < m; i++) order.push(lo + i);
  order.sort((p, q) => (before(key, idx, p, q) ? -1 : before(key, idx, q, p) ? 1 : 0));
  const tI = idx.slice(lo, hi + 1);
  const t0 = c0.slice(lo, hi + 1);
  const t1 = c1.slice(lo, hi + 1);
  const t2 = c2.slice(lo, hi + 1);
  for (let i = 0; i < m; i++) {
    const src = order[i] - lo;
    idx[lo + i] = tI[src];
    c0[lo + i] = t0[src];
    c1[lo + i] = t1[src];
    c2[lo + i] = t2[src];
  }
}
