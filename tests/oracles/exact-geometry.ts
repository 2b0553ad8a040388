/**
 * Independent exact oracles for the proximity queries' tests, in BigInt integer arithmetic, written without the
 * code under test (no src/core/query/exact.ts, no tri-tri.ts):
 *   - trianglesIntersectSAT: separating-axis formulation of closed triangle-triangle intersection, with a candidate
 *     axis set complete also for coplanar and degenerate (segment, point) triangles;
 *   - boxIntersectsPolyhedron: a box meets the intersection of half-spaces, by exact vertex enumeration (a nonempty
 *     bounded polyhedron has a vertex where three of its constraint planes meet);
 *   - boxInsideHalfspaces: all eight corners satisfy every plane.
 * Doubles are turned into integers by one common power of two per call (every double is m * 2^e), which changes no
 * sign of the homogeneous polynomials used here.
 */

const dv = new DataView(new ArrayBuffer(8));

function split(x: number): [bigint, number] {
  if (!Number.isFinite(x)) throw new Error(`oracle: non-finite ${x}`);
  if (x === 0) return [0n, Infinity];
  dv.setFloat64(0, x);
  const hi = dv.getUint32(0);
  const lo = dv.getUint32(4);
  const e = (hi >>> 20) & 0x7ff;
  let m = (BigInt(hi & 0xfffff) << 32n) | BigInt(lo);
  let ex = -1074;
  if (e !== 0) {
    m |= 1n << 52n;
    ex = e - 1075;
  }
  return [hi >>> 31 ? -m : m, ex];
}

/** Integers proportional to xs by one common power of two. */
export function toIntegers(xs: readonly number[]): bigint[] {
  const parts = xs.map(split);
  let emin = Infinity;
  for (const [, e] of parts) if (e < emin) emin = e;
  return parts.map(([m, e]) => (m === 0n ? 0n : m << BigInt(e - emin)));
}

type V = [bigint, bigint, bigint];
const sub = (a: V, b: V): V => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const cross = (a: V, b: V): V => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const dot = (a: V, b: V): bigint => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const isZero = (a: V): boolean => a[0] === 0n && a[1] === 0n && a[2] === 0n;

/** t1, t2: 9 numbers each (v0, v1, v2). True when the closed triangles share a point. */
export function trianglesIntersectSAT(t1: readonly number[], t2: readonly number[]): boolean {
  const ints = toIntegers([...t1, ...t2]);
  const P: V[] = [];
  const Q: V[] = [];
  for (let i = 0; i < 3; i++) P.push([ints[3 * i], ints[3 * i + 1], ints[3 * i + 2]]);
  for (let i = 0; i < 3; i++) Q.push([ints[9 + 3 * i], ints[10 + 3 * i], ints[11 + 3 * i]]);
  const edges: V[] = [
    sub(P[1], P[0]),
    sub(P[2], P[1]),
    sub(P[0], P[2]),
    sub(Q[1], Q[0]),
    sub(Q[2], Q[1]),
    sub(Q[0], Q[2]),
  ];
  const w0 = sub(P[0], Q[0]);
  // Candidates (see the case analysis on the Minkowski difference P - Q): its facet normals when it is solid (edge x
  // edge), its in-plane edge normals when flat (edge x (edge x edge)), and when it is a segment or a point: the
  // segment's direction, the perpendicular towards the origin (e x (e x w0)), and w0 itself.
  const axes: V[] = [w0];
  const pairs: V[] = [];
  for (let i = 0; i < 6; i++) for (let j = i + 1; j < 6; j++) pairs.push(cross(edges[i], edges[j]));
  axes.push(...pairs);
  for (const e of edges) {
    axes.push(e);
    axes.push(cross(e, cross(e, w0)));
    for (const n of pairs) axes.push(cross(e, n));
  }
  for (const ax of axes) {
    if (isZero(ax)) continue;
    let pMin = dot(P[0], ax);
    let pMax = pMin;
    for (const p of P) {
      const d = dot(p, ax);
      if (d < pMin) pMin = d;
      if (d > pMax) pMax = d;
    }
    let qMin = dot(Q[0], ax);
    let qMax = qMin;
    for (const q of Q) {
      const d = dot(q, ax);
      if (d < qMin) qMin = d;
      if (d > qMax) qMax = d;
    }
    if (pMax < qMin || qMax < pMin) return false;
  }
  return true;
}

/**
 * Box [min, max] (6 numbers) meets { x : a x + b y + c z + d >= 0 for every plane } (planes: 4 numbers each), exactly.
 */
export function boxIntersectsPolyhedron(box: readonly number[], planes: readonly (readonly number[])[]): boolean {
  // Box faces as half-spaces too: x - minx >= 0, maxx - x >= 0, ...
  const all: number[][] = planes.map((p) => [...p]);
  for (let ax = 0; ax < 3; ax++) {
    const lo = [0, 0, 0, -box[ax]];
    lo[ax] = 1;
    const hi = [0, 0, 0, box[3 + ax]];
    hi[ax] = -1;
    all.push(lo, hi);
  }
  // Each plane to integers by its own power of two (a positive scale keeps its half-space).
  const H = all.map((p) => toIntegers(p));
  const n = H.length;
  // A candidate vertex: the exact solution of three planes (Cramer: x_k = det_k / det), checked against all planes
  // as sum(h_k * det_k) + h_3 * det >= 0 with det > 0 (signs flipped when det < 0).
  for (let i = 0; i < n; i++)
    for (let j = i + 1; j < n; j++)
      for (let k = j + 1; k < n; k++) {
        const A: V[] = [
          [H[i][0], H[i][1], H[i][2]],
          [H[j][0], H[j][1], H[j][2]],
          [H[k][0], H[k][1], H[k][2]],
        ];
        const rhs: V = [-H[i][3], -H[j][3], -H[k][3]];
        const det = dot(A[0], cross(A[1], A[2]));
        if (det === 0n) continue;
        // det_k via column replacement: det of A with column k replaced by rhs.
        const dets: bigint[] = [0, 1, 2].map((c) => {
          const m = A.map((r) => [...r] as V);
          for (let r = 0; r < 3; r++) m[r][c] = rhs[r];
          return dot(m[0], cross(m[1], m[2]));
        });
        const sgn = det > 0n ? 1n : -1n;
        let ok = true;
        for (const h of H) {
          const v = (h[0] * dets[0] + h[1] * dets[1] + h[2] * dets[2] + h[3] * det) * sgn;
          if (v < 0n) {
            ok = false;
            break;
          }
        }
        if (ok) return true;
      }
  return false;
}

/** Every corner of the box satisfies every plane (exactly). */
export function boxInsideHalfspaces(box: readonly number[], planes: readonly (readonly number[])[]): boolean {
  for (const p of planes) {
    for (let c = 0; c < 8; c++) {
      const x = c & 1 ? box[3] : box[0];
      const y = c & 2 ? box[4] : box[1];
      const z = c & 4 ? box[5] : box[2];
      if (exactPlaneSign(p, x, y, z) < 0) return false;
    }
  }
  return true;
}

/** Exact sign of a x + b y + c z + d, by integers over one common scale of all seven numbers. */
export function exactPlaneSign(p: readonly number[], x: number, y: number, z: number): number {
  // a*x with a = A 2^e, x = X 2^e: scale products by 2^2e and d by 2^e, so multiply D by the common unit once more.
  const [A, B, C, D, X, Y, Z, one] = toIntegers([p[0], p[1], p[2], p[3], x, y, z, 1]);
  const v = A * X + B * Y + C * Z + D * one;
  return v > 0n ? 1 : v < 0n ? -1 : 0;
}
