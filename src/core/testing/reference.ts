/**
 * A float64 ray/triangle reference, written independently of the core, used as the oracle of the
 * numerics suite, the fuzz tests and the accuracy benchmark.
 *
 * Method: translate the triangle to the ray origin (A, B, C), then take the three signed volumes
 *   U = d . (B x C),  V = d . (C x A),  W = d . (A x B)
 * (the edge functions of the triangle seen along the ray, as in the watertight test of Woop, Benthin
 * and Wald, JCGT 2013, but without the shear and in float64). The ray crosses the triangle exactly
 * when U, V, W share a sign; det = U + V + W = d . N and t = (N . A) / det with N = (v1 - v0) x (v2 - v0).
 *
 * Every quantity comes with a forward error bound (the sum of the absolute values of its terms).
 * A sign is only trusted when the value clears `tolerance.edge * bound`; otherwise the triangle is
 * BORDER: the ray passes within rounding distance of an edge, so a correct f32/f64 core may report it
 * or not. The tolerance is chosen at f32 scale (a few hundred ulps of 2^-24), far above the float64
 * error of this reference, so "definitely hit" here means "any sane f32-or-better test must hit".
 */

import type { Mesh } from '../types';

/** Triangle status for one ray. */
export const MISS = 0;
/** The ray definitely crosses the interior, at a t definitely inside [tMin, tMax]. */
export const HIT = 1;
/** Within tolerance of an edge, a vertex, the ray's t limits, or parallel: either answer is right. */
export const BORDER = 2;
/** Zero area (collinear or repeated vertices): has no interior, must never be reported. */
export const DEGENERATE = 3;
export type TriangleStatus = typeof MISS | typeof HIT | typeof BORDER | typeof DEGENERATE;

export interface RefRay {
  ox: number;
  oy: number;
  oz: number;
  dx: number;
  dy: number;
  dz: number;
  tMin: number;
  tMax: number;
}

export interface Tolerance {
  /** Relative margin an edge function must clear (times its error bound) to count as a definite sign. */
  edge: number;
  /** Relative error allowed on t (times the t error bound computed per triangle). */
  t: number;
}

/** f32-scale tolerance: 256 ulps of 2^-24 on edge functions and on t. */
export const F32_TOLERANCE: Tolerance = { edge: 256 * 2 ** -24, t: 256 * 2 ** -24 };
/**
 * f64-scale tolerance (2^-40, about 8000 ulps of 2^-53), for cores that compute in float64 from f32
 * vertices (the TypeScript core): grazing rays and tiny t are only decidable at this scale.
 */
export const F64_TOLERANCE: Tolerance = { edge: 2 ** -40, t: 2 ** -40 };

/** Result of classifying one triangle against one ray. */
export interface TriangleVerdict {
  status: TriangleStatus;
  /** Parametric distance of the plane crossing (NaN when parallel or degenerate). */
  t: number;
  /** Absolute error allowed on a core's t for this triangle (Infinity when t is meaningless). */
  tErr: number;
}

/** Position of vertex `corner` (0..2) of triangle `prim`, as index into positions / 3. */
export function vertexIndex(mesh: Mesh, prim: number, corner: number): number {
  return mesh.indices ? mesh.indices[prim * 3 + corner] : prim * 3 + corner;
}

export function triangleCount(mesh: Mesh): number {
  return mesh.indices ? mesh.indices.length / 3 : mesh.positions.length / 9;
}

/** Classify triangle `prim` of `mesh` against `ray`. Pure float64, allocates one small object. */
export function classifyTriangle(
  mesh: Mesh,
  prim: number,
  ray: RefRay,
  tol: Tolerance = F32_TOLERANCE,
): TriangleVerdict {
  const p = mesh.positions;
  const i0 = 3 * vertexIndex(mesh, prim, 0);
  const i1 = 3 * vertexIndex(mesh, prim, 1);
  const i2 = 3 * vertexIndex(mesh, prim, 2);
  return classifyCoords(
    p[i0],
    p[i0 + 1],
    p[i0 + 2],
    p[i1],
    p[i1 + 1],
    p[i1 + 2],
    p[i2],
    p[i2 + 1],
    p[i2 + 2],
    ray,
    tol,
  );
}

function signWithin(value: number, bound: number, rel: number): number {
  if (value > rel * bound) return 1;
  if (value < -rel * bound) return -1;
  return 0;
}

/** Classify the triangle (v0, v1, v2) against `ray`. */
export function classifyCoords(
  x0: number,
  y0: number,
  z0: number,
  x1: number,
  y1: number,
  z1: number,
  x2: number,
  y2: number,
  z2: number,
  ray: RefRay,
  tol: Tolerance = F32_TOLERANCE,
): TriangleVerdict {
  // Scale the direction by a power of two (exact) so its largest component is in [1, 2): tiny or huge
  // directions (1e-300, 1e300) would otherwise underflow or overflow the triple products. t scales back exactly.
  const dMax = Math.max(Math.abs(ray.dx), Math.abs(ray.dy), Math.abs(ray.dz));
  const dScale = dMax > 0 && Number.isFinite(dMax) ? 2 ** -Math.floor(Math.log2(dMax)) : 1;
  const dx = ray.dx * dScale,
    dy = ray.dy * dScale,
    dz = ray.dz * dScale;
  // Normal from edges; exactly zero means the f32 vertices are exactly collinear (or repeated).
  const e1x = x1 - x0,
    e1y = y1 - y0,
    e1z = z1 - z0;
  const e2x = x2 - x0,
    e2y = y2 - y0,
    e2z = z2 - z0;
  const nx = e1y * e2z - e1z * e2y;
  const ny = e1z * e2x - e1x * e2z;
  const nz = e1x * e2y - e1y * e2x;
  if (nx === 0 && ny === 0 && nz === 0) return { status: DEGENERATE, t: NaN, tErr: Infinity };
  const nLen = Math.hypot(nx, ny, nz);
  const nBound = Math.hypot(
    Math.abs(e1y * e2z) + Math.abs(e1z * e2y),
    Math.abs(e1z * e2x) + Math.abs(e1x * e2z),
    Math.abs(e1x * e2y) + Math.abs(e1y * e2x),
  );

  const ax = x0 - ray.ox,
    ay = y0 - ray.oy,
    az = z0 - ray.oz;
  const bx = x1 - ray.ox,
    by = y1 - ray.oy,
    bz = z1 - ray.oz;
  const cx = x2 - ray.ox,
    cy = y2 - ray.oy,
    cz = z2 - ray.oz;
  const adx = Math.abs(dx),
    ady = Math.abs(dy),
    adz = Math.abs(dz);

  // U = d . (B x C)
  const u = dx * (by * cz - bz * cy) + dy * (bz * cx - bx * cz) + dz * (bx * cy - by * cx);
  const uB =
    adx * (Math.abs(by * cz) + Math.abs(bz * cy)) +
    ady * (Math.abs(bz * cx) + Math.abs(bx * cz)) +
    adz * (Math.abs(bx * cy) + Math.abs(by * cx));
  // V = d . (C x A)
  const v = dx * (cy * az - cz * ay) + dy * (cz * ax - cx * az) + dz * (cx * ay - cy * ax);
  const vB =
    adx * (Math.abs(cy * az) + Math.abs(cz * ay)) +
    ady * (Math.abs(cz * ax) + Math.abs(cx * az)) +
    adz * (Math.abs(cx * ay) + Math.abs(cy * ax));
  // W = d . (A x B)
  const w = dx * (ay * bz - az * by) + dy * (az * bx - ax * bz) + dz * (ax * by - ay * bx);
  const wB =
    adx * (Math.abs(ay * bz) + Math.abs(az * by)) +
    ady * (Math.abs(az * bx) + Math.abs(ax * bz)) +
    adz * (Math.abs(ax * by) + Math.abs(ay * bx));

  // Formulation-independent floor: a core may compute the same edge function from other vectors (Moller-
  // Trumbore uses o - v0 and the edges), whose rounding scales with |d| * edge length * vertex distance. Without
  // it an origin sitting on a vertex (B ~ 0) would make the bound of U vanish while the core's error does not.
  const eMax = Math.max(
    Math.abs(e1x) + Math.abs(e1y) + Math.abs(e1z),
    Math.abs(e2x) + Math.abs(e2y) + Math.abs(e2z),
    Math.abs(x2 - x1) + Math.abs(y2 - y1) + Math.abs(z2 - z1),
  );
  const rMax =
    Math.abs(ax) +
    Math.abs(ay) +
    Math.abs(az) +
    Math.abs(bx) +
    Math.abs(by) +
    Math.abs(bz) +
    Math.abs(cx) +
    Math.abs(cy) +
    Math.abs(cz);
  const floor = (adx + ady + adz) * eMax * rMax;
  const su = signWithin(u, uB + floor, tol.edge);
  const sv = signWithin(v, vB + floor, tol.edge);
  const sw = signWithin(w, wB + floor, tol.edge);
  // Two definite opposite signs: the ray passes definitely outside.
  if ((su > 0 || sv > 0 || sw > 0) && (su < 0 || sv < 0 || sw < 0)) return { status: MISS, t: NaN, tErr: Infinity };

  const det = dx * nx + dy * ny + dz * nz;
  // Near-degenerate triangle (normal lost in rounding at this tolerance) or ray exactly parallel to the
  // plane: t is meaningless, so the triangle may be reported or not, and t is unconstrained. A ray that
  // is merely nearly parallel (grazing) keeps definite edge signs; its t error grows as 1 / |det| below.
  const nearDegenerate = nLen <= tol.edge * nBound;
  if (nearDegenerate || det === 0) return { status: BORDER, t: NaN, tErr: Infinity };

  // t for the scaled direction, then back to the caller's direction (dScale is a power of two: exact
  // unless t itself overflows or underflows, which then gives an honest Infinity or 0).
  const tS = (nx * ax + ny * ay + nz * az) / det;
  // t error: an error of delta in the plane offset moves t by delta * |N| / |d . N|; the plane offset
  // of an f32-rounded computation errs by about eps * (|A| + |B| + |C|) (vertices relative to origin).
  const aLen = Math.hypot(ax, ay, az) + Math.hypot(bx, by, bz) + Math.hypot(cx, cy, cz);
  const t = tS * dScale;
  const tErr = tol.t * (Math.abs(tS) + (aLen * nLen) / Math.abs(det)) * dScale;

  const inside = su !== 0 && su === sv && sv === sw;
  // A t beyond the double range is no hit (no finite point of the ray reaches the plane).
  if (!Number.isFinite(t)) return { status: MISS, t, tErr: Infinity };
  // Any t outside [tMin, tMax] by more than its error: miss regardless of edges.
  if (!(t >= ray.tMin - tErr) || !(t <= ray.tMax + tErr)) return { status: MISS, t, tErr };
  const tSure = t >= ray.tMin + tErr && t <= ray.tMax - tErr;
  return { status: inside && tSure ? HIT : BORDER, t, tErr };
}

/** The float64 brute-force closest hit: the nearest definite hit, and whether the answer is ambiguous. */
export interface RefClosest {
  /** Nearest definite hit (or -1). */
  prim: number;
  t: number;
  tErr: number;
  /** Number of BORDER triangles (which a correct core may or may not report). */
  borderCount: number;
}

/** Brute-force closest definite hit over all triangles. */
export function referenceClosestHit(mesh: Mesh, ray: RefRay, tol: Tolerance = F32_TOLERANCE): RefClosest {
  const n = triangleCount(mesh);
  let prim = -1,
    t = Infinity,
    tErr = 0,
    borderCount = 0;
  for (let i = 0; i < n; i++) {
    const c = classifyTriangle(mesh, i, ray, tol);
    if (c.status === HIT && c.t < t) {
      prim = i;
      t = c.t;
      tErr = c.tErr;
    } else if (c.status === BORDER) borderCount++;
  }
  return { prim, t: prim >= 0 ? t : NaN, tErr, borderCount };
}

/** What a core answered for one ray. */
export interface CoreAnswer {
  hit: boolean;
  t: number;
  prim: number;
}

/**
 * Judge a core's closest-hit answer against the float64 reference. Returns null when the answer is
 * correct, else a sentence saying what is wrong. Correct means:
 * - a reported triangle is HIT or BORDER for this ray, and the reported t matches its plane crossing
 *   within that triangle's t error (unless t is ill-conditioned there);
 * - no definite HIT lies closer than the reported t (beyond both errors);
 * - a miss is only right when no triangle is a definite HIT.
 * A DEGENERATE (zero-area) triangle must never be reported.
 */
export function judgeClosestHit(
  mesh: Mesh,
  ray: RefRay,
  answer: CoreAnswer,
  tol: Tolerance = F32_TOLERANCE,
): string | null {
  return judgePrepared(mesh, ray, prepareJudge(mesh, ray, tol), answer, tol);
}

/** Everything the judge needs from the whole mesh for one ray, computed once and reused across cores. */
export interface JudgeSummary {
  /** Nearest definite hit (-1 if none) and its t. */
  prim: number;
  t: number;
  /** Smallest t + tErr over definite hits: a reported t beyond it (plus slack) skipped a definite hit. */
  minUpper: number;
}

export function prepareJudge(mesh: Mesh, ray: RefRay, tol: Tolerance = F32_TOLERANCE): JudgeSummary {
  const n = triangleCount(mesh);
  let prim = -1,
    t = Infinity,
    minUpper = Infinity;
  for (let i = 0; i < n; i++) {
    const c = classifyTriangle(mesh, i, ray, tol);
    if (c.status !== HIT) continue;
    if (c.t < t) {
      t = c.t;
      prim = i;
    }
    if (c.t + c.tErr < minUpper) minUpper = c.t + c.tErr;
  }
  return { prim, t, minUpper };
}

/** judgeClosestHit with the mesh-wide part precomputed by prepareJudge (O(1) triangle tests per answer). */
export function judgePrepared(
  mesh: Mesh,
  ray: RefRay,
  summary: JudgeSummary,
  answer: CoreAnswer,
  tol: Tolerance = F32_TOLERANCE,
): string | null {
  const n = triangleCount(mesh);
  if (!answer.hit) {
    return summary.prim >= 0 ? `missed: triangle ${summary.prim} is definitely hit at t=${summary.t}` : null;
  }
  if (!(answer.prim >= 0 && answer.prim < n) || !Number.isInteger(answer.prim))
    return `reported prim ${answer.prim} is not a triangle index (0..${n - 1})`;
  const c = classifyTriangle(mesh, answer.prim, ray, tol);
  if (c.status === DEGENERATE) return `reported zero-area triangle ${answer.prim}`;
  if (c.status === MISS)
    return `reported triangle ${answer.prim} at t=${answer.t}, but the ray definitely misses it (plane t=${c.t})`;
  if (!Number.isFinite(answer.t)) return `reported a non-finite t=${answer.t} for triangle ${answer.prim}`;
  if (Number.isFinite(c.tErr) && Math.abs(answer.t - c.t) > c.tErr)
    return `triangle ${answer.prim}: t=${answer.t} but float64 t=${c.t} (allowed error ${c.tErr})`;
  const slack = Number.isFinite(c.tErr) ? c.tErr : tol.t * Math.abs(answer.t);
  if (answer.t < ray.tMin - slack || answer.t > ray.tMax + slack)
    return `reported t=${answer.t} outside the ray's [${ray.tMin}, ${ray.tMax}]`;
  if (summary.minUpper + slack < answer.t)
    return `reported t=${answer.t}, but triangle ${summary.prim} is definitely hit closer, at t=${summary.t}`;
  return null;
}

/** Judge an any-hit (occlusion) answer: true is right unless nothing can be hit; false only if no definite hit. */
export function judgeAnyHit(mesh: Mesh, ray: RefRay, answer: boolean, tol: Tolerance = F32_TOLERANCE): string | null {
  const n = triangleCount(mesh);
  let hitOrBorder = false;
  for (let i = 0; i < n; i++) {
    const c = classifyTriangle(mesh, i, ray, tol);
    if (c.status === HIT && !answer) return `anyHit said false, but triangle ${i} is definitely hit at t=${c.t}`;
    if (c.status === HIT || c.status === BORDER) hitOrBorder = true;
  }
  if (answer && !hitOrBorder) return 'anyHit said true, but every triangle is definitely missed';
  return null;
}

/** The unambiguous outcome of a ray, when there is one. */
export interface RefOutcome {
  /** 'ambiguous' when a BORDER triangle could be the answer (edge, vertex, t limit, parallel). */
  kind: 'hit' | 'miss' | 'ambiguous';
  /** Nearest definite hit (-1 if none) and every definite hit at the same t within errors (duplicates). */
  prim: number;
  prims: number[];
  t: number;
  tErr: number;
}

/** Classify the whole query: a definite nearest hit, a definite miss, or ambiguous. */
export function referenceOutcome(mesh: Mesh, ray: RefRay, tol: Tolerance = F32_TOLERANCE): RefOutcome {
  const n = triangleCount(mesh);
  const verdicts: TriangleVerdict[] = [];
  let best = -1;
  for (let i = 0; i < n; i++) {
    const c = classifyTriangle(mesh, i, ray, tol);
    verdicts.push(c);
    if (c.status === HIT && (best < 0 || c.t < verdicts[best].t)) best = i;
  }
  const bt = best >= 0 ? verdicts[best].t : Infinity;
  const be = best >= 0 ? verdicts[best].tErr : 0;
  const prims: number[] = [];
  let ambiguous = false;
  for (let i = 0; i < n; i++) {
    const c = verdicts[i];
    if (c.status === BORDER && (!Number.isFinite(c.tErr) || c.t - c.tErr <= bt + be)) ambiguous = true;
    if (c.status === HIT && best >= 0 && Math.abs(c.t - bt) <= c.tErr + be) prims.push(i);
  }
  return {
    kind: ambiguous ? 'ambiguous' : best >= 0 ? 'hit' : 'miss',
    prim: best,
    prims,
    t: best >= 0 ? bt : NaN,
    tErr: be,
  };
}

/**
 * Number of nodes of a flat BVH (format.ts) whose box the ray pierces within [tMin, tMax], each box
 * first inflated by `inflate` times its size plus its magnitude (so rounding never undercounts), and by `absPad`
 * on every side: the absolute padding a core documents for its box tests (the TS core grows every box by
 * (scene scale + max |origin|) * 2^-40, src/core/query/ray.ts), which no relative inflation covers for tiny boxes.
 * A correct traversal visits only pierced nodes, so this bounds the core's nodesVisited counter.
 */
export function countPiercedNodes(
  f32: Float32Array,
  nodeCount: number,
  ray: RefRay,
  inflate = 2 ** -20,
  absPad = 0,
): number {
  let count = 0;
  const o = [ray.ox, ray.oy, ray.oz],
    d = [ray.dx, ray.dy, ray.dz];
  for (let i = 0; i < nodeCount; i++) {
    let t0 = ray.tMin,
      t1 = ray.tMax;
    for (let k = 0; k < 3 && t0 <= t1; k++) {
      const lo0 = f32[i * 8 + k],
        hi0 = f32[i * 8 + 3 + k];
      // 2^-148: two of the smallest f32 steps, since a box rounded outward from 0 reaches +-2^-149.
      const pad = inflate * (hi0 - lo0 + Math.abs(lo0) + Math.abs(hi0)) + 2 ** -148 + absPad;
      const lo = lo0 - pad,
        hi = hi0 + pad;
      if (d[k] === 0) {
        if (o[k] < lo || o[k] > hi) t1 = -Infinity;
        continue;
      }
      let a = (lo - o[k]) / d[k],
        b = (hi - o[k]) / d[k];
      if (a > b) [a, b] = [b, a];
      // Widen the slab interval by its own rounding (relative 2^-40) so an exact grazing stays in.
      a -= Math.abs(a) * 2 ** -40;
      b += Math.abs(b) * 2 ** -40;
      if (a > t0) t0 = a;
      if (b < t1) t1 = b;
    }
    if (t0 <= t1) count++;
  }
  return count;
}
