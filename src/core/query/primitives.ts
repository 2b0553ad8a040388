/**
 * Ray/box and ray/triangle primitives, exported so instrumented traversals (src/core/record/) share the exact
 * arithmetic of the fast queries.
 */
import { setupWatertight, TWO_GAMMA3, type PreparedRay } from './ray';

const FAR_SCALE = 1 + TWO_GAMMA3;
const NEAR_SCALE = 1 / FAR_SCALE;

/**
 * Robust slab test (Ize 2013, "Robust BVH Ray Traversal", with Williams et al. 2005's sign-selected slabs).
 * Box = f32[base .. base+6) (min xyz, max xyz), tested grown by the ray's pad (prepareRay). `limit` is the far
 * bound already widened by farLimit(). Returns the entry distance (>= tMin) or Infinity on a miss.
 *
 * A zero direction component has an infinite inverse; a ray lying in a slab plane gives 0 * inf = NaN. Every
 * comparison below is written so a NaN slab distance is ignored (the ray counts as inside that slab, which is
 * correct for a ray on the boundary plane and for a flat box containing the ray).
 */
export function intersectRayAABB(pr: PreparedRay, f32: Float32Array, base: number, limit: number): number {
  let tNear = pr.tMin;
  let tFar = Infinity;
  let t = (f32[base + pr.nearX] - pr.onX) * pr.idx;
  if (t > tNear) tNear = t;
  t = (f32[base + 3 - pr.nearX] - pr.ofX) * pr.idx;
  if (t < tFar) tFar = t;
  t = (f32[base + 1 + pr.nearY] - pr.onY) * pr.idy;
  if (t > tNear) tNear = t;
  t = (f32[base + 4 - pr.nearY] - pr.ofY) * pr.idy;
  if (t < tFar) tFar = t;
  t = (f32[base + 2 + pr.nearZ] - pr.onZ) * pr.idz;
  if (t > tNear) tNear = t;
  t = (f32[base + 5 - pr.nearZ] - pr.ofZ) * pr.idz;
  if (t < tFar) tFar = t;
  // Ize 2013: widen the far distance by 1 + 2 gamma(3) to cover the rounding of the slab distances.
  tFar = tFar >= 0 ? tFar * FAR_SCALE : tFar * NEAR_SCALE;
  if (tFar > limit) tFar = limit;
  return tNear <= tFar ? tNear : Infinity;
}

/**
 * True when the triangle (a, b, c are float offsets of its three vertices in `v`) has exactly zero area in f64:
 * its edge cross product is the zero vector. Such triangles never report hits.
 */
export function isZeroAreaTriangle(v: Float32Array, a: number, b: number, c: number): boolean {
  const e1x = v[b] - v[a];
  const e1y = v[b + 1] - v[a + 1];
  const e1z = v[b + 2] - v[a + 2];
  const e2x = v[c] - v[a];
  const e2y = v[c + 1] - v[a + 1];
  const e2z = v[c + 2] - v[a + 2];
  return e1y * e2z - e1z * e2y === 0 && e1z * e2x - e1x * e2z === 0 && e1x * e2y - e1y * e2x === 0;
}

/**
 * Watertight ray/triangle test (Woop, Benthin, Wald 2013, JCGT 2(1)), in f64. Hit when tMin <= t <= tMax; writes
 * pr.t, pr.u (weight of vertex b), pr.v (weight of vertex c). Edges shared by two triangles are never both missed.
 */
export function intersectRayTriangleWatertight(
  pr: PreparedRay,
  tMax: number,
  v: Float32Array,
  a: number,
  b: number,
  c: number,
): boolean {
  if (!pr.wtReady) setupWatertight(pr);
  const kx = pr.kx;
  const ky = pr.ky;
  const kz = pr.kz;
  const okx = pr.okx;
  const oky = pr.oky;
  const okz = pr.okz;
  const sx = pr.sx;
  const sy = pr.sy;
  const az = v[a + kz] - okz;
  const bz = v[b + kz] - okz;
  const cz = v[c + kz] - okz;
  const ax = v[a + kx] - okx - sx * az;
  const ay = v[a + ky] - oky - sy * az;
  const bx = v[b + kx] - okx - sx * bz;
  const by = v[b + ky] - oky - sy * bz;
  const cx = v[c + kx] - okx - sx * cz;
  const cy = v[c + ky] - oky - sy * cz;
  const U = cx * by - cy * bx;
  const V = ax * cy - ay * cx;
  const W = bx * ay - by * ax;
  if ((U < 0 || V < 0 || W < 0) && (U > 0 || V > 0 || W > 0)) return false;
  const det = U + V + W;
  if (det === 0) return false;
  const sz = pr.sz;
  let t = (sz * (U * az + V * bz + W * cz)) / det;
  // For a tiny direction sz = 1/d[kz] is huge and the product overflows although t ~ |edge| / |d| is finite:
  // divide first on that rare path only (ordinary rays keep the exact arithmetic of Woop et al.).
  if (t - t !== 0) t = sz * ((U * az + V * bz + W * cz) / det);
  // t must be finite: a hit that overflows to Infinity (tiny directions) is no hit.
  if (!(t >= pr.tMin && t <= tMax && t < Infinity)) return false;
  if (isZeroAreaTriangle(v, a, b, c)) return false;
  pr.t = t;
  pr.u = V / det;
  pr.v = W / det;
  return true;
}

/**
 * Moller-Trumbore ray/triangle test (1997), in f64: faster setup, not watertight (rays through shared edges can
 * slip between triangles). Same contract as intersectRayTriangleWatertight.
 */
export function intersectRayTriangleMoller(
  pr: PreparedRay,
  tMax: number,
  v: Float32Array,
  a: number,
  b: number,
  c: number,
): boolean {
  const v0x = v[a];
  const v0y = v[a + 1];
  const v0z = v[a + 2];
  const e1x = v[b] - v0x;
  const e1y = v[b + 1] - v0y;
  const e1z = v[b + 2] - v0z;
  const e2x = v[c] - v0x;
  const e2y = v[c + 1] - v0y;
  const e2z = v[c + 2] - v0z;
  const dx = pr.dx;
  const dy = pr.dy;
  const dz = pr.dz;
  const px = dy * e2z - dz * e2y;
  const py = dz * e2x - dx * e2z;
  const pz = dx * e2y - dy * e2x;
  const det = e1x * px + e1y * py + e1z * pz;
  if (det === 0) return false;
  const inv = 1 / det;
  // A subnormal det (a tiny direction) makes 1 / det overflow, and u, w, t would come out infinite or NaN for a
  // finite hit: divide by det instead there (found by the fuzz, tests/numerics/fuzz.test.ts; the WASM core mirrors).
  const huge = !(Math.abs(inv) < Infinity);
  const tx = pr.ox - v0x;
  const ty = pr.oy - v0y;
  const tz = pr.oz - v0z;
  const uNum = tx * px + ty * py + tz * pz;
  const u = huge ? uNum / det : uNum * inv;
  if (!(u >= 0 && u <= 1)) return false;
  const qx = ty * e1z - tz * e1y;
  const qy = tz * e1x - tx * e1z;
  const qz = tx * e1y - ty * e1x;
  const wNum = dx * qx + dy * qy + dz * qz;
  const w = huge ? wNum / det : wNum * inv;
  if (!(w >= 0 && u + w <= 1)) return false;
  const tNum = e2x * qx + e2y * qy + e2z * qz;
  const t = huge ? tNum / det : tNum * inv;
  // t must be finite: a hit that overflows to Infinity (tiny directions) is no hit.
  if (!(t >= pr.tMin && t <= tMax && t < Infinity)) return false;
  if (isZeroAreaTriangle(v, a, b, c)) return false;
  pr.t = t;
  pr.u = u;
  pr.v = w;
  return true;
}
