/**
 * Binned SAH builder (Wald 2007, "On fast construction of SAH-based bounding volume hierarchies"): per node, the
 * centroids are dropped into B bins per axis; the B - 1 planes between bins are evaluated with prefix/suffix sweeps.
 *
 * Mirror rules (the WASM builder must follow these exactly to produce an identical tree):
 *  1. All arithmetic in f64 from the f32 vertex values. Triangle bounds = exact min/max of its 3 vertices per axis;
 *     centroid = 0.5 * (triMin + triMax) per axis. Every min/max of bounds orders -0 below +0 (JS Math.min/max,
 *     wasm f64.min/max), so stored box words never depend on the order triangles are visited in.
 *  2. Nodes are emitted depth-first, pre-order (node, left subtree, right subtree); root = node 0.
 *  3. Node bounds NB = exact min/max over its triangles' vertices; centroid bounds CB = exact min/max of centroids.
 *     HA(box) = dx * dy + dy * dz + dz * dx with d = max - min, evaluated left to right in f64.
 *  4. count == 1: leaf. Leaves hold their triangle indices sorted ascending.
 *  5. B = min(bins, count) for the node. For each axis a = 0, 1, 2 with extent e = CB.max[a] - CB.min[a] > 0:
 *     k = B / e;
 *     bin(c) = min(B - 1, floor((c[a] - CB.min[a]) * k)). Per bin: triangle count and exact bounds of its triangles.
 *  6. Candidate split i = 1 .. B-1 puts bins [0, i) left and [i, B) right; skipped unless both sides are non-empty.
 *     Its cost is C = HA(leftBounds) * nLeft + HA(rightBounds) * nRight (bounds accumulated over the bins).
 *     The best candidate is the smallest C; ties go to the lowest axis, then the lowest i (strict < while scanning
 *     axes 0, 1, 2 and i ascending).
 *  7. Leaf test: when count <= maxLeafSize and costTriangle * count * HA(NB) <= costTraversal * HA(NB) +
 *     costTriangle * Cbest (the SAH with both sides multiplied by HA(NB) to avoid a division), make a leaf.
 *     No candidate at all (all extents 0, all centroids coincide): leaf when count <= maxLeafSize, else rule 9.
 *  8. Otherwise split: left = triangles with bin(c) < i on the best axis, right = the rest (only the SETS matter).
 *  9. Fallback (no candidate, count > maxLeafSize): object median by triangle index: the floor(count/2) smallest
 *     triangle indices go left. Split axis recorded: 0. Recorder kind 'fallback-median'.
 * 10. Word 7 of an inner node = its split axis; bounds stored as f32 rounded outward (exact here).
 */
import type { BVH, Mesh } from '../types';
import {
  BuildState,
  computePrimData,
  emptyBVH,
  halfArea,
  scanBounds,
  splitByIndexMedian,
  writeBounds,
  type PrimData,
  type ResolvedOptions,
} from './common';

const MAX_BINS = 256;
const binBounds = new Float64Array(3 * MAX_BINS * 6);
const binCount = new Int32Array(3 * MAX_BINS);
const rightCost = new Float64Array(MAX_BINS);
const nodeBox = new Float64Array(6);
const centroidBox = new Float64Array(6);
const candPos = new Float64Array(MAX_BINS);
const candCost = new Float64Array(MAX_BINS);
const childCB = new Float64Array(12);

export function buildSahBinned(mesh: Mesh, opts: ResolvedOptions, primData?: PrimData): BVH {
  const pd = primData ?? computePrimData(mesh);
  const n = pd.n;
  if (n === 0) return emptyBVH(opts);
  const st = new BuildState(n, opts, pd);
  const idx = st.idx;
  const wb = st.wb;
  // The same slots' bounds as raw f32 bits, for binTrianglesKeyed.
  const wk = new Int32Array(wb.buffer, wb.byteOffset, wb.length);
  const rec = opts.recorder;
  const maxLeaf = opts.maxLeafSize;
  const ct = opts.costTraversal;
  const ci = opts.costTriangle;
  const Bmax = opts.bins;
  // Child boxes are accumulated in the parent's partition pass and carried on the stack (no scan per node).
  st.push(0, n, -1, 0);
  scanBounds(wb, 0, n, nodeBox, centroidBox);
  st.stBox.set(nodeBox, 0);
  st.stBox.set(centroidBox, 6);
  while (st.sp > 0) {
    const s = --st.sp;
    const first = st.stFirst[s];
    const count = st.stCount[s];
    const parent = st.stParent[s];
    const depth = st.stDepth[s];
    const sb = st.stBox;
    for (let k = 0; k < 6; k++) {
      nodeBox[k] = sb[12 * s + k];
      centroidBox[k] = sb[12 * s + 6 + k];
    }
    const node = st.allocNode(parent, depth);
    writeBounds(st.f32, node, nodeBox);
    if (rec !== null) rec.nodeCreated(node, parent, depth, nodeBox, first, count);
    if (count === 1) {
      st.makeLeaf(node, first, count);
      if (rec !== null) rec.leafMade(node, first, count, depth);
      continue;
    }
    const end = first + count;
    const cminX = centroidBox[0];
    const cminY = centroidBox[1];
    const cminZ = centroidBox[2];
    const eX = centroidBox[3] - cminX;
    const eY = centroidBox[4] - cminY;
    const eZ = centroidBox[5] - cminZ;
    // An axis without extent gets k = 0: everything lands in bin 0, so it yields no candidate.
    // Small nodes use fewer bins (count of them): more bins than triangles only cost time.
    const B = count < Bmax ? count : Bmax;
    const kX = eX > 0 ? B / eX : 0;
    const kY = eY > 0 ? B / eY : 0;
    const kZ = eZ > 0 ? B / eZ : 0;
    const B1 = B - 1;
    if (count <= KEYED_MAX) {
      binTrianglesKeyed(wb, wk, first, end, B, cminX, cminY, cminZ, kX, kY, kZ);
      decodeKeyBins(3 * B);
    } else {
      // Reset the bins of all three axes.
      for (let i = 0; i < 3 * B; i++) {
        binCount[i] = 0;
        const o = 6 * i;
        binBounds[o] = Infinity;
        binBounds[o + 1] = Infinity;
        binBounds[o + 2] = Infinity;
        binBounds[o + 3] = -Infinity;
        binBounds[o + 4] = -Infinity;
        binBounds[o + 5] = -Infinity;
      }
      binTriangles(wb, first, end, B, cminX, cminY, cminZ, kX, kY, kZ);
    }
    let bestCost = Infinity;
    let bestAxis = -1;
    let bestSplit = 0;
    for (let a = 0; a < 3; a++) {
      const e = a === 0 ? eX : a === 1 ? eY : eZ;
      if (!(e > 0)) continue;
      const base = a * B;
      // Suffix sweep: rightCost[i] = HA(bins [i, B)) * n(bins [i, B)).
      let rx0 = Infinity,
        ry0 = Infinity,
        rz0 = Infinity,
        rx1 = -Infinity,
        ry1 = -Infinity,
        rz1 = -Infinity;
      let nr = 0;
      for (let i = B1; i >= 1; i--) {
        const o = 6 * (base + i);
        nr += binCount[base + i];
        if (binBounds[o] < rx0) rx0 = binBounds[o];
        if (binBounds[o + 1] < ry0) ry0 = binBounds[o + 1];
        if (binBounds[o + 2] < rz0) rz0 = binBounds[o + 2];
        if (binBounds[o + 3] > rx1) rx1 = binBounds[o + 3];
        if (binBounds[o + 4] > ry1) ry1 = binBounds[o + 4];
        if (binBounds[o + 5] > rz1) rz1 = binBounds[o + 5];
        rightCost[i] = nr > 0 ? halfArea(rx1 - rx0, ry1 - ry0, rz1 - rz0) * nr : 0;
      }
      let lx0 = Infinity,
        ly0 = Infinity,
        lz0 = Infinity,
        lx1 = -Infinity,
        ly1 = -Infinity,
        lz1 = -Infinity;
      let nl = 0;
      let nCand = 0;
      for (let i = 1; i <= B1; i++) {
        const o = 6 * (base + i - 1);
        nl += binCount[base + i - 1];
        if (binBounds[o] < lx0) lx0 = binBounds[o];
        if (binBounds[o + 1] < ly0) ly0 = binBounds[o + 1];
        if (binBounds[o + 2] < lz0) lz0 = binBounds[o + 2];
        if (binBounds[o + 3] > lx1) lx1 = binBounds[o + 3];
        if (binBounds[o + 4] > ly1) ly1 = binBounds[o + 4];
        if (binBounds[o + 5] > lz1) lz1 = binBounds[o + 5];
        if (nl === 0 || nl === count) continue;
        const cost = halfArea(lx1 - lx0, ly1 - ly0, lz1 - lz0) * nl + rightCost[i];
        if (rec !== null) {
          candPos[nCand] = centroidBox[a] + (i * e) / B;
          candCost[nCand++] = cost;
        }
        if (cost < bestCost) {
          bestCost = cost;
          bestAxis = a;
          bestSplit = i;
        }
      }
      if (rec !== null) reportCandidates(rec, node, a, nCand, nodeBox, ct, ci);
    }
    const ha = halfArea(nodeBox[3] - nodeBox[0], nodeBox[4] - nodeBox[1], nodeBox[5] - nodeBox[2]);
    const leafU = ci * count * ha;
    const splitU = ct * ha + ci * bestCost;
    if (count <= maxLeaf && (bestAxis < 0 || leafU <= splitU)) {
      st.makeLeaf(node, first, count);
      if (rec !== null) rec.leafMade(node, first, count, depth);
      continue;
    }
    if (bestAxis < 0) {
      // All centroids coincide: object median by triangle index; both children keep the node's boxes' centroid.
      const nLeft = splitByIndexMedian(idx, wb, first, count);
      st.makeInner(node, 0);
      if (rec !== null)
        rec.splitChosen(node, 0, centroidBox[0], NaN, normalize(leafU, ha, count * ci), 'fallback-median');
      pushWithScan(st, wb, first + nLeft, count - nLeft, node, depth + 1);
      pushWithScan(st, wb, first, nLeft, node, depth + 1);
      continue;
    }
    const cmin = centroidBox[bestAxis];
    const k = bestAxis === 0 ? kX : bestAxis === 1 ? kY : kZ;
    st.makeInner(node, bestAxis);
    if (rec !== null) {
      const e = bestAxis === 0 ? eX : bestAxis === 1 ? eY : eZ;
      rec.splitChosen(
        node,
        bestAxis,
        cmin + (bestSplit * e) / B,
        normalize(splitU, ha, ct + ci * bestCost),
        normalize(leafU, ha, count * ci),
        'sah',
      );
    }
    partitionByBin(st, idx, wb, first, count, bestAxis, cmin, k, B, bestSplit, node, depth);
  }
  return st.finish(opts);
}

/**
 * Drops the centroids of slots first .. end into the B bins of each axis (rule 5): per bin a count and the exact
 * bounds of its triangles. Each bound update is Math.min / Math.max written as comparisons: x replaces min when
 * x < min, or when x equals min and is -0 (1 / -0 = -Infinity), so -0 still orders below +0 and the bounds do not
 * depend on the visiting order (rule 1); for equal non-zero values the rewrite stores the same value. Most
 * triangles change no bound, so the hot path is loads and compares, no stores (measured 4% faster than calling
 * Math.min / Math.max on the store path).
 */
function binTriangles(
  wb: Float32Array,
  first: number,
  end: number,
  B: number,
  cminX: number,
  cminY: number,
  cminZ: number,
  kX: number,
  kY: number,
  kZ: number,
): void {
  const bb = binBounds;
  const bc = binCount;
  const B1 = B - 1;
  const baseY = B;
  const baseZ = 2 * B;
  // (x | 0) is floor(x) here: x is in [0, B] (non-negative, far below 2^31).
  for (let b = 6 * first, bEnd = 6 * end; b < bEnd; b += 6) {
    const x0 = wb[b];
    const y0 = wb[b + 1];
    const z0 = wb[b + 2];
    const x1 = wb[b + 3];
    const y1 = wb[b + 4];
    const z1 = wb[b + 5];
    let bx = ((0.5 * (x0 + x1) - cminX) * kX) | 0;
    if (bx > B1) bx = B1;
    let by = ((0.5 * (y0 + y1) - cminY) * kY) | 0;
    if (by > B1) by = B1;
    let bz = ((0.5 * (z0 + z1) - cminZ) * kZ) | 0;
    if (bz > B1) bz = B1;
    by += baseY;
    bz += baseZ;
    bc[bx]++;
    bc[by]++;
    bc[bz]++;
    let o = 6 * bx;
    let v = bb[o];
    if (x0 <= v && (x0 < v || 1 / x0 < 0)) bb[o] = x0;
    v = bb[o + 1];
    if (y0 <= v && (y0 < v || 1 / y0 < 0)) bb[o + 1] = y0;
    v = bb[o + 2];
    if (z0 <= v && (z0 < v || 1 / z0 < 0)) bb[o + 2] = z0;
    v = bb[o + 3];
    if (x1 >= v && (x1 > v || 1 / x1 > 0)) bb[o + 3] = x1;
    v = bb[o + 4];
    if (y1 >= v && (y1 > v || 1 / y1 > 0)) bb[o + 4] = y1;
    v = bb[o + 5];
    if (z1 >= v && (z1 > v || 1 / z1 > 0)) bb[o + 5] = z1;
    o = 6 * by;
    v = bb[o];
    if (x0 <= v && (x0 < v || 1 / x0 < 0)) bb[o] = x0;
    v = bb[o + 1];
    if (y0 <= v && (y0 < v || 1 / y0 < 0)) bb[o + 1] = y0;
    v = bb[o + 2];
    if (z0 <= v && (z0 < v || 1 / z0 < 0)) bb[o + 2] = z0;
    v = bb[o + 3];
    if (x1 >= v && (x1 > v || 1 / x1 > 0)) bb[o + 3] = x1;
    v = bb[o + 4];
    if (y1 >= v && (y1 > v || 1 / y1 > 0)) bb[o + 4] = y1;
    v = bb[o + 5];
    if (z1 >= v && (z1 > v || 1 / z1 > 0)) bb[o + 5] = z1;
    o = 6 * bz;
    v = bb[o];
    if (x0 <= v && (x0 < v || 1 / x0 < 0)) bb[o] = x0;
    v = bb[o + 1];
    if (y0 <= v && (y0 < v || 1 / y0 < 0)) bb[o + 1] = y0;
    v = bb[o + 2];
    if (z0 <= v && (z0 < v || 1 / z0 < 0)) bb[o + 2] = z0;
    v = bb[o + 3];
    if (x1 >= v && (x1 > v || 1 / x1 > 0)) bb[o + 3] = x1;
    v = bb[o + 4];
    if (y1 >= v && (y1 > v || 1 / y1 > 0)) bb[o + 4] = y1;
    v = bb[o + 5];
    if (z1 >= v && (z1 > v || 1 / z1 > 0)) bb[o + 5] = z1;
  }
}

/** Nodes up to this many triangles are binned by binTrianglesKeyed (measured: faster up to ~4k, slower above). */
const KEYED_MAX = 4096;
const binKeys = new Int32Array(3 * MAX_BINS * 6);
const keyBits = new Int32Array(1);
const keyFloat = new Float32Array(keyBits.buffer);
const KEY_MIN = -0x80000000;
const KEY_MAX = 0x7fffffff;

/**
 * binTriangles for small and middle-sized nodes, without data-dependent branches. There most triangles change some
 * bin bound, and the comparisons of binTriangles mispredict (about 80 ns per triangle against 20 ns in big nodes,
 * where bounds rarely change). Here each f32 bound becomes an int32 key with the same order (the bits, with the
 * magnitude bits flipped when the sign bit is set: -0 gets key -1, below +0's 0, rule 1), and each bin bound is
 * replaced by min or max of keys written as bit operations on the comparison result, which V8 compiles without a
 * jump. The bins are then decoded to the same f64 values binTriangles leaves (empty bins +-Infinity), so the
 * sweeps and the tree are unchanged.
 */
function binTrianglesKeyed(
  wb: Float32Array,
  wk: Int32Array,
  first: number,
  end: number,
  B: number,
  cminX: number,
  cminY: number,
  cminZ: number,
  kX: number,
  kY: number,
  kZ: number,
): void {
  const bk = binKeys;
  const bc = binCount;
  const nb = 3 * B;
  for (let i = 0; i < nb; i++) {
    bc[i] = 0;
    const o = 6 * i;
    bk[o] = KEY_MAX;
    bk[o + 1] = KEY_MAX;
    bk[o + 2] = KEY_MAX;
    bk[o + 3] = KEY_MIN;
    bk[o + 4] = KEY_MIN;
    bk[o + 5] = KEY_MIN;
  }
  const B1 = B - 1;
  for (let b = 6 * first, bEnd = 6 * end; b < bEnd; b += 6) {
    let bx = ((0.5 * (wb[b] + wb[b + 3]) - cminX) * kX) | 0;
    if (bx > B1) bx = B1;
    let by = ((0.5 * (wb[b + 1] + wb[b + 4]) - cminY) * kY) | 0;
    if (by > B1) by = B1;
    let bz = ((0.5 * (wb[b + 2] + wb[b + 5]) - cminZ) * kZ) | 0;
    if (bz > B1) bz = B1;
    by += B;
    bz += 2 * B;
    bc[bx]++;
    bc[by]++;
    bc[bz]++;
    let k = wk[b];
    const x0 = k ^ ((k >> 31) & 0x7fffffff);
    k = wk[b + 1];
    const y0 = k ^ ((k >> 31) & 0x7fffffff);
    k = wk[b + 2];
    const z0 = k ^ ((k >> 31) & 0x7fffffff);
    k = wk[b + 3];
    const x1 = k ^ ((k >> 31) & 0x7fffffff);
    k = wk[b + 4];
    const y1 = k ^ ((k >> 31) & 0x7fffffff);
    k = wk[b + 5];
    const z1 = k ^ ((k >> 31) & 0x7fffffff);
    // v ^ ((v ^ x) & -(x < v)) is x when x < v, else v.
    let o = 6 * bx;
    let v = bk[o];
    bk[o] = v ^ ((v ^ x0) & -(x0 < v));
    v = bk[o + 1];
    bk[o + 1] = v ^ ((v ^ y0) & -(y0 < v));
    v = bk[o + 2];
    bk[o + 2] = v ^ ((v ^ z0) & -(z0 < v));
    v = bk[o + 3];
    bk[o + 3] = v ^ ((v ^ x1) & -(x1 > v));
    v = bk[o + 4];
    bk[o + 4] = v ^ ((v ^ y1) & -(y1 > v));
    v = bk[o + 5];
    bk[o + 5] = v ^ ((v ^ z1) & -(z1 > v));
    o = 6 * by;
    v = bk[o];
    bk[o] = v ^ ((v ^ x0) & -(x0 < v));
    v = bk[o + 1];
    bk[o + 1] = v ^ ((v ^ y0) & -(y0 < v));
    v = bk[o + 2];
    bk[o + 2] = v ^ ((v ^ z0) & -(z0 < v));
    v = bk[o + 3];
    bk[o + 3] = v ^ ((v ^ x1) & -(x1 > v));
    v = bk[o + 4];
    bk[o + 4] = v ^ ((v ^ y1) & -(y1 > v));
    v = bk[o + 5];
    bk[o + 5] = v ^ ((v ^ z1) & -(z1 > v));
    o = 6 * bz;
    v = bk[o];
    bk[o] = v ^ ((v ^ x0) & -(x0 < v));
    v = bk[o + 1];
    bk[o + 1] = v ^ ((v ^ y0) & -(y0 < v));
    v = bk[o + 2];
    bk[o + 2] = v ^ ((v ^ z0) & -(z0 < v));
    v = bk[o + 3];
    bk[o + 3] = v ^ ((v ^ x1) & -(x1 > v));
    v = bk[o + 4];
    bk[o + 4] = v ^ ((v ^ y1) & -(y1 > v));
    v = bk[o + 5];
    bk[o + 5] = v ^ ((v ^ z1) & -(z1 > v));
  }
}

/**
 * Decodes binKeys into binBounds (the key's transform is its own inverse; the bits are read back as the f32 they
 * were). Called by the builder, not at the end of binTrianglesKeyed: V8 compiles a long-running loop while it runs,
 * and code after that loop which had not run yet kept throwing the compiled code away (hundreds of times per build).
 */
function decodeKeyBins(nb: number): void {
  const bb = binBounds;
  const bk = binKeys;
  const bc = binCount;
  for (let i = 0; i < nb; i++) {
    const o = 6 * i;
    if (bc[i] === 0) {
      bb[o] = Infinity;
      bb[o + 1] = Infinity;
      bb[o + 2] = Infinity;
      bb[o + 3] = -Infinity;
      bb[o + 4] = -Infinity;
      bb[o + 5] = -Infinity;
      continue;
    }
    for (let q = o; q < o + 6; q++) {
      const k = bk[q];
      keyBits[0] = k ^ ((k >> 31) & 0x7fffffff);
      bb[q] = keyFloat[0];
    }
  }
}

function pushWithScan(
  st: BuildState,
  wb: Float32Array,
  first: number,
  count: number,
  parent: number,
  depth: number,
): void {
  const s = st.push(first, count, parent, depth);
  scanBounds(wb, first, count, nodeBox, centroidBox);
  st.stBox.set(nodeBox, 12 * s);
  st.stBox.set(centroidBox, 12 * s + 6);
}

/**
 * The partition loop of partitionByBin, on its own so the optimizing compiler sees only it (measured: with the
 * pushes in the same function the loop kept being deoptimized). Returns the first right slot; the children's
 * centroid boxes land in childCB (left min xyz, max xyz, then right).
 */
function partitionSlots(
  idx: Uint32Array,
  wb: Float32Array,
  first: number,
  count: number,
  axis: number,
  cmin: number,
  k: number,
  B: number,
  split: number,
): number {
  const B1 = B - 1;
  const ax = axis;
  let lcx0 = Infinity,
    lcy0 = Infinity,
    lcz0 = Infinity,
    lcx1 = -Infinity,
    lcy1 = -Infinity,
    lcz1 = -Infinity;
  let rcx0 = Infinity,
    rcy0 = Infinity,
    rcz0 = Infinity,
    rcx1 = -Infinity,
    rcy1 = -Infinity,
    rcz1 = -Infinity;
  let i = first;
  let j = first + count - 1;
  // Invariant: slots < i are left, slots > j are right. Centroid bounds are updated as in binTriangles (Math.min /
  // Math.max as comparisons, -0 below +0, rule 1).
  while (i <= j) {
    let o = 6 * i;
    const cx = 0.5 * (wb[o] + wb[o + 3]);
    const cy = 0.5 * (wb[o + 1] + wb[o + 4]);
    const cz = 0.5 * (wb[o + 2] + wb[o + 5]);
    let bin = (((ax === 0 ? cx : ax === 1 ? cy : cz) - cmin) * k) | 0;
    if (bin > B1) bin = B1;
    if (bin < split) {
      if (cx <= lcx0 && (cx < lcx0 || 1 / cx < 0)) lcx0 = cx;
      if (cx >= lcx1 && (cx > lcx1 || 1 / cx > 0)) lcx1 = cx;
      if (cy <= lcy0 && (cy < lcy0 || 1 / cy < 0)) lcy0 = cy;
      if (cy >= lcy1 && (cy > lcy1 || 1 / cy > 0)) lcy1 = cy;
      if (cz <= lcz0 && (cz < lcz0 || 1 / cz < 0)) lcz0 = cz;
      if (cz >= lcz1 && (cz > lcz1 || 1 / cz > 0)) lcz1 = cz;
      i++;
      continue;
    }
    // Slot i belongs right: it is right either way.
    if (cx <= rcx0 && (cx < rcx0 || 1 / cx < 0)) rcx0 = cx;
    if (cx >= rcx1 && (cx > rcx1 || 1 / cx > 0)) rcx1 = cx;
    if (cy <= rcy0 && (cy < rcy0 || 1 / cy < 0)) rcy0 = cy;
    if (cy >= rcy1 && (cy > rcy1 || 1 / cy > 0)) rcy1 = cy;
    if (cz <= rcz0 && (cz < rcz0 || 1 / cz < 0)) rcz0 = cz;
    if (cz >= rcz1 && (cz > rcz1 || 1 / cz > 0)) rcz1 = cz;
    // Find a left slot from the top.
    let found = false;
    while (j > i) {
      o = 6 * j;
      const dx = 0.5 * (wb[o] + wb[o + 3]);
      const dy = 0.5 * (wb[o + 1] + wb[o + 4]);
      const dz = 0.5 * (wb[o + 2] + wb[o + 5]);
      let bj = (((ax === 0 ? dx : ax === 1 ? dy : dz) - cmin) * k) | 0;
      if (bj > B1) bj = B1;
      if (bj < split) {
        if (dx <= lcx0 && (dx < lcx0 || 1 / dx < 0)) lcx0 = dx;
        if (dx >= lcx1 && (dx > lcx1 || 1 / dx > 0)) lcx1 = dx;
        if (dy <= lcy0 && (dy < lcy0 || 1 / dy < 0)) lcy0 = dy;
        if (dy >= lcy1 && (dy > lcy1 || 1 / dy > 0)) lcy1 = dy;
        if (dz <= lcz0 && (dz < lcz0 || 1 / dz < 0)) lcz0 = dz;
        if (dz >= lcz1 && (dz > lcz1 || 1 / dz > 0)) lcz1 = dz;
        found = true;
        break;
      }
      if (dx <= rcx0 && (dx < rcx0 || 1 / dx < 0)) rcx0 = dx;
      if (dx >= rcx1 && (dx > rcx1 || 1 / dx > 0)) rcx1 = dx;
      if (dy <= rcy0 && (dy < rcy0 || 1 / dy < 0)) rcy0 = dy;
      if (dy >= rcy1 && (dy > rcy1 || 1 / dy > 0)) rcy1 = dy;
      if (dz <= rcz0 && (dz < rcz0 || 1 / dz < 0)) rcz0 = dz;
      if (dz >= rcz1 && (dz > rcz1 || 1 / dz > 0)) rcz1 = dz;
      j--;
    }
    if (!found) break;
    // Swap slots i (right) and j (left).
    const t = idx[i];
    idx[i] = idx[j];
    idx[j] = t;
    const a = 6 * i;
    for (let q = 0; q < 6; q++) {
      const v = wb[a + q];
      wb[a + q] = wb[o + q];
      wb[o + q] = v;
    }
    i++;
    j--;
  }
  const c = childCB;
  c[0] = lcx0;
  c[1] = lcy0;
  c[2] = lcz0;
  c[3] = lcx1;
  c[4] = lcy1;
  c[5] = lcz1;
  c[6] = rcx0;
  c[7] = rcy0;
  c[8] = rcz0;
  c[9] = rcx1;
  c[10] = rcy1;
  c[11] = rcz1;
  return i;
}

/**
 * Partitions the node's slots by bin(c[axis]) < split (rule 8) and pushes the right then the left child with their
 * node and centroid boxes. The children's node boxes are the unions of their bins on `axis` (the bins hold the exact
 * bounds of exactly those triangles); their centroid boxes are accumulated in the partition pass. Hoare-style: only
 * misplaced pairs are swapped (the order inside each side does not matter, rule 8).
 */
function partitionByBin(
  st: BuildState,
  idx: Uint32Array,
  wb: Float32Array,
  first: number,
  count: number,
  axis: number,
  cmin: number,
  k: number,
  B: number,
  split: number,
  node: number,
  depth: number,
): void {
  const i = partitionSlots(idx, wb, first, count, axis, cmin, k, B, split);
  const c = childCB;
  const nLeft = i - first;
  // Child node boxes: unions of the bins [0, split) and [split, B) on the split axis.
  const bb = binBounds;
  let lx0 = Infinity,
    ly0 = Infinity,
    lz0 = Infinity,
    lx1 = -Infinity,
    ly1 = -Infinity,
    lz1 = -Infinity;
  let rx0 = Infinity,
    ry0 = Infinity,
    rz0 = Infinity,
    rx1 = -Infinity,
    ry1 = -Infinity,
    rz1 = -Infinity;
  const base = axis * B;
  for (let q = 0; q < B; q++) {
    if (binCount[base + q] === 0) continue;
    const o = 6 * (base + q);
    if (q < split) {
      lx0 = Math.min(lx0, bb[o]);
      ly0 = Math.min(ly0, bb[o + 1]);
      lz0 = Math.min(lz0, bb[o + 2]);
      lx1 = Math.max(lx1, bb[o + 3]);
      ly1 = Math.max(ly1, bb[o + 4]);
      lz1 = Math.max(lz1, bb[o + 5]);
    } else {
      rx0 = Math.min(rx0, bb[o]);
      ry0 = Math.min(ry0, bb[o + 1]);
      rz0 = Math.min(rz0, bb[o + 2]);
      rx1 = Math.max(rx1, bb[o + 3]);
      ry1 = Math.max(ry1, bb[o + 4]);
      rz1 = Math.max(rz1, bb[o + 5]);
    }
  }
  let s = st.push(i, count - nLeft, node, depth + 1);
  let b = st.stBox;
  let o = 12 * s;
  b[o] = rx0;
  b[o + 1] = ry0;
  b[o + 2] = rz0;
  b[o + 3] = rx1;
  b[o + 4] = ry1;
  b[o + 5] = rz1;
  b[o + 6] = c[6];
  b[o + 7] = c[7];
  b[o + 8] = c[8];
  b[o + 9] = c[9];
  b[o + 10] = c[10];
  b[o + 11] = c[11];
  s = st.push(first, nLeft, node, depth + 1);
  b = st.stBox;
  o = 12 * s;
  b[o] = lx0;
  b[o + 1] = ly0;
  b[o + 2] = lz0;
  b[o + 3] = lx1;
  b[o + 4] = ly1;
  b[o + 5] = lz1;
  b[o + 6] = c[0];
  b[o + 7] = c[1];
  b[o + 8] = c[2];
  b[o + 9] = c[3];
  b[o + 10] = c[4];
  b[o + 11] = c[5];
}

/** Cost normalized by the node area (SAH relative to entering the node); the raw value when the area is 0. */
function normalize(costTimesArea: number, ha: number, fallback: number): number {
  return ha > 0 ? costTimesArea / ha : fallback;
}

function reportCandidates(
  rec: NonNullable<ResolvedOptions['recorder']>,
  node: number,
  axis: number,
  n: number,
  nb: Float64Array,
  ct: number,
  ci: number,
): void {
  const ha = halfArea(nb[3] - nb[0], nb[4] - nb[1], nb[5] - nb[2]);
  for (let i = 0; i < n; i++) candCost[i] = ha > 0 ? ct + (ci * candCost[i]) / ha : ct + ci * candCost[i];
  rec.splitCandidates(node, axis, candPos, candCost, n);
}
