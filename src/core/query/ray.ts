/**
 * Ray preparation shared by every query: validity check, inverse direction and slab offsets for the box test,
 * and the per-ray shear/permutation constants of the watertight triangle test (Woop, Benthin, Wald 2013).
 */

/** f32 unit roundoff and gamma(3) = 3u / (1 - 3u) (Pharr et al.; Ize 2013, "Robust BVH Ray Traversal"). */
const U32 = 2 ** -24;
const GAMMA3 = (3 * U32) / (1 - 3 * U32);
/** The far slab distance is scaled up by 1 + 2 gamma(3) so rounding never makes a box miss its own triangle. */
export const TWO_GAMMA3 = 2 * GAMMA3;
const FLUSH = 2 ** -60;
const PAD = 2 ** -40;

/** A ray prepared for traversal; one module-level instance is reused by the queries (no allocation per ray). */
export class PreparedRay {
  // The number fields start as -0 (not a small integer) so V8 gives them a double representation from the start:
  // a field that starts as 0 is kept as a small integer while only 0 is stored (the batch's tMin), and optimized
  // code then converts it to a double at every use in the box tests.
  ox = -0;
  oy = -0;
  oz = -0;
  dx = -0;
  dy = -0;
  dz = -0;
  tMin = -0;
  tMax = -0;
  /** 1/d per axis: +-Infinity for a zero component (the sign of -0 is kept). */
  idx = -0;
  idy = -0;
  idz = -0;
  /**
   * Origins used against the near and far slab planes: the origin shifted by `pad` so each box is tested as if
   * grown by pad on every side (see prepareRay). Near plane distance = (plane - on) * id, far = (plane - of) * id.
   */
  onX = -0;
  onY = -0;
  onZ = -0;
  ofX = -0;
  ofY = -0;
  ofZ = -0;
  /** Word offsets (0 = min, 3 = max) of the near slab per axis; the far slab is the other one. */
  nearX = 0;
  nearY = 0;
  nearZ = 0;
  // Watertight: kz = axis of the largest |d|, kx, ky the others (swapped when d[kz] < 0 to keep the winding).
  kx = 0;
  ky = 0;
  kz = 0;
  sx = -0;
  sy = -0;
  sz = -0;
  /** True once setupWatertight has run for this ray. */
  wtReady = false;
  /** Origin permuted into the watertight frame. */
  okx = -0;
  oky = -0;
  okz = -0;
  /** Output of the triangle tests: distance and barycentrics (u for v1, v for v2). */
  t = -0;
  u = -0;
  v = -0;
}

/**
 * Fills `pr` from a ray; returns false (the query is a miss) for a NaN or infinite component, a zero direction,
 * a NaN tMin/tMax or an empty interval.
 *
 * `sceneScale` (the largest coordinate magnitude of the tree's root box) sets the box padding: every box is tested
 * as if grown by pad = (sceneScale + max |origin|) * 2^-40 on each side. Ize 2013's 1 + 2 gamma(3) covers the
 * rounding of the slab distances; the padding covers the rounding of the f64 triangle tests, which may accept a
 * point a few ulps (~2^-52 relative) outside the triangle (for instance an origin lying on the triangle, t = 0):
 * without it the box could reject a hit the triangle test accepts. It also removes 0 * Infinity = NaN for rays
 * in a slab plane. 2^-40 is ~4000x the triangle tests' error and far below any f32 feature size (2^-24).
 */
export function prepareRay(
  pr: PreparedRay,
  ox: number,
  oy: number,
  oz: number,
  dx: number,
  dy: number,
  dz: number,
  tMin: number,
  tMax: number,
  sceneScale = 0,
): boolean {
  // x - x is 0 only for finite x.
  if (ox - ox !== 0 || oy - oy !== 0 || oz - oz !== 0 || dx - dx !== 0 || dy - dy !== 0 || dz - dz !== 0) return false;
  if (dx === 0 && dy === 0 && dz === 0) return false;
  if (!(tMin <= tMax)) return false;
  // Flush components negligible next to the largest one (below 2^-60 of it) to a signed zero: the ray moves by
  // less than one part in 10^18, and the slab and triangle tests then agree exactly (a subnormal component would
  // otherwise overflow 1/d in one test and not in the other).
  const m = Math.max(Math.abs(dx), Math.abs(dy), Math.abs(dz)) * FLUSH;
  // d * 0 is a zero with the sign of d.
  if (Math.abs(dx) < m) dx *= 0;
  if (Math.abs(dy) < m) dy *= 0;
  if (Math.abs(dz) < m) dz *= 0;
  pr.ox = ox;
  pr.oy = oy;
  pr.oz = oz;
  pr.dx = dx;
  pr.dy = dy;
  pr.dz = dz;
  pr.tMin = tMin;
  pr.tMax = tMax;
  const ix = 1 / dx;
  const iy = 1 / dy;
  const iz = 1 / dz;
  pr.idx = ix;
  pr.idy = iy;
  pr.idz = iz;
  pr.nearX = ix < 0 ? 3 : 0;
  pr.nearY = iy < 0 ? 3 : 0;
  pr.nearZ = iz < 0 ? 3 : 0;
  const pad = (Math.max(Math.abs(ox), Math.abs(oy), Math.abs(oz)) + (sceneScale > 0 ? sceneScale : 0)) * PAD;
  // Near plane min - pad when d >= 0 (max + pad otherwise): (min - pad - o) = (min - (o + pad)).
  pr.onX = ix < 0 ? ox - pad : ox + pad;
  pr.ofX = ix < 0 ? ox + pad : ox - pad;
  pr.onY = iy < 0 ? oy - pad : oy + pad;
  pr.ofY = iy < 0 ? oy + pad : oy - pad;
  pr.onZ = iz < 0 ? oz - pad : oz + pad;
  pr.ofZ = iz < 0 ? oz + pad : oz - pad;
  // The watertight shear/permutation is set up on the first triangle test (most rays of a scene miss early).
  pr.wtReady = false;
  return true;
}

/** Per-ray setup of the watertight test (Woop et al. 2013, section 3): permutation and shear constants. */
export function setupWatertight(pr: PreparedRay): void {
  const dx = pr.dx;
  const dy = pr.dy;
  const dz = pr.dz;
  const ox = pr.ox;
  const oy = pr.oy;
  const oz = pr.oz;
  const ax = Math.abs(dx);
  const ay = Math.abs(dy);
  const az = Math.abs(dz);
  let kz = 0;
  if (ay > ax) kz = 1;
  if (az > (kz === 0 ? ax : ay)) kz = 2;
  let kx = kz === 2 ? 0 : kz + 1;
  let ky = kx === 2 ? 0 : kx + 1;
  const dkz = kz === 0 ? dx : kz === 1 ? dy : dz;
  if (dkz < 0) {
    const t = kx;
    kx = ky;
    ky = t;
  }
  const dkx = kx === 0 ? dx : kx === 1 ? dy : dz;
  const dky = ky === 0 ? dx : ky === 1 ? dy : dz;
  pr.kx = kx;
  pr.ky = ky;
  pr.kz = kz;
  pr.sx = dkx / dkz;
  pr.sy = dky / dkz;
  pr.sz = 1 / dkz;
  pr.okx = kx === 0 ? ox : kx === 1 ? oy : oz;
  pr.oky = ky === 0 ? ox : ky === 1 ? oy : oz;
  pr.okz = kz === 0 ? ox : kz === 1 ? oy : oz;
  pr.wtReady = true;
}

/**
 * The far limit for box tests given the current closest distance `best`: best + |best| 2 gamma(3), capped at the
 * largest finite double so a ray parallel to a slab outside it (near = far = +Infinity) is never a hit.
 */
export function farLimit(best: number): number {
  const lim = best + Math.abs(best) * TWO_GAMMA3;
  return lim < Number.MAX_VALUE ? lim : Number.MAX_VALUE;
}
