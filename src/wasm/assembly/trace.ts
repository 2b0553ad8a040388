// Batch ray queries (closest hit, any hit) over a BVH in the shared node format (src/core/format.ts).
// Rays come in as 6 f32 per ray (origin, direction) in linear memory; hits go out through outT/outPrim
// (closest) or outHit (any): one call per batch, no per-ray JS call.
//
// Robustness (same rules as the TypeScript core):
// - Box test: slab test in f32 with the far distance scaled by 1 + 2*gamma(3) (PBRT 3rd ed. 3.9.2), so
//   rounding never culls a box the ray really enters. Axis-parallel rays get an infinite inverse; a NaN
//   slab distance (0 * inf, origin on the slab plane) is ignored by the comparisons, never a false hit.
// - Triangle test: f64 arithmetic from the f32 vertices, watertight (Woop, Benthin, Wald 2013, JCGT 2(1))
//   by default, Moller-Trumbore (1997) selectable. det == 0 (zero-area or edge-on) never hits.
// - Ties in t go to the lower input triangle index, so the answer does not depend on traversal order
//   and matches the TypeScript core exactly.
//
// Triangle vertices are gathered in leaf order (9 f32 per primitive slot, see gatherTriangles) so a leaf
// reads one contiguous run of memory instead of chasing indices.

import { NODE_BYTES, W_LINK_OFF, W_META_OFF } from './layout';

// f32 unit roundoff and gamma(3) = 3u / (1 - 3u); the far slab distance is widened by 1 + 2 gamma(3)
// (Ize 2013, "Robust BVH Ray Traversal"), exactly as src/core/query/primitives.ts does.
const U32: f64 = 5.960464477539063e-8;
const GAMMA3: f64 = (3.0 * U32) / (1.0 - 3.0 * U32);
const TWO_GAMMA3: f64 = 2.0 * GAMMA3;
const FAR_SCALE: f64 = 1.0 + TWO_GAMMA3;
const NEAR_SCALE: f64 = 1.0 / FAR_SCALE;
const MAX_F64: f64 = 1.7976931348623157e308;

export const TEST_WATERTIGHT: i32 = 0;
export const TEST_MOLLER: i32 = 1;

// Per-ray state (mirrors PreparedRay in src/core/query/ray.ts), module-level so the loops allocate nothing.
let ox: f64 = 0, oy: f64 = 0, oz: f64 = 0;
let dx: f64 = 0, dy: f64 = 0, dz: f64 = 0;
let idx_: f64 = 0, idy_: f64 = 0, idz_: f64 = 0;
// Byte offsets (0 = min, 12 = max) of the near slab per axis.
let nearX: usize = 0, nearY: usize = 0, nearZ: usize = 0;
let kx: i32 = 0, ky: i32 = 1, kz: i32 = 2;
let sx: f64 = 0, sy: f64 = 0, sz: f64 = 0;
let okx: f64 = 0, oky: f64 = 0, okz: f64 = 0;
let rayTMin: f64 = 0;

/** Copy the 9 vertex floats of each primitive slot k (triangle prims[k]) to tri + 36k (= BVH.leafTriangles). */
export function gatherTriangles(pos: usize, idx: usize, prims: usize, triCount: u32, tri: usize): void {
  for (let k: u32 = 0; k < triCount; k++) {
    const p = load<u32>(prims + (<usize>k << 2));
    const dst = tri + <usize>k * 36;
    for (let j: u32 = 0; j < 3; j++) {
      const v = idx != 0 ? load<u32>(idx + ((<usize>p * 3 + j) << 2)) : p * 3 + j;
      const src = pos + <usize>v * 12;
      store<f32>(dst + j * 12, load<f32>(src));
      store<f32>(dst + j * 12 + 4, load<f32>(src + 4));
      store<f32>(dst + j * 12 + 8, load<f32>(src + 8));
    }
  }
}

@inline function comp(x: f64, y: f64, z: f64, k: i32): f64 {
  return k == 0 ? x : k == 1 ? y : z;
}

/** Mirrors prepareRay: false (a miss) for a non-finite component, a zero direction or tMin > tMax. */
function setupRay(rays: usize, r: u32, tMin: f64, tMax: f64): bool {
  const p = rays + <usize>r * 24;
  ox = <f64>load<f32>(p);
  oy = <f64>load<f32>(p, 4);
  oz = <f64>load<f32>(p, 8);
  dx = <f64>load<f32>(p, 12);
  dy = <f64>load<f32>(p, 16);
  dz = <f64>load<f32>(p, 20);
  if (ox - ox != 0 || oy - oy != 0 || oz - oz != 0 || dx - dx != 0 || dy - dy != 0 || dz - dz != 0) return false;
  if (dx == 0 && dy == 0 && dz == 0) return false;
  if (!(tMin <= tMax)) return false;
  rayTMin = tMin;
  idx_ = 1.0 / dx;
  idy_ = 1.0 / dy;
  idz_ = 1.0 / dz;
  nearX = idx_ < 0 ? 12 : 0;
  nearY = idy_ < 0 ? 12 : 0;
  nearZ = idz_ < 0 ? 12 : 0;
  const ax = Math.abs(dx), ay = Math.abs(dy), az = Math.abs(dz);
  kz = 0;
  if (ay > ax) kz = 1;
  if (az > (kz == 0 ? ax : ay)) kz = 2;
  kx = kz == 2 ? 0 : kz + 1;
  ky = kx == 2 ? 0 : kx + 1;
  const dkz = comp(dx, dy, dz, kz);
  if (dkz < 0) {
    const t = kx;
    kx = ky;
    ky = t;
  }
  sx = comp(dx, dy, dz, kx) / dkz;
  sy = comp(dx, dy, dz, ky) / dkz;
  sz = 1.0 / dkz;
  okx = comp(ox, oy, oz, kx);
  oky = comp(ox, oy, oz, ky);
  okz = comp(ox, oy, oz, kz);
  return true;
}

/** Mirrors farLimit: best + |best| 2 gamma(3), capped at the largest finite double. */
@inline function farLimit(best: f64): f64 {
  const lim = best + Math.abs(best) * TWO_GAMMA3;
  return lim < MAX_F64 ? lim : MAX_F64;
}

/** Mirrors isZeroAreaTriangle: the f64 edge cross product is exactly the zero vector. */
@inline function zeroArea(tri: usize): bool {
  const v0x = <f64>load<f32>(tri), v0y = <f64>load<f32>(tri, 4), v0z = <f64>load<f32>(tri, 8);
  const e1x = <f64>load<f32>(tri, 12) - v0x, e1y = <f64>load<f32>(tri, 16) - v0y, e1z = <f64>load<f32>(tri, 20) - v0z;
  const e2x = <f64>load<f32>(tri, 24) - v0x, e2y = <f64>load<f32>(tri, 28) - v0y, e2z = <f64>load<f32>(tri, 32) - v0z;
  return e1y * e2z - e1z * e2y == 0 && e1z * e2x - e1x * e2z == 0 && e1x * e2y - e1y * e2x == 0;
}

@inline function vk(tri: usize, k: i32): f64 {
  return <f64>load<f32>(tri + (<usize>k << 2));
}

/** Watertight distance (mirrors intersectRayTriangleWatertight), or NaN on a miss. */
@inline function hitWatertight(tri: usize, tMax: f64): f64 {
  const az = vk(tri, kz) - okz;
  const bz = vk(tri + 12, kz) - okz;
  const cz = vk(tri + 24, kz) - okz;
  const ax = vk(tri, kx) - okx - sx * az;
  const ay = vk(tri, ky) - oky - sy * az;
  const bx = vk(tri + 12, kx) - okx - sx * bz;
  const by = vk(tri + 12, ky) - oky - sy * bz;
  const cx = vk(tri + 24, kx) - okx - sx * cz;
  const cy = vk(tri + 24, ky) - oky - sy * cz;
  const U = cx * by - cy * bx;
  const V = ax * cy - ay * cx;
  const W = bx * ay - by * ax;
  if ((U < 0 || V < 0 || W < 0) && (U > 0 || V > 0 || W > 0)) return NaN;
  const det = U + V + W;
  if (det == 0) return NaN;
  const T = sz * (U * az + V * bz + W * cz);
  const t = T / det;
  if (!(t >= rayTMin && t <= tMax)) return NaN;
  if (zeroArea(tri)) return NaN;
  return t;
}

/** Moller-Trumbore distance (mirrors intersectRayTriangleMoller), or NaN on a miss. */
@inline function hitMoller(tri: usize, tMax: f64): f64 {
  const v0x = <f64>load<f32>(tri), v0y = <f64>load<f32>(tri, 4), v0z = <f64>load<f32>(tri, 8);
  const e1x = <f64>load<f32>(tri, 12) - v0x, e1y = <f64>load<f32>(tri, 16) - v0y, e1z = <f64>load<f32>(tri, 20) - v0z;
  const e2x = <f64>load<f32>(tri, 24) - v0x, e2y = <f64>load<f32>(tri, 28) - v0y, e2z = <f64>load<f32>(tri, 32) - v0z;
  const px = dy * e2z - dz * e2y, py = dz * e2x - dx * e2z, pz = dx * e2y - dy * e2x;
  const det = e1x * px + e1y * py + e1z * pz;
  if (det == 0) return NaN;
  const inv = 1.0 / det;
  const tx = ox - v0x, ty = oy - v0y, tz = oz - v0z;
  const u = (tx * px + ty * py + tz * pz) * inv;
  if (!(u >= 0 && u <= 1)) return NaN;
  const qx = ty * e1z - tz * e1y, qy = tz * e1x - tx * e1z, qz = tx * e1y - ty * e1x;
  const w = (dx * qx + dy * qy + dz * qz) * inv;
  if (!(w >= 0 && u + w <= 1)) return NaN;
  const t = (e2x * qx + e2y * qy + e2z * qz) * inv;
  if (!(t >= rayTMin && t <= tMax)) return NaN;
  if (zeroArea(tri)) return NaN;
  return t;
}

/**
 * Slab test of the node box at byte address `box` (mirrors intersectRayAABB, f64 arithmetic on the f32 bounds).
 * `limit` is the far bound already widened by farLimit(). Entry distance, or Infinity on a miss.
 */
@inline function boxEntry(box: usize, limit: f64): f64 {
  let tNear = rayTMin;
  let tFar: f64 = Infinity;
  let t = (<f64>load<f32>(box + nearX) - ox) * idx_;
  if (t > tNear) tNear = t;
  t = (<f64>load<f32>(box + (12 - nearX)) - ox) * idx_;
  if (t < tFar) tFar = t;
  t = (<f64>load<f32>(box + 4 + nearY) - oy) * idy_;
  if (t > tNear) tNear = t;
  t = (<f64>load<f32>(box + (16 - nearY)) - oy) * idy_;
  if (t < tFar) tFar = t;
  t = (<f64>load<f32>(box + 8 + nearZ) - oz) * idz_;
  if (t > tNear) tNear = t;
  t = (<f64>load<f32>(box + (20 - nearZ)) - oz) * idz_;
  if (t < tFar) tFar = t;
  tFar = tFar >= 0 ? tFar * FAR_SCALE : tFar * NEAR_SCALE;
  if (tFar > limit) tFar = limit;
  return tNear <= tFar ? tNear : Infinity;
}

/**
 * Closest hit for rays [0, rayCount) within [tMin, tMax]: outT[r] = distance (f32; Infinity on a miss),
 * outPrim[r] = input triangle index (-1 on a miss). Equal distances go to the lower triangle index.
 * `stack` must hold maxDepth + 1 entries of 16 B (node u32, entry t f64); nodeCount entries always suffice.
 */
export function traceClosest(
  nodes: usize, nodeCount: u32, prims: usize, tri: usize, rays: usize, rayCount: u32,
  outT: usize, outPrim: usize, stack: usize, test: i32, tMin: f64, tMax: f64,
): void {
  for (let r: u32 = 0; r < rayCount; r++) {
    let best: f64 = tMax;
    let bestPrim: i32 = -1;
    if (nodeCount > 0 && setupRay(rays, r, tMin, tMax) && boxEntry(nodes, farLimit(best)) != Infinity) {
      let limit = farLimit(best);
      let sp: usize = 0;
      let node: u32 = 0;
      while (true) {
        const base = nodes + <usize>node * NODE_BYTES;
        const meta = load<u32>(base, W_META_OFF);
        const link = load<u32>(base, W_LINK_OFF);
        const count = meta >>> 2;
        if (count != 0) {
          for (let k: u32 = link, e = link + count; k < e; k++) {
            const tp = tri + <usize>k * 36;
            const t = test == TEST_WATERTIGHT ? hitWatertight(tp, best) : hitMoller(tp, best);
            if (t == t) {
              const prim = load<i32>(prims + (<usize>k << 2));
              if (t < best || bestPrim < 0 || prim < bestPrim) {
                best = t;
                bestPrim = prim;
                limit = farLimit(best);
              }
            }
          }
        } else {
          const left = node + 1;
          const tl = boxEntry(base + NODE_BYTES, limit);
          const tr = boxEntry(nodes + <usize>link * NODE_BYTES, limit);
          if (tl != Infinity) {
            if (tr != Infinity) {
              const e = stack + (sp << 4);
              if (tr < tl) {
                store<u32>(e, left);
                store<f64>(e, tl, 8);
                node = link;
              } else {
                store<u32>(e, link);
                store<f64>(e, tr, 8);
                node = left;
              }
              sp++;
            } else node = left;
            continue;
          } else if (tr != Infinity) {
            node = link;
            continue;
          }
        }
        // Pop the nearest pending subtree whose entry is not beyond the closest hit so far.
        let found = false;
        while (sp > 0) {
          sp--;
          const e = stack + (sp << 4);
          if (load<f64>(e, 8) <= limit) {
            node = load<u32>(e);
            found = true;
            break;
          }
        }
        if (!found) break;
      }
    }
    store<f32>(outT + (<usize>r << 2), bestPrim >= 0 ? <f32>best : Infinity);
    store<i32>(outPrim + (<usize>r << 2), bestPrim);
  }
}

/** Any hit in [tMin, tMax] for each ray: outHit[r] = 1 or 0 (u8). Stops at the first hit found. Stack: u32 entries. */
export function traceAny(
  nodes: usize, nodeCount: u32, tri: usize, rays: usize, rayCount: u32,
  outHit: usize, stack: usize, test: i32, tMin: f64, tMax: f64,
): void {
  const limit = farLimit(tMax);
  for (let r: u32 = 0; r < rayCount; r++) {
    let hit: u8 = 0;
    if (nodeCount > 0 && setupRay(rays, r, tMin, tMax) && boxEntry(nodes, limit) != Infinity) {
      let sp: usize = 0;
      let node: u32 = 0;
      while (true) {
        const base = nodes + <usize>node * NODE_BYTES;
        const meta = load<u32>(base, W_META_OFF);
        const link = load<u32>(base, W_LINK_OFF);
        const count = meta >>> 2;
        if (count != 0) {
          for (let k: u32 = link, e = link + count; k < e; k++) {
            const tp = tri + <usize>k * 36;
            const t = test == TEST_WATERTIGHT ? hitWatertight(tp, tMax) : hitMoller(tp, tMax);
            if (t == t) {
              hit = 1;
              break;
            }
          }
          if (hit) break;
        } else {
          const left = node + 1;
          const inL = boxEntry(base + NODE_BYTES, limit) != Infinity;
          const inR = boxEntry(nodes + <usize>link * NODE_BYTES, limit) != Infinity;
          if (inL) {
            if (inR) {
              store<u32>(stack + (sp << 2), link);
              sp++;
            }
            node = left;
            continue;
          } else if (inR) {
            node = link;
            continue;
          }
        }
        if (sp == 0) break;
        sp--;
        node = load<u32>(stack + (sp << 2));
      }
    }
    store<u8>(outHit + <usize>r, hit);
  }
}
