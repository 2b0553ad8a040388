/**
 * Exact triangle-triangle intersection of CLOSED triangles (boundary included), for the narrow phase of collision.
 *
 * Exact: every decision is the sign of an exact predicate (exact.ts), so the answer is the true answer for the given
 * doubles, with no tolerance: touching at a vertex or along an edge counts as intersecting, a gap of one ulp does not.
 * Degenerate triangles (zero area: repeated vertices or three collinear points) are the segment or point they are.
 * Symmetric by construction: the answer is a property of the two point sets, so A vs B equals B vs A.
 *
 * Formulation (an edge-based one, in the spirit of Guigue & Devillers 2003, "Fast and Robust Triangle-Triangle
 * Overlap Test Using Orientation Predicates", extended to degenerate triangles): two closed triangles meet iff an
 * edge of one meets the other. (If they meet and one is degenerate, it is the union of its edges; if both are proper
 * and not coplanar their intersection is a segment on the planes' common line whose endpoints lie on an edge of one
 * of them; if coplanar, an extreme point of the convex intersection lies on an edge of one.) A segment meets a
 * triangle when it crosses the triangle's plane inside the triangle (three signed volumes agree), or, when it lies in
 * the plane, in all three axis projections: intersection survives every projection, and one projection (an axis
 * the plane's normal is not perpendicular to) is one-to-one on the plane, so all three agreeing proves it.
 */
import { orient2d, orient3d } from './exact';

/** The six vertices under test: T1 = vertices 0..2, T2 = vertices 3..5 (x, y, z each). */
const P = new Float64Array(18);

/** Sign of orient3d over vertices i, j, k, l of P. */
function o3(i: number, j: number, k: number, l: number): number {
  const a = 3 * i;
  const b = 3 * j;
  const c = 3 * k;
  const d = 3 * l;
  return orient3d(
    P[a],
    P[a + 1],
    P[a + 2],
    P[b],
    P[b + 1],
    P[b + 2],
    P[c],
    P[c + 1],
    P[c + 2],
    P[d],
    P[d + 1],
    P[d + 2],
  );
}

/** Sign of orient2d of vertices i, j, k projected along axis `drop` (the other two axes, in cyclic order). */
function o2(i: number, j: number, k: number, drop: number): number {
  const u = drop === 0 ? 1 : drop === 1 ? 2 : 0;
  const v = drop === 0 ? 2 : drop === 1 ? 0 : 1;
  return orient2d(P[3 * i + u], P[3 * i + v], P[3 * j + u], P[3 * j + v], P[3 * k + u], P[3 * k + v]);
}

/** True when vertices i, j, k are collinear (or coincide): their cross product is exactly zero. */
function collinear(i: number, j: number, k: number): boolean {
  return o2(i, j, k, 0) === 0 && o2(i, j, k, 1) === 0 && o2(i, j, k, 2) === 0;
}

/** Vertex k lies in the axis-aligned box of i and j, in projection `drop` (exact comparisons). */
function inSpan2(i: number, j: number, k: number, drop: number): boolean {
  for (let ax = 0; ax < 3; ax++) {
    if (ax === drop) continue;
    const a = P[3 * i + ax];
    const b = P[3 * j + ax];
    const x = P[3 * k + ax];
    if (x < (a < b ? a : b) || x > (a < b ? b : a)) return false;
  }
  return true;
}

/** Closed segments ij and kl meet in projection `drop` (either may be a point). */
function segSeg2(i: number, j: number, k: number, l: number, drop: number): boolean {
  const d1 = o2(i, j, k, drop);
  const d2 = o2(i, j, l, drop);
  const d3 = o2(k, l, i, drop);
  const d4 = o2(k, l, j, drop);
  if (d1 * d2 < 0 && d3 * d4 < 0) return true;
  return (
    (d1 === 0 && inSpan2(i, j, k, drop)) ||
    (d2 === 0 && inSpan2(i, j, l, drop)) ||
    (d3 === 0 && inSpan2(k, l, i, drop)) ||
    (d4 === 0 && inSpan2(k, l, j, drop))
  );
}

/** Vertex p in the closed triangle abc in projection `drop`, given the projected triangle's orientation s != 0. */
function pointInTri2(p: number, a: number, b: number, c: number, drop: number, s: number): boolean {
  return o2(a, b, p, drop) * s >= 0 && o2(b, c, p, drop) * s >= 0 && o2(c, a, p, drop) * s >= 0;
}

/** Closed segment pq meets closed triangle abc in projection `drop` (the projected triangle may be degenerate). */
function segTri2(p: number, q: number, a: number, b: number, c: number, drop: number): boolean {
  const s = o2(a, b, c, drop);
  if (s !== 0 && (pointInTri2(p, a, b, c, drop, s) || pointInTri2(q, a, b, c, drop, s))) return true;
  return segSeg2(p, q, a, b, drop) || segSeg2(p, q, b, c, drop) || segSeg2(p, q, c, a, drop);
}

/** Closed segments pq and rs meet in 3D. */
function segSeg3(p: number, q: number, r: number, s: number): boolean {
  if (o3(p, q, r, s) !== 0) return false;
  return segSeg2(p, q, r, s, 0) && segSeg2(p, q, r, s, 1) && segSeg2(p, q, r, s, 2);
}

/**
 * Closed segment pq meets the PROPER (non-collinear) triangle abc; sp, sq are the signs of p and q against the
 * triangle's plane (orient3d(a, b, c, .)).
 */
function segTriProper(p: number, q: number, a: number, b: number, c: number, sp: number, sq: number): boolean {
  if (sp * sq > 0) return false;
  if (sp === 0 && sq === 0) {
    return segTri2(p, q, a, b, c, 0) && segTri2(p, q, a, b, c, 1) && segTri2(p, q, a, b, c, 2);
  }
  // pq crosses (or ends on) the plane at one point: it is inside the triangle iff the line pq passes on the same
  // side of all three edges (signed volumes of no two opposite strict signs).
  const v1 = o3(p, q, a, b);
  const v2 = o3(p, q, b, c);
  const v3 = o3(p, q, c, a);
  return !((v1 > 0 || v2 > 0 || v3 > 0) && (v1 < 0 || v2 < 0 || v3 < 0));
}

/** Closed segment pq meets the degenerate (collinear) triangle abc: the union of its edges. */
function segTriDegenerate(p: number, q: number, a: number, b: number, c: number): boolean {
  return segSeg3(p, q, a, b) || segSeg3(p, q, b, c) || segSeg3(p, q, c, a);
}

function boxesDisjoint(): boolean {
  for (let ax = 0; ax < 3; ax++) {
    const a0 = P[ax];
    const a1 = P[3 + ax];
    const a2 = P[6 + ax];
    const b0 = P[9 + ax];
    const b1 = P[12 + ax];
    const b2 = P[15 + ax];
    const aMin = a0 < a1 ? (a0 < a2 ? a0 : a2) : a1 < a2 ? a1 : a2;
    const aMax = a0 > a1 ? (a0 > a2 ? a0 : a2) : a1 > a2 ? a1 : a2;
    const bMin = b0 < b1 ? (b0 < b2 ? b0 : b2) : b1 < b2 ? b1 : b2;
    const bMax = b0 > b1 ? (b0 > b2 ? b0 : b2) : b1 > b2 ? b1 : b2;
    if (aMax < bMin || bMax < aMin) return true;
  }
  return false;
}

/** One side's edges against the other triangle: vertices e0..e0+2 against triangle t0..t0+2. */
function edgesMeet(e0: number, t0: number, proper: boolean, s0: number, s1: number, s2: number): boolean {
  const a = t0;
  const b = t0 + 1;
  const c = t0 + 2;
  if (proper) {
    return (
      segTriProper(e0, e0 + 1, a, b, c, s0, s1) ||
      segTriProper(e0 + 1, e0 + 2, a, b, c, s1, s2) ||
      segTriProper(e0 + 2, e0, a, b, c, s2, s0)
    );
  }
  return (
    segTriDegenerate(e0, e0 + 1, a, b, c) ||
    segTriDegenerate(e0 + 1, e0 + 2, a, b, c) ||
    segTriDegenerate(e0 + 2, e0, a, b, c)
  );
}

/**
 * True when the closed triangles t1[o1 .. o1+9) and t2[o2 .. o2+9) (v0, v1, v2 as x, y, z) share at least one point.
 * Exact for any finite doubles. Allocates nothing unless an exact fallback runs (see exact.ts).
 */
export function trianglesIntersect(t1: ArrayLike<number>, o1: number, t2: ArrayLike<number>, o2: number): boolean {
  for (let k = 0; k < 9; k++) {
    P[k] = t1[o1 + k];
    P[9 + k] = t2[o2 + k];
  }
  if (boxesDisjoint()) return false;
  // Signs of each triangle's vertices against the other's plane; all strictly on one side = apart (Moller 1997).
  // A degenerate triangle spans no plane: every sign against it is exactly 0, so it never rejects here.
  const a0 = o3(3, 4, 5, 0);
  const a1 = o3(3, 4, 5, 1);
  const a2 = o3(3, 4, 5, 2);
  if (a0 * a1 > 0 && a1 * a2 > 0) return false;
  const b0 = o3(0, 1, 2, 3);
  const b1 = o3(0, 1, 2, 4);
  const b2 = o3(0, 1, 2, 5);
  if (b0 * b1 > 0 && b1 * b2 > 0) return false;
  // A nonzero sign proves the triangle spans a plane; only all-zero signs need the collinearity test.
  const proper2 = a0 !== 0 || a1 !== 0 || a2 !== 0 || !collinear(3, 4, 5);
  const proper1 = b0 !== 0 || b1 !== 0 || b2 !== 0 || !collinear(0, 1, 2);
  return edgesMeet(0, 3, proper2, a0, a1, a2) || edgesMeet(3, 0, proper1, b0, b1, b2);
}
