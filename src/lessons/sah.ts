/**
 * The SAH split search at one node, three ways, for lesson 5: the naive O(n^2) search (child boxes recomputed from
 * scratch for every candidate), the sorted sweep (prefix and suffix boxes, O(n) after the sort: MacDonald and
 * Booth 1990), and binning (Wald 2007: centroids into k buckets, candidates only at bucket boundaries). Costs are
 * normalized like the builders' recorded costs: C_trav + C_tri * (HA(L) * N(L) + HA(R) * N(R)) / HA(node), and the
 * leaf cost is C_tri * N, with C_trav = C_tri = 1. Pure functions over triangle bounds (6 floats each).
 */

export interface SahCurve {
  axis: number;
  /** Candidate plane positions (between consecutive centroids, or at bin boundaries). */
  positions: number[];
  costs: number[];
  /** Triangles left of each candidate. */
  leftCounts: number[];
  leafCost: number;
  best: number;
}

function centroid(b: ArrayLike<number>, t: number, axis: number): number {
  return 0.5 * (b[6 * t + axis] + b[6 * t + 3 + axis]);
}

function halfArea(x0: number, y0: number, z0: number, x1: number, y1: number, z1: number): number {
  const dx = x1 - x0;
  const dy = y1 - y0;
  const dz = z1 - z0;
  return dx * dy + dy * dz + dz * dx;
}

/** The triangles sorted by centroid on `axis`, ties by index (the sweep builder's order). */
export function sortedByCentroid(b: ArrayLike<number>, list: ArrayLike<number>, axis: number): Uint32Array {
  const out = Uint32Array.from(list);
  out.sort((p, q) => centroid(b, p, axis) - centroid(b, q, axis) || p - q);
  return out;
}

/** Half area of the union of the boxes of list[from..to). */
function unionHalfArea(b: ArrayLike<number>, list: ArrayLike<number>, from: number, to: number): number {
  let x0 = Infinity,
    y0 = Infinity,
    z0 = Infinity,
    x1 = -Infinity,
    y1 = -Infinity,
    z1 = -Infinity;
  for (let i = from; i < to; i++) {
    const p = 6 * list[i];
    if (b[p] < x0) x0 = b[p];
    if (b[p + 1] < y0) y0 = b[p + 1];
    if (b[p + 2] < z0) z0 = b[p + 2];
    if (b[p + 3] > x1) x1 = b[p + 3];
    if (b[p + 4] > y1) y1 = b[p + 4];
    if (b[p + 5] > z1) z1 = b[p + 5];
  }
  return halfArea(x0, y0, z0, x1, y1, z1);
}

function finish(
  axis: number,
  positions: number[],
  raw: number[],
  leftCounts: number[],
  ha: number,
  n: number,
): SahCurve {
  const costs = raw.map((c) => (ha > 0 ? 1 + c / ha : 1 + c));
  let best = -1;
  for (let i = 0; i < costs.length; i++) if (best < 0 || costs[i] < costs[best]) best = i;
  return { axis, positions, costs, leftCounts, leafCost: n, best };
}

/** Naive: every candidate recomputes both child boxes from all n triangles. O(n^2) per axis. */
export function sahCurveNaive(b: ArrayLike<number>, list: ArrayLike<number>, axis: number): SahCurve {
  const s = sortedByCentroid(b, list, axis);
  const n = s.length;
  const positions: number[] = [];
  const raw: number[] = [];
  const lefts: number[] = [];
  for (let i = 1; i < n; i++) {
    raw.push(unionHalfArea(b, s, 0, i) * i + unionHalfArea(b, s, i, n) * (n - i));
    positions.push(0.5 * (centroid(b, s[i - 1], axis) + centroid(b, s[i], axis)));
    lefts.push(i);
  }
  return finish(axis, positions, raw, lefts, unionHalfArea(b, s, 0, n), n);
}

/** Sorted sweep: a suffix pass for the right boxes, a prefix pass for the left ones. O(n) after the sort. */
export function sahCurveSweep(b: ArrayLike<number>, list: ArrayLike<number>, axis: number): SahCurve {
  const s = sortedByCentroid(b, list, axis);
  const n = s.length;
  const right = new Float64Array(n);
  let x0 = Infinity,
    y0 = Infinity,
    z0 = Infinity,
    x1 = -Infinity,
    y1 = -Infinity,
    z1 = -Infinity;
  for (let i = n - 1; i >= 1; i--) {
    const p = 6 * s[i];
    if (b[p] < x0) x0 = b[p];
    if (b[p + 1] < y0) y0 = b[p + 1];
    if (b[p + 2] < z0) z0 = b[p + 2];
    if (b[p + 3] > x1) x1 = b[p + 3];
    if (b[p + 4] > y1) y1 = b[p + 4];
    if (b[p + 5] > z1) z1 = b[p + 5];
    right[i] = halfArea(x0, y0, z0, x1, y1, z1) * (n - i);
  }
  x0 = y0 = z0 = Infinity;
  x1 = y1 = z1 = -Infinity;
  const positions: number[] = [];
  const raw: number[] = [];
  const lefts: number[] = [];
  for (let i = 1; i < n; i++) {
    const p = 6 * s[i - 1];
    if (b[p] < x0) x0 = b[p];
    if (b[p + 1] < y0) y0 = b[p + 1];
    if (b[p + 2] < z0) z0 = b[p + 2];
    if (b[p + 3] > x1) x1 = b[p + 3];
    if (b[p + 4] > y1) y1 = b[p + 4];
    if (b[p + 5] > z1) z1 = b[p + 5];
    raw.push(halfArea(x0, y0, z0, x1, y1, z1) * i + right[i]);
    positions.push(0.5 * (centroid(b, s[i - 1], axis) + centroid(b, s[i], axis)));
    lefts.push(i);
  }
  return finish(axis, positions, raw, lefts, unionHalfArea(b, s, 0, n), n);
}

/** Binned: centroids into `bins` equal buckets over their extent; a candidate at each inner bucket boundary. */
export function sahCurveBinned(b: ArrayLike<number>, list: ArrayLike<number>, axis: number, bins: number): SahCurve {
  const n = list.length;
  let lo = Infinity;
  let hi = -Infinity;
  for (let i = 0; i < n; i++) {
    const c = centroid(b, list[i], axis);
    if (c < lo) lo = c;
    if (c > hi) hi = c;
  }
  const count = new Int32Array(bins);
  const box = new Float64Array(bins * 6);
  for (let k = 0; k < bins; k++) box.set([Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity], 6 * k);
  const scale = hi > lo ? bins / (hi - lo) : 0;
  for (let i = 0; i < n; i++) {
    const t = list[i];
    const k = Math.min(bins - 1, Math.floor((centroid(b, t, axis) - lo) * scale));
    count[k]++;
    for (let a = 0; a < 3; a++) {
      box[6 * k + a] = Math.min(box[6 * k + a], b[6 * t + a]);
      box[6 * k + 3 + a] = Math.max(box[6 * k + 3 + a], b[6 * t + 3 + a]);
    }
  }
  const grow = (acc: Float64Array, k: number) => {
    for (let a = 0; a < 3; a++) {
      acc[a] = Math.min(acc[a], box[6 * k + a]);
      acc[3 + a] = Math.max(acc[3 + a], box[6 * k + 3 + a]);
    }
  };
  const ha = (a: Float64Array) => halfArea(a[0], a[1], a[2], a[3], a[4], a[5]);
  const rightRaw = new Float64Array(bins);
  const acc = Float64Array.of(Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity);
  let nRight = 0;
  for (let k = bins - 1; k >= 1; k--) {
    grow(acc, k);
    nRight += count[k];
    rightRaw[k] = nRight > 0 ? ha(acc) * nRight : 0;
  }
  acc.set([Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity]);
  let nLeft = 0;
  const positions: number[] = [];
  const raw: number[] = [];
  const lefts: number[] = [];
  let whole = 0;
  for (let k = 0; k < bins - 1; k++) {
    grow(acc, k);
    nLeft += count[k];
    if (nLeft === 0 || nLeft === n) continue;
    raw.push(ha(acc) * nLeft + rightRaw[k + 1]);
    positions.push(lo + ((k + 1) * (hi - lo)) / bins);
    lefts.push(nLeft);
  }
  const all = Float64Array.of(Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity);
  for (let k = 0; k < bins; k++) if (count[k] > 0) grow(all, k);
  whole = ha(all);
  return finish(axis, positions, raw, lefts, whole, n);
}

/** The sweep curve on the axis whose cheapest plane is cheapest (the sweep builder's choice; ties to the lower axis). */
export function bestSweepAxis(b: ArrayLike<number>, list: ArrayLike<number>): SahCurve | null {
  let best: SahCurve | null = null;
  for (let a = 0; a < 3; a++) {
    let lo = Infinity;
    let hi = -Infinity;
    for (let i = 0; i < list.length; i++) {
      const c = centroid(b, list[i], a);
      if (c < lo) lo = c;
      if (c > hi) hi = c;
    }
    if (!(hi > lo)) continue; // the builder skips an axis whose centroids all coincide
    const c = sahCurveSweep(b, list, a);
    if (c.best < 0) continue;
    if (!best || c.costs[c.best] < best.costs[best.best]) best = c;
  }
  return best;
}
