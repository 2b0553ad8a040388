/**
 * Full-sweep SAH builder (MacDonald and Booth 1990; Wald 2007): at every node, every split between consecutive
 * centroids on all 3 axes is evaluated exactly with a suffix sweep (right boxes) and a prefix sweep (left boxes).
 * The triangles are sorted once per axis and the lists kept sorted by stable partitions (presort.ts), so each level
 * costs O(n) and the whole build O(n log n); no per-node sorting, no O(n^2).
 *
 * Rules (not mirrored in WASM, but deterministic):
 *  - Split i on axis a puts the first i triangles of the node's list sorted by (centroid[a], index) left.
 *    Cost C = HA(left) * i + HA(right) * (count - i); best = smallest C, ties to the lowest axis, then lowest i.
 *    Axes whose centroid extent is 0 are skipped.
 *  - Leaf when count <= maxLeafSize and C_tri * count * HA(node) <= C_trav * HA(node) + C_tri * C_best.
 *  - All centroids coincide: leaf if count <= maxLeafSize, else object median by triangle index ('fallback-median').
 */
import type { BuildRecorder, BVH, Mesh } from '../types';
import { BuildState, computePrimData, emptyBVH, halfArea, type PrimData, type ResolvedOptions } from './common';
import { boundsBottomUp, boundsOfList, centroidOf, sortByCentroid, stablePartition } from './presort';

const CANDIDATE_CAP = 64;
const nodeBox = new Float64Array(6);
const candPos = new Float64Array(CANDIDATE_CAP + 1);
const candCost = new Float64Array(CANDIDATE_CAP + 1);
let rightCost = new Float64Array(0);
// Grow-only scratch (fresh memory costs a page fault per 4 KiB on every build): the y and z lists, the partition
// buffer and the marks. The x list becomes primIndices, so it is allocated per build.
let ord1Scratch = new Uint32Array(0);
let ord2Scratch = new Uint32Array(0);
let tmpScratch = new Uint32Array(0);
let markScratch = new Int32Array(0);

export function buildSahSweep(mesh: Mesh, opts: ResolvedOptions, primData?: PrimData): BVH {
  const pd = primData ?? computePrimData(mesh);
  const n = pd.n;
  if (n === 0) return emptyBVH(opts);
  const b = pd.bounds;
  if (ord1Scratch.length < n) {
    ord1Scratch = new Uint32Array(n);
    ord2Scratch = new Uint32Array(n);
    tmpScratch = new Uint32Array(n);
    markScratch = new Int32Array(n);
  }
  const ords = [new Uint32Array(n), ord1Scratch.subarray(0, n), ord2Scratch.subarray(0, n)];
  const tmp = tmpScratch;
  for (let a = 0; a < 3; a++) sortByCentroid(pd, a, ords[a], tmp);
  // Stamps are node + 1: marks left by an earlier build must not match.
  const mark = markScratch;
  mark.fill(0, 0, n);
  if (rightCost.length < n) rightCost = new Float64Array(n);
  const rc = rightCost;
  const st = new BuildState(n, opts, pd, ords[0]);
  const rec = opts.recorder;
  const maxLeaf = opts.maxLeafSize;
  const ct = opts.costTraversal;
  const ci = opts.costTriangle;
  st.push(0, n, -1, 0);
  while (st.sp > 0) {
    const s = --st.sp;
    const first = st.stFirst[s];
    const count = st.stCount[s];
    const parent = st.stParent[s];
    const depth = st.stDepth[s];
    const node = st.allocNode(parent, depth);
    if (rec !== null) {
      boundsOfList(pd, ords[0], first, count, nodeBox);
      rec.nodeCreated(node, parent, depth, nodeBox, first, count);
    }
    if (count === 1) {
      st.makeLeaf(node, first, count);
      if (rec !== null) rec.leafMade(node, first, count, depth);
      continue;
    }
    const last = first + count - 1;
    let bestCost = Infinity;
    let bestAxis = -1;
    let bestSplit = 0;
    let ha = 0;
    for (let a = 0; a < 3; a++) {
      const list = ords[a];
      if (!(centroidOf(b, list[last], a) - centroidOf(b, list[first], a) > 0)) continue;
      let x0 = Infinity,
        y0 = Infinity,
        z0 = Infinity,
        x1 = -Infinity,
        y1 = -Infinity,
        z1 = -Infinity;
      for (let i = count - 1; i >= 1; i--) {
        const p = 6 * list[first + i];
        if (b[p] < x0) x0 = b[p];
        if (b[p + 1] < y0) y0 = b[p + 1];
        if (b[p + 2] < z0) z0 = b[p + 2];
        if (b[p + 3] > x1) x1 = b[p + 3];
        if (b[p + 4] > y1) y1 = b[p + 4];
        if (b[p + 5] > z1) z1 = b[p + 5];
        rc[i] = halfArea(x1 - x0, y1 - y0, z1 - z0) * (count - i);
      }
      x0 = y0 = z0 = Infinity;
      x1 = y1 = z1 = -Infinity;
      const step = rec !== null ? Math.ceil((count - 1) / CANDIDATE_CAP) : 0;
      let nCand = 0;
      for (let i = 1; i < count; i++) {
        const p = 6 * list[first + i - 1];
        if (b[p] < x0) x0 = b[p];
        if (b[p + 1] < y0) y0 = b[p + 1];
        if (b[p + 2] < z0) z0 = b[p + 2];
        if (b[p + 3] > x1) x1 = b[p + 3];
        if (b[p + 4] > y1) y1 = b[p + 4];
        if (b[p + 5] > z1) z1 = b[p + 5];
        const cost = halfArea(x1 - x0, y1 - y0, z1 - z0) * i + rc[i];
        if (cost < bestCost) {
          bestCost = cost;
          bestAxis = a;
          bestSplit = i;
        }
        if (step > 0 && (i - 1) % step === 0) {
          candPos[nCand] = 0.5 * (centroidOf(b, list[first + i - 1], a) + centroidOf(b, list[first + i], a));
          candCost[nCand++] = cost;
        }
      }
      // Node box = the full prefix.
      const p = 6 * list[last];
      ha = halfArea(
        Math.max(x1, b[p + 3]) - Math.min(x0, b[p]),
        Math.max(y1, b[p + 4]) - Math.min(y0, b[p + 1]),
        Math.max(z1, b[p + 5]) - Math.min(z0, b[p + 2]),
      );
      if (rec !== null) report(rec, node, a, nCand, ha, ct, ci);
    }
    const leafU = ci * count * ha;
    const splitU = ct * ha + ci * bestCost;
    if (count <= maxLeaf && (bestAxis < 0 || leafU <= splitU)) {
      st.makeLeaf(node, first, count);
      if (rec !== null) rec.leafMade(node, first, count, depth);
      continue;
    }
    let nLeft: number;
    let axis: number;
    if (bestAxis < 0) {
      // All centroids coincide: every list is in index order; object median by index.
      axis = 0;
      nLeft = count >> 1;
    } else {
      axis = bestAxis;
      nLeft = bestSplit;
    }
    const split = ords[axis];
    const stamp = node + 1;
    for (let i = first; i < first + nLeft; i++) mark[split[i]] = stamp;
    for (let a = 0; a < 3; a++) if (a !== axis) stablePartition(ords[a], first, count, mark, stamp, tmp);
    st.makeInner(node, axis);
    if (rec !== null) {
      if (bestAxis < 0)
        rec.splitChosen(
          node,
          0,
          centroidOf(b, split[first], 0),
          NaN,
          ha > 0 ? leafU / ha : ci * count,
          'fallback-median',
        );
      else {
        const pos = 0.5 * (centroidOf(b, split[first + nLeft - 1], axis) + centroidOf(b, split[first + nLeft], axis));
        rec.splitChosen(
          node,
          axis,
          pos,
          ha > 0 ? splitU / ha : ct + ci * bestCost,
          ha > 0 ? leafU / ha : ci * count,
          'sah',
        );
      }
    }
    st.push(first + nLeft, count - nLeft, node, depth + 1);
    st.push(first, nLeft, node, depth + 1);
  }
  const bvh = st.finish(opts);
  boundsBottomUp(bvh, pd);
  return bvh;
}

function report(rec: BuildRecorder, node: number, axis: number, n: number, ha: number, ct: number, ci: number): void {
  for (let i = 0; i < n; i++) candCost[i] = ha > 0 ? ct + (ci * candCost[i]) / ha : ct + ci * candCost[i];
  rec.splitCandidates(node, axis, candPos, candCost, n);
}
