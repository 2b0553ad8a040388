// Batch ray queries (closest hit, any hit) over a BVH in the shared node format (src/core/format.ts).
// Rays come in as 6 f64 per ray (origin, direction) in linear memory, never rounded to f32 (far from the origin an
// f32 origin loses its low bits: 0.0156 at 1.5e5); hits go out through outT (f64 distance) / outPrim (closest) or
// outHit (any): one call per batch, no per-ray JS call. The exact per-ray queries of the page
// (f64 rays, barycentrics and per-ray counters, heatmaps) are in rays.ts, on the same traversal loops.
//
// Robustness (same rules as the TypeScript core):
// - Box test: slab test in f64 on the f32 bounds, origin padded by 2^-40 of the origin + scene magnitude and
//   the far distance scaled by 1 + 2*gamma(3) (Ize 2013), so rounding never culls a box the ray really enters.
//   Axis-parallel rays get an infinite inverse; a NaN slab distance (0 * inf, origin on the slab plane) is
//   ignored by the comparisons, never a false hit. Both children are tested at once in f64x2 lanes.
// - Triangle test: f64 arithmetic from the f32 vertices, watertight (Woop, Benthin, Wald 2013, JCGT 2(1))
//   by default, Moller-Trumbore (1997) selectable. det == 0 (zero-area or edge-on) never hits.
// - Ties in t go to the lower input triangle index, so the answer does not depend on traversal order
//   and matches the TypeScript core exactly.
//
// Triangle vertices are gathered in leaf order (9 f32 per primitive slot, see gatherTriangles) so a leaf
// reads one contiguous run of memory instead of chasing indices; the default traversal (traverseAux) reads
// both children's boxes from one 64-byte entry per inner node (aux.ts).

import { NODE_BYTES, W_LINK_OFF, W_META_OFF } from './layout';
import { AUX_BYTES, WIDE_BYTES } from './aux';

// f32 unit roundoff and gamma(3) = 3u / (1 - 3u); the far slab distance is widened by 1 + 2 gamma(3)
// (Ize 2013, "Robust BVH Ray Traversal"), exactly as src/core/query/primitives.ts does.
const U32: f64 = 5.960464477539063e-8;
const GAMMA3: f64 = (3.0 * U32) / (1.0 - 3.0 * U32);
const TWO_GAMMA3: f64 = 2.0 * GAMMA3;
const FAR_SCALE: f64 = 1.0 + TWO_GAMMA3;
const NEAR_SCALE: f64 = 1.0 / FAR_SCALE;
const MAX_F64: f64 = 1.7976931348623157e308;
/** Direction components below 2^-60 of the largest are flushed to a signed zero (mirrors prepareRay). */
const FLUSH: f64 = 8.673617379884035e-19;
/** Box padding relative to the origin and scene magnitude (mirrors prepareRay's PAD = 2^-40). */
const PAD: f64 = 9.094947017729282e-13;

export const TEST_WATERTIGHT: i32 = 0;
export const TEST_MOLLER: i32 = 1;

// Per-ray state (mirrors PreparedRay in src/core/query/ray.ts), module-level so the loops allocate nothing.
let ox: f64 = 0,
  oy: f64 = 0,
  oz: f64 = 0;
let dx: f64 = 0,
  dy: f64 = 0,
  dz: f64 = 0;
let idx_: f64 = 0,
  idy_: f64 = 0,
  idz_: f64 = 0;
// Padded origins for the near and far slabs (prepareRay's onX/ofX...).
let onX: f64 = 0,
  onY: f64 = 0,
  onZ: f64 = 0,
  ofX: f64 = 0,
  ofY: f64 = 0,
  ofZ: f64 = 0;
// The same constants splatted for the two-box SIMD slab test: the min plane always pairs with o + pad and the
// max plane with o - pad (onX/ofX above pick them by the sign of the direction).
let idX2: v128 = f64x2.splat(0),
  idY2: v128 = f64x2.splat(0),
  idZ2: v128 = f64x2.splat(0);
let loX2: v128 = f64x2.splat(0),
  loY2: v128 = f64x2.splat(0),
  loZ2: v128 = f64x2.splat(0);
let hiX2: v128 = f64x2.splat(0),
  hiY2: v128 = f64x2.splat(0),
  hiZ2: v128 = f64x2.splat(0);
/** 1: inner nodes test both children with one f64x2 slab test; 0: two scalar tests (kept to measure the gain). */
let simdBoxes: i32 = 1;

export function setSimdBoxes(on: i32): void {
  simdBoxes = on;
}

/** Largest coordinate magnitude of the root box, set per batch (sceneScale() of the TS core). */
let sceneScale: f64 = 0;
// Byte offsets (0 = min, 12 = max) of the near slab per axis.
let nearX: usize = 0,
  nearY: usize = 0,
  nearZ: usize = 0;
let kx: i32 = 0,
  ky: i32 = 1,
  kz: i32 = 2;
let sx: f64 = 0,
  sy: f64 = 0,
  sz: f64 = 0;
let okx: f64 = 0,
  oky: f64 = 0,
  okz: f64 = 0;
let rayTMin: f64 = 0;

/** Copy the 9 vertex floats of each primitive slot k (triangle prims[k]) to tri + 36k (= BVH.leafTriangles). */
export function gatherTriangles(pos: usize, idx: usize, prims: usize, triCount: u32, tri: usize): void {
  for (let k: u32 = 0; k < triCount; k++) {
    const p = load<u32>(prims + ((<usize>k) << 2));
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

function comp(x: f64, y: f64, z: f64, k: i32): f64 {
  return k == 0 ? x : k == 1 ? y : z;
}

/** Bytes per batch ray: origin and direction as 6 f64. */
const RAY_BYTES: usize = 48;

/** Batch rays: loads ray r (6 f64: origin, direction) and prepares it (see prepareRay). */
function setupRay(rays: usize, r: u32, tMin: f64, tMax: f64): bool {
  const p = rays + <usize>r * RAY_BYTES;
  ox = load<f64>(p);
  oy = load<f64>(p, 8);
  oz = load<f64>(p, 16);
  dx = load<f64>(p, 24);
  dy = load<f64>(p, 32);
  dz = load<f64>(p, 40);
  return prepareLoaded(tMin, tMax);
}

/** Prepares the ray given in doubles (the page's rays are f64: no rounding to f32). See prepareRay. */
export function setupRay64(rox: f64, roy: f64, roz: f64, rdx: f64, rdy: f64, rdz: f64, tMin: f64, tMax: f64): bool {
  ox = rox;
  oy = roy;
  oz = roz;
  dx = rdx;
  dy = rdy;
  dz = rdz;
  return prepareLoaded(tMin, tMax);
}

/**
 * Mirrors prepareRay for the ray already in ox..dz: false (a miss) for a non-finite component, a zero direction or
 * tMin > tMax.
 */
function prepareLoaded(tMin: f64, tMax: f64): bool {
  if (ox - ox != 0 || oy - oy != 0 || oz - oz != 0 || dx - dx != 0 || dy - dy != 0 || dz - dz != 0) return false;
  if (dx == 0 && dy == 0 && dz == 0) return false;
  if (!(tMin <= tMax)) return false;
  // Flush components negligible next to the largest one to a signed zero (mirrors prepareRay).
  const m = max<f64>(max<f64>(Math.abs(dx), Math.abs(dy)), Math.abs(dz)) * FLUSH;
  if (Math.abs(dx) < m) dx = copysign<f64>(0, dx);
  if (Math.abs(dy) < m) dy = copysign<f64>(0, dy);
  if (Math.abs(dz) < m) dz = copysign<f64>(0, dz);
  rayTMin = tMin;
  idx_ = 1.0 / dx;
  idy_ = 1.0 / dy;
  idz_ = 1.0 / dz;
  // The watertight shear constants wait for the ray's first leaf (setupWatertight): most rays never reach one.
  wtReady = false;
  if (!deferBoxConstants) boxConstants();
  return true;
}

/**
 * Set by the batch kernels while they walk the four-wide entries, whose f32 test sets up its own constants
 * (wideRay): the f64 slab constants are then computed only for a ray that falls back to the binary walk.
 */
let deferBoxConstants = false;

/** The f64 slab test's per-ray constants (near-plane offsets, padded origins, their f64x2 splats). */
function boxConstants(): void {
  nearX = idx_ < 0 ? 12 : 0;
  nearY = idy_ < 0 ? 12 : 0;
  nearZ = idz_ < 0 ? 12 : 0;
  const pad = (max<f64>(max<f64>(Math.abs(ox), Math.abs(oy)), Math.abs(oz)) + (sceneScale > 0 ? sceneScale : 0)) * PAD;
  onX = idx_ < 0 ? ox - pad : ox + pad;
  ofX = idx_ < 0 ? ox + pad : ox - pad;
  onY = idy_ < 0 ? oy - pad : oy + pad;
  ofY = idy_ < 0 ? oy + pad : oy - pad;
  onZ = idz_ < 0 ? oz - pad : oz + pad;
  ofZ = idz_ < 0 ? oz + pad : oz - pad;
  idX2 = f64x2.splat(idx_);
  idY2 = f64x2.splat(idy_);
  idZ2 = f64x2.splat(idz_);
  loX2 = f64x2.splat(ox + pad);
  loY2 = f64x2.splat(oy + pad);
  loZ2 = f64x2.splat(oz + pad);
  hiX2 = f64x2.splat(ox - pad);
  hiY2 = f64x2.splat(oy - pad);
  hiZ2 = f64x2.splat(oz - pad);
}

/** Whether setupWatertight ran for the current ray. */
let wtReady = false;

/** Shear constants of the watertight test for the current ray (mirrors setupWatertight of the TS core). */
function setupWatertight(): void {
  wtReady = true;
  const ax = Math.abs(dx),
    ay = Math.abs(dy),
    az = Math.abs(dz);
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
}

/** Mirrors farLimit: best + |best| 2 gamma(3), capped at the largest finite double. */
function farLimit(best: f64): f64 {
  const lim = best + Math.abs(best) * TWO_GAMMA3;
  return lim < MAX_F64 ? lim : MAX_F64;
}

/** Mirrors isZeroAreaTriangle: the f64 edge cross product is exactly the zero vector. */
function zeroArea(tri: usize): bool {
  const v0x = <f64>load<f32>(tri),
    v0y = <f64>load<f32>(tri, 4),
    v0z = <f64>load<f32>(tri, 8);
  const e1x = <f64>load<f32>(tri, 12) - v0x,
    e1y = <f64>load<f32>(tri, 16) - v0y,
    e1z = <f64>load<f32>(tri, 20) - v0z;
  const e2x = <f64>load<f32>(tri, 24) - v0x,
    e2y = <f64>load<f32>(tri, 28) - v0y,
    e2z = <f64>load<f32>(tri, 32) - v0z;
  return e1y * e2z - e1z * e2y == 0 && e1z * e2x - e1x * e2z == 0 && e1x * e2y - e1y * e2x == 0;
}

function vk(tri: usize, k: i32): f64 {
  return <f64>load<f32>(tri + ((<usize>k) << 2));
}

// Barycentric numerators and denominator of the last accepted triangle test (watertight: V, W, det; Moller: u, w, 1).
let hitNumU: f64 = 0,
  hitNumV: f64 = 0,
  hitDet: f64 = 1;

/** Watertight distance (mirrors intersectRayTriangleWatertight), or NaN on a miss. */
function hitWatertight(tri: usize, tMax: f64): f64 {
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
  let t = (sz * (U * az + V * bz + W * cz)) / det;
  // Mirrors the TS core: for a tiny direction sz = 1/d[kz] is huge and the product overflows although t is
  // finite, so on that rare path only divide first.
  if (t - t != 0) t = sz * ((U * az + V * bz + W * cz) / det);
  if (!(t >= rayTMin && t <= tMax && t < Infinity)) return NaN;
  if (zeroArea(tri)) return NaN;
  hitNumU = V;
  hitNumV = W;
  hitDet = det;
  return t;
}

/** Moller-Trumbore distance (mirrors intersectRayTriangleMoller), or NaN on a miss. */
function hitMoller(tri: usize, tMax: f64): f64 {
  const v0x = <f64>load<f32>(tri),
    v0y = <f64>load<f32>(tri, 4),
    v0z = <f64>load<f32>(tri, 8);
  const e1x = <f64>load<f32>(tri, 12) - v0x,
    e1y = <f64>load<f32>(tri, 16) - v0y,
    e1z = <f64>load<f32>(tri, 20) - v0z;
  const e2x = <f64>load<f32>(tri, 24) - v0x,
    e2y = <f64>load<f32>(tri, 28) - v0y,
    e2z = <f64>load<f32>(tri, 32) - v0z;
  const px = dy * e2z - dz * e2y,
    py = dz * e2x - dx * e2z,
    pz = dx * e2y - dy * e2x;
  const det = e1x * px + e1y * py + e1z * pz;
  if (det == 0) return NaN;
  const inv = 1.0 / det;
  // Subnormal det: 1 / det overflows, so divide by det instead (mirrors intersectRayTriangleMoller).
  const huge = !(Math.abs(inv) < Infinity);
  const tx = ox - v0x,
    ty = oy - v0y,
    tz = oz - v0z;
  const uNum = tx * px + ty * py + tz * pz;
  const u = huge ? uNum / det : uNum * inv;
  if (!(u >= 0 && u <= 1)) return NaN;
  const qx = ty * e1z - tz * e1y,
    qy = tz * e1x - tx * e1z,
    qz = tx * e1y - ty * e1x;
  const wNum = dx * qx + dy * qy + dz * qz;
  const w = huge ? wNum / det : wNum * inv;
  if (!(w >= 0 && u + w <= 1)) return NaN;
  const tNum = e2x * qx + e2y * qy + e2z * qz;
  const t = huge ? tNum / det : tNum * inv;
  if (!(t >= rayTMin && t <= tMax && t < Infinity)) return NaN;
  if (zeroArea(tri)) return NaN;
  hitNumU = u;
  hitNumV = w;
  hitDet = 1;
  return t;
}

/**
 * Barycentrics of the last traversal's hit (resK, resT), by re-running its triangle test: the same arithmetic on the
 * same inputs gives the same values, so u, v equal what the TS core stores (watertight V/det, W/det; Moller u, w).
 * The traversal loops only keep the numerators of each accepted test (three stores, no division), so the batch
 * kernels, which never ask for barycentrics, pay next to nothing for them.
 */
export function hitBarycentrics(tri: usize, test: i32): void {
  const tp = tri + <usize>resK * 36;
  if (test == TEST_WATERTIGHT && !wtReady) setupWatertight();
  const t = test == TEST_WATERTIGHT ? hitWatertight(tp, resT) : hitMoller(tp, resT);
  if (t == t) {
    resU = hitNumU / hitDet;
    resV = hitNumV / hitDet;
  } else {
    resU = NaN;
    resV = NaN;
  }
}

/** Leaf-order primitive slot of the last traversal's hit, -1 on a miss. */
export function lastHitSlot(): i32 {
  return resK;
}
/** Distance of the last traversal's hit (Infinity on a miss). */
export function lastHitT(): f64 {
  return resT;
}
/** Barycentrics set by hitBarycentrics. */
export function lastHitU(): f64 {
  return resU;
}
export function lastHitV(): f64 {
  return resV;
}

/**
 * Slab test of the node box at byte address `box` (mirrors intersectRayAABB, f64 arithmetic on the f32 bounds).
 * `limit` is the far bound already widened by farLimit(). Entry distance, or Infinity on a miss.
 */
export function boxEntry(box: usize, limit: f64): f64 {
  let tNear = rayTMin;
  let tFar: f64 = Infinity;
  let t = (<f64>load<f32>(box + nearX) - onX) * idx_;
  if (t > tNear) tNear = t;
  t = (<f64>load<f32>(box + (12 - nearX)) - ofX) * idx_;
  if (t < tFar) tFar = t;
  t = (<f64>load<f32>(box + 4 + nearY) - onY) * idy_;
  if (t > tNear) tNear = t;
  t = (<f64>load<f32>(box + (16 - nearY)) - ofY) * idy_;
  if (t < tFar) tFar = t;
  t = (<f64>load<f32>(box + 8 + nearZ) - onZ) * idz_;
  if (t > tNear) tNear = t;
  t = (<f64>load<f32>(box + (20 - nearZ)) - ofZ) * idz_;
  if (t < tFar) tFar = t;
  tFar = tFar >= 0 ? tFar * FAR_SCALE : tFar * NEAR_SCALE;
  if (tFar > limit) tFar = limit;
  return tNear <= tFar ? tNear : Infinity;
}

// Traversal counters of the *Counted entry points (same definitions as the TS core's TraversalCounters:
// box tests, triangle tests, nodes visited). f64 so long batches never overflow.
let cBox: f64 = 0,
  cTri: f64 = 0,
  cNodes: f64 = 0;

/** Reads (0 = box tests, 1 = triangle tests, 2 = nodes visited) and, for i = 3, resets the counters. */
export function counter(i: i32): f64 {
  if (i == 0) return cBox;
  if (i == 1) return cTri;
  if (i == 2) return cNodes;
  cBox = 0;
  cTri = 0;
  cNodes = 0;
  return 0;
}

// Result of the last traverse(): leaf-order primitive slot (-1 on a miss) and distance; barycentrics once
// hitBarycentrics ran.
let resK: i32 = -1;
let resT: f64 = Infinity;
let resU: f64 = 0,
  resV: f64 = 0;

/** Sets the scene magnitude for the box padding (sceneScale() of the TS core) before single rays (rays.ts). */
export function setSceneScale(scale: f64): void {
  sceneScale = scale;
}

/**
 * One prepared ray (setupRay64) through the tree, counting: the counters are reset first, so afterwards counter(0..2)
 * are this ray's own box tests, triangle tests and visited nodes, counted exactly as the TS core counts them.
 */
export function traverseOneCounted(
  nodes: usize,
  nodeCount: u32,
  prims: usize,
  tri: usize,
  stack: usize,
  test: i32,
  tMax: f64,
  anyHit: bool,
): void {
  cBox = 0;
  cTri = 0;
  cNodes = 0;
  if (auxBase != 0) traverseAux(nodes, nodeCount, prims, tri, stack, test, tMax, anyHit, true);
  else traverse(nodes, nodeCount, prims, tri, stack, test, tMax, anyHit, true);
}

/**
 * Mirrors traverse() of src/core/query/traverse.ts step for step (nearer child first by entry distance, the far
 * child pushed with its entry distance, pops skip entries beyond the closest hit so far), so hits AND counters
 * match the TS core. Ties at equal t go to the lower input triangle index. `anyHit` stops at the first hit.
 * The constant flags are inlined away, giving four specialised loops.
 */
function traverse(
  nodes: usize,
  nodeCount: u32,
  prims: usize,
  tri: usize,
  stack: usize,
  test: i32,
  tMax: f64,
  anyHit: bool,
  counting: bool,
): void {
  let best = tMax;
  let bestPrim: i32 = 0x7fffffff;
  let bestK: i32 = -1;
  let limit = farLimit(best);
  let nBox: f64 = 1,
    nTri: f64 = 0,
    nNodes: f64 = 0;
  resK = -1;
  resT = Infinity;
  if (nodeCount == 0 || boxEntry(nodes, limit) == Infinity) {
    if (counting && nodeCount != 0) cBox += 1;
    return;
  }
  let node: u32 = 0;
  let sp: usize = 0;
  while (true) {
    if (counting) nNodes += 1;
    const base = nodes + <usize>node * NODE_BYTES;
    const meta = load<u32>(base, W_META_OFF);
    const link = load<u32>(base, W_LINK_OFF);
    if (meta >= 4) {
      const end = link + (meta >>> 2);
      if (test == TEST_WATERTIGHT && !wtReady) setupWatertight();
      let stop = false;
      for (let k: u32 = link; k < end; k++) {
        if (counting) nTri += 1;
        const tp = tri + <usize>k * 36;
        const t = test == TEST_WATERTIGHT ? hitWatertight(tp, best) : hitMoller(tp, best);
        if (t == t) {
          const prim = load<i32>(prims + ((<usize>k) << 2));
          if (t < best || prim < bestPrim) {
            best = t;
            bestPrim = prim;
            bestK = <i32>k;
            limit = farLimit(best);
            if (anyHit) {
              stop = true;
              break;
            }
          }
        }
      }
      if (anyHit && stop) break;
    } else {
      const left = node + 1;
      let tl: f64, tr: f64;
      if (simdBoxes) {
        boxEntry2(base + NODE_BYTES, nodes + <usize>link * NODE_BYTES, limit);
        tl = entryL;
        tr = entryR;
      } else {
        tl = boxEntry(base + NODE_BYTES, limit);
        tr = boxEntry(nodes + <usize>link * NODE_BYTES, limit);
      }
      if (counting) nBox += 2;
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
  if (counting) {
    cBox += nBox;
    cTri += nTri;
    cNodes += nNodes;
  }
  if (bestK >= 0) {
    resK = bestK;
    resT = best;
  }
}

/** Entries of aux.ts for the current batch (0: traverse the nodes directly). */
let auxBase: usize = 0;

/** Where traverseAux's early child loads end up (kept so the optimizer does not drop them). */
let touchSink: u32 = 0;
export function touchSinkValue(): u32 {
  return touchSink;
}

export function setAux(ptr: usize): void {
  auxBase = ptr;
}

/**
 * traverse() over the aux.ts entries: the same visits in the same order (a visit is an inner entry or a leaf given
 * by (first, count)), the same f64x2 slab test on the same f32 bounds, so hits and counters are identical.
 */
/**
 * traverseAux for one ray: dispatches to the copy of walkAux compiled for these flags, so the loop carries no
 * counter updates or test selection it does not need (measured 0.96-0.98x the time of one walk with runtime flags).
 */
function traverseAux(
  nodes: usize,
  nodeCount: u32,
  prims: usize,
  tri: usize,
  stack: usize,
  test: i32,
  tMax: f64,
  anyHit: bool,
  counting: bool,
): void {
  if (rayTMin >= 0) walkAuxFor<bool>(nodes, nodeCount, prims, tri, stack, test, tMax, anyHit, counting);
  else walkAuxFor<i32>(nodes, nodeCount, prims, tri, stack, test, tMax, anyHit, counting);
}

function walkAuxFor<POSMIN>(
  nodes: usize,
  nodeCount: u32,
  prims: usize,
  tri: usize,
  stack: usize,
  test: i32,
  tMax: f64,
  anyHit: bool,
  counting: bool,
): void {
  const wt = test == TEST_WATERTIGHT;
  if (counting) {
    if (anyHit) {
      if (wt) walkAux<bool, bool, i32, POSMIN>(nodes, nodeCount, prims, tri, stack, tMax);
      else walkAux<bool, bool, bool, POSMIN>(nodes, nodeCount, prims, tri, stack, tMax);
    } else if (wt) walkAux<i32, bool, i32, POSMIN>(nodes, nodeCount, prims, tri, stack, tMax);
    else walkAux<i32, bool, bool, POSMIN>(nodes, nodeCount, prims, tri, stack, tMax);
  } else if (anyHit) {
    if (wt) walkAux<bool, i32, i32, POSMIN>(nodes, nodeCount, prims, tri, stack, tMax);
    else walkAux<bool, i32, bool, POSMIN>(nodes, nodeCount, prims, tri, stack, tMax);
  } else if (wt) walkAux<i32, i32, i32, POSMIN>(nodes, nodeCount, prims, tri, stack, tMax);
  else walkAux<i32, i32, bool, POSMIN>(nodes, nodeCount, prims, tri, stack, tMax);
}

/**
 * The body of traverseAux, compiled once per combination of its type flags (bool = on, i32 = off; isBoolean<T>() is
 * a compile-time constant, so each copy keeps only its own branches): ANY = stop at the first hit, COUNT = add to
 * the counters, MOLLER = Moller-Trumbore instead of the watertight test, POSMIN = the ray's tMin is >= 0.
 */
function walkAux<ANY, COUNT, MOLLER, POSMIN>(
  nodes: usize,
  nodeCount: u32,
  prims: usize,
  tri: usize,
  stack: usize,
  tMax: f64,
): void {
  const anyHit = isBoolean<ANY>();
  const counting = isBoolean<COUNT>();
  const test = isBoolean<MOLLER>() ? TEST_MOLLER : TEST_WATERTIGHT;
  const posMin = isBoolean<POSMIN>();
  let best = tMax;
  let bestPrim: i32 = 0x7fffffff;
  let bestK: i32 = -1;
  let limit = farLimit(best);
  let nBox: f64 = 1,
    nTri: f64 = 0,
    nNodes: f64 = 0;
  resK = -1;
  resT = Infinity;
  if (nodeCount == 0 || boxEntry(nodes, limit) == Infinity) {
    if (counting && nodeCount != 0) cBox += 1;
    return;
  }
  const aux = auxBase;
  // The per-ray slab constants as locals: V8 keeps them in registers through the loop (globals are reloaded).
  const idX = idX2,
    idY = idY2,
    idZ = idZ2;
  const loX = loX2,
    loY = loY2,
    loZ = loZ2;
  const hiX = hiX2,
    hiY = hiY2,
    hiZ = hiZ2;
  const tMin2 = f64x2.splat(rayTMin);
  const inf2 = f64x2.splat(Infinity);
  const zero2 = f64x2.splat(0);
  const farScale2 = f64x2.splat(FAR_SCALE);
  const nearScale2 = f64x2.splat(NEAR_SCALE);
  let limit2 = f64x2.splat(limit);
  // Near/far plane per axis chosen by the sign of the inverse direction, as boxEntry does (all ones when < 0;
  // 1 / -0 = -inf counts as negative). Picking instead of f64x2.min/max keeps boxEntry's NaN rule exactly: a NaN
  // distance (0 * inf) is dropped by the pmax/pmin that follow, and V8's f64x2.min/max are long sequences.
  const negX = f64x2.lt(idX, zero2),
    negY = f64x2.lt(idY, zero2),
    negZ = f64x2.lt(idZ, zero2);
  let meta = load<u32>(nodes, W_META_OFF);
  let ref: u32 = meta >>> 2 != 0 ? load<u32>(nodes, W_LINK_OFF) : 0;
  let sp: usize = 0;
  let touched: u32 = 0;
  while (true) {
    if (counting) nNodes += 1;
    if (meta >= 4) {
      const end = ref + (meta >>> 2);
      if (test == TEST_WATERTIGHT && !wtReady) setupWatertight();
      let stop = false;
      for (let k: u32 = ref; k < end; k++) {
        if (counting) nTri += 1;
        const tp = tri + <usize>k * 36;
        const t = test == TEST_WATERTIGHT ? hitWatertight(tp, best) : hitMoller(tp, best);
        if (t == t) {
          const prim = load<i32>(prims + ((<usize>k) << 2));
          if (t < best || prim < bestPrim) {
            best = t;
            bestPrim = prim;
            bestK = <i32>k;
            limit = farLimit(best);
            limit2 = f64x2.splat(limit);
            if (anyHit) {
              stop = true;
              break;
            }
          }
        }
      }
      if (anyHit && stop) break;
    } else {
      const e = aux + <usize>ref * AUX_BYTES;
      // Touch both children's data now (their entry, or a leaf's first triangle): the loads do not depend on the
      // box test below, so their cache misses overlap with it instead of following it.
      const lRef = load<u32>(e, 48),
        lMeta = load<u32>(e, 52),
        rRef = load<u32>(e, 56),
        rMeta = load<u32>(e, 60);
      const la = lMeta >= 4 ? tri + <usize>lRef * 36 : aux + <usize>lRef * AUX_BYTES;
      const ra = rMeta >= 4 ? tri + <usize>rRef * 36 : aux + <usize>rRef * AUX_BYTES;
      touched ^= load<u32>(la) ^ load<u32>(ra);
      const mnXY = v128.load(e);
      const mnZmxX = v128.load(e, 16);
      const mxYZ = v128.load(e, 32);
      let tA = f64x2.mul(f64x2.sub(f64x2.promote_low_f32x4(mnXY), loX), idX);
      let tB = f64x2.mul(f64x2.sub(f64x2.promote_low_f32x4(v128.shuffle<f32>(mnZmxX, mnZmxX, 2, 3, 2, 3)), hiX), idX);
      let tn = f64x2.pmax(tMin2, v128.bitselect(tB, tA, negX));
      let tf = f64x2.pmin(inf2, v128.bitselect(tA, tB, negX));
      tA = f64x2.mul(f64x2.sub(f64x2.promote_low_f32x4(v128.shuffle<f32>(mnXY, mnXY, 2, 3, 2, 3)), loY), idY);
      tB = f64x2.mul(f64x2.sub(f64x2.promote_low_f32x4(mxYZ), hiY), idY);
      tn = f64x2.pmax(tn, v128.bitselect(tB, tA, negY));
      tf = f64x2.pmin(tf, v128.bitselect(tA, tB, negY));
      tA = f64x2.mul(f64x2.sub(f64x2.promote_low_f32x4(mnZmxX), loZ), idZ);
      tB = f64x2.mul(f64x2.sub(f64x2.promote_low_f32x4(v128.shuffle<f32>(mxYZ, mxYZ, 2, 3, 2, 3)), hiZ), idZ);
      tn = f64x2.pmax(tn, v128.bitselect(tB, tA, negZ));
      tf = f64x2.pmin(tf, v128.bitselect(tA, tB, negZ));
      // With tMin >= 0 a negative far distance is a miss whichever way it is scaled (tn >= 0 > tf * NEAR_SCALE), so
      // the FAR_SCALE product alone decides the same.
      if (posMin) tf = f64x2.mul(tf, farScale2);
      else tf = v128.bitselect(f64x2.mul(tf, farScale2), f64x2.mul(tf, nearScale2), f64x2.ge(tf, zero2));
      tf = f64x2.pmin(tf, limit2);
      const hit = v128.bitselect(tn, inf2, f64x2.le(tn, tf));
      const tl = f64x2.extract_lane(hit, 0);
      const tr = f64x2.extract_lane(hit, 1);
      if (counting) nBox += 2;
      if (tl != Infinity) {
        if (tr != Infinity) {
          const s = stack + (sp << 4);
          let farRef: u32, farMeta: u32;
          if (tr < tl) {
            farRef = load<u32>(e, 48);
            farMeta = load<u32>(e, 52);
            store<f64>(s, tl, 8);
            ref = load<u32>(e, 56);
            meta = load<u32>(e, 60);
          } else {
            farRef = load<u32>(e, 56);
            farMeta = load<u32>(e, 60);
            store<f64>(s, tr, 8);
            ref = load<u32>(e, 48);
            meta = load<u32>(e, 52);
          }
          store<u32>(s, farRef);
          store<u32>(s, farMeta, 4);
          sp++;
        } else {
          ref = load<u32>(e, 48);
          meta = load<u32>(e, 52);
        }
        continue;
      } else if (tr != Infinity) {
        ref = load<u32>(e, 56);
        meta = load<u32>(e, 60);
        continue;
      }
    }
    let found = false;
    while (sp > 0) {
      sp--;
      const s = stack + (sp << 4);
      if (load<f64>(s, 8) <= limit) {
        ref = load<u32>(s);
        meta = load<u32>(s, 4);
        found = true;
        break;
      }
    }
    if (!found) break;
  }
  touchSink ^= touched;
  if (counting) {
    cBox += nBox;
    cTri += nTri;
    cNodes += nNodes;
  }
  if (bestK >= 0) {
    resK = bestK;
    resT = best;
  }
}

/** Four-wide entries of aux.ts for the current batch (0: the batch kernels walk the binary entries). */
let wideBase: usize = 0;

export function setWide(ptr: usize): void {
  wideBase = ptr;
}

// ---- Four-wide batch walk (uncounted batches; entries of aux.ts) ----
//
// A ray's walk state lives in a slot of linear memory, so the walk of one ray at a time (walkWide, slot soloSlot)
// and the walk with several rays in flight (interleavedBatch, one slot per ray) share their steps: pushEntered (the
// children entered, nearest on top) and leafTests. The slab test of a visit is written out in both walks: as a
// function call it cost 1.10x the time on camera rays (binaryen does not inline it, and prettier cannot parse
// AssemblyScript's @inline on a function).
//
// Slot layout (SLOT_BYTES): +0..+143 the nine f32x4 constants of wideRay (inverse direction, near-plane origin,
// far-plane origin per axis), +144 near-plane offsets (3 u32), +156 tMin (f32), +160 best t (f64), +168 limit (f64),
// +176 limit (f32), +180 best prim, +184 best slot, +188 ref, +192 meta, +196 stack pointer, +200 ray index (-1:
// idle), +204 watertight constants ready, +208 ox, oy, oz, dx, dy, dz, tMin (f64), +264 sx, sy, sz, okx, oky, okz
// (f64), +312 kx, ky, kz (i32). walkWide uses +0..+187 only.
const SLOT_BYTES: usize = 336;
const soloSlot = memory.data(<i32>SLOT_BYTES, 16);

/** Padding of the f32 test, relative to the origin + scene magnitude: 2^-20 (the f64 test pads by 2^-40). */
const WIDE_PAD: f64 = 9.5367431640625e-7;
const P100: f64 = 1.2676506002282294e30;
const M100: f64 = 7.888609052210118e-31;
const F32_MAX: f32 = 3.4028234663852886e38;

/**
 * f32 at or above x (rounded to nearest, then widened by 2^-22 of itself), capped at the largest finite f32 so an
 * entry distance of +inf (a miss) never passes, as the f64 test caps its limit at the largest double.
 */
function f32Up(x: f64): f32 {
  const v = <f32>x;
  const r = v + Mathf.abs(v) * 2.384185791015625e-7;
  return r < F32_MAX ? r : F32_MAX;
}

/**
 * Writes the f32 slab test's constants for the current ray into slot sl, or returns false when its magnitudes leave
 * the range where that test is provably looser than the f64 one (the ray then takes the binary f64 walk).
 *
 * Why the f32 test enters every box the f64 test enters, so the same triangles meet the same f64 triangle test and
 * the answer is unchanged: with S = |origin|max + scene magnitude, taken from the f64 ray as given (its origin is
 * never rounded to f32 before this point), every distance along an axis is at most ~S |inv|; the f32 rounding of
 * the padded origin (at most 2^-24 S: relative to the origin's magnitude, whatever its low bits), of the
 * subtraction and of the product (and of the inverse) moves a slab distance by at most ~4 * 2^-24 * S * |inv|,
 * while the padding of 2^-20 S = 16 * 2^-24 S moves it outward by 2^-20 S |inv| (the f64 test's own padding and
 * error are below 2^-39 S |inv|). Only the box test is f32: each triangle test and each reported t uses the f64
 * origin and direction (ox..dz), so a ray far from the scene's origin loses nothing there. So near distances come out lower and far distances higher
 * than the f64 test's, with a margin of about 2^-21 relative that also covers rounding the far scale, tMin (rounded
 * down) and the limit (rounded up). The margin argument needs the values to stay normal f32: S in [2^-100, 2^100]
 * and S |inv| in [2^-100, 2^100] on every axis with a finite inverse (an infinite one, a zero direction component,
 * gives +-inf or NaN exactly as in the f64 test, where a NaN leaves the axis unconstrained and padding only widens
 * the slab).
 */
function wideRay(sl: usize): bool {
  const S = max<f64>(max<f64>(Math.abs(ox), Math.abs(oy)), Math.abs(oz)) + (sceneScale > 0 ? sceneScale : 0);
  const ax = Math.abs(idx_) * S,
    ay = Math.abs(idy_) * S,
    az = Math.abs(idz_) * S;
  if (ax != Infinity && !(ax >= M100 && ax <= P100)) return false;
  if (ay != Infinity && !(ay >= M100 && ay <= P100)) return false;
  if (az != Infinity && !(az >= M100 && az <= P100)) return false;
  // S itself normal and well above the subnormal range, so the f32 roundings stay relative (errors ~2^-24 S).
  if (!(S >= M100 && S <= P100)) return false;
  const pad = S * WIDE_PAD;
  v128.store(sl, f32x4.splat(<f32>idx_));
  v128.store(sl, f32x4.splat(<f32>idy_), 16);
  v128.store(sl, f32x4.splat(<f32>idz_), 32);
  const nx = idx_ < 0,
    ny = idy_ < 0,
    nz = idz_ < 0;
  // Positive direction: the near plane is the min plane, paired with o + pad; negative: the max plane with o - pad.
  v128.store(sl, f32x4.splat(<f32>(nx ? ox - pad : ox + pad)), 48);
  v128.store(sl, f32x4.splat(<f32>(ny ? oy - pad : oy + pad)), 64);
  v128.store(sl, f32x4.splat(<f32>(nz ? oz - pad : oz + pad)), 80);
  v128.store(sl, f32x4.splat(<f32>(nx ? ox + pad : ox - pad)), 96);
  v128.store(sl, f32x4.splat(<f32>(ny ? oy + pad : oy - pad)), 112);
  v128.store(sl, f32x4.splat(<f32>(nz ? oz + pad : oz - pad)), 128);
  store<u32>(sl, nx ? 48 : 0, 144);
  store<u32>(sl, ny ? 64 : 16, 148);
  store<u32>(sl, nz ? 80 : 32, 152);
  const tm = <f32>rayTMin;
  store<f32>(sl, tm - Mathf.abs(tm) * 2.384185791015625e-7, 156);
  return true;
}

/** No hit yet for the ray of slot sl: best t = tMax, its limit in f64 and f32, no triangle. */
function initBest(sl: usize, tMax: f64): void {
  const limit = farLimit(tMax);
  store<f64>(sl, tMax, 160);
  store<f64>(sl, limit, 168);
  store<f32>(sl, f32Up(limit), 176);
  store<i32>(sl, 0x7fffffff, 180);
  store<i32>(sl, -1, 184);
}

/**
 * Entry distances of the four children of the wide node just tested (pushEntered reads them by lane). The test, in
 * f32x4 (see wideRay): per axis the near plane's distance (min row for a positive direction) raises tn and the far
 * plane's lowers tf; pmax/pmin keep their first operand when the other is NaN (0 * inf on a plane through the
 * origin), so the axis then leaves the interval unchanged, as in the f64 test. With tMin >= 0 (POSMIN) a negative
 * far distance is a miss however it is scaled (one multiply, no select).
 */
const wideDist = memory.data(16, 16);

/**
 * Pushes the children of wide entry e in `mask` (two or more) on the stack at st with their entry distances, the
 * run kept in decreasing distance so the nearest is on top. Returns the new stack pointer.
 */
function pushEntered(st: usize, sp: usize, e: usize, mask: i32): usize {
  const b0 = st + (sp << 4);
  let m = mask;
  while (m != 0) {
    const j = <usize>ctz(m);
    m &= m - 1;
    const d = <f64>load<f32>(wideDist + (j << 2));
    const rm = (<u64>load<u32>(e + (j << 2), 96)) | ((<u64>load<u32>(e + (j << 2), 112)) << 32);
    let q = st + (sp << 4);
    while (q > b0 && load<f64>(q - 16, 8) < d) {
      v128.store(q, v128.load(q - 16));
      q -= 16;
    }
    store<u64>(q, rm);
    store<f64>(q, d, 8);
    sp++;
  }
  return sp;
}

/**
 * The triangle tests of leaf (ref, meta) for the ray of slot sl (the triangle tests' per-ray globals must be that
 * ray's), with the tie rule of every walk: a hit replaces the best one when nearer, or as near with a lower input
 * index. Updates the slot's best t, prim, slot and limits; returns true when an any-hit query has its answer.
 */
function leafTests<ANY, MOLLER>(sl: usize, ref: u32, meta: u32, prims: usize, tri: usize): bool {
  let best = load<f64>(sl, 160);
  let bestPrim = load<i32>(sl, 180);
  let bestK = load<i32>(sl, 184);
  const end = ref + (meta >>> 2);
  let improved = false;
  let stop = false;
  for (let k: u32 = ref; k < end; k++) {
    const tp = tri + <usize>k * 36;
    const t = isBoolean<MOLLER>() ? hitMoller(tp, best) : hitWatertight(tp, best);
    if (t == t) {
      const prim = load<i32>(prims + ((<usize>k) << 2));
      if (t < best || prim < bestPrim) {
        best = t;
        bestPrim = prim;
        bestK = <i32>k;
        improved = true;
        if (isBoolean<ANY>()) {
          stop = true;
          break;
        }
      }
    }
  }
  if (improved) {
    const limit = farLimit(best);
    store<f64>(sl, best, 160);
    store<f64>(sl, limit, 168);
    store<f32>(sl, f32Up(limit), 176);
    store<i32>(sl, bestPrim, 180);
    store<i32>(sl, bestK, 184);
  }
  return stop;
}

/**
 * The uncounted batch walk of one ray: the four-wide walk when wideRay accepts the ray, else the binary f64 walk.
 * Dispatches on the flags as traverseAux does.
 */
function traverseWide(
  nodes: usize,
  nodeCount: u32,
  prims: usize,
  tri: usize,
  stack: usize,
  test: i32,
  tMax: f64,
  anyHit: bool,
): void {
  const sl = soloSlot;
  if (!wideRay(sl)) {
    boxConstants();
    traverseAux(nodes, nodeCount, prims, tri, stack, test, tMax, anyHit, false);
    return;
  }
  initBest(sl, tMax);
  const wt = test == TEST_WATERTIGHT;
  if (rayTMin >= 0) {
    if (anyHit) {
      if (wt) walkWide<bool, i32, bool>(prims, tri, stack, sl);
      else walkWide<bool, bool, bool>(prims, tri, stack, sl);
    } else if (wt) walkWide<i32, i32, bool>(prims, tri, stack, sl);
    else walkWide<i32, bool, bool>(prims, tri, stack, sl);
  } else if (anyHit) {
    if (wt) walkWide<bool, i32, i32>(prims, tri, stack, sl);
    else walkWide<bool, bool, i32>(prims, tri, stack, sl);
  } else if (wt) walkWide<i32, i32, i32>(prims, tri, stack, sl);
  else walkWide<i32, bool, i32>(prims, tri, stack, sl);
}

/**
 * Closest or any hit of one ray over the four-wide entries (aux.ts), its state in slot sl: one child entered is
 * visited next; more are pushed, nearest on top, and the nearest is visited next. The root is wide entry 0 (a tree
 * whose root is a leaf has no wide entries and takes the binary walk). Ties in t go to the lower triangle index,
 * so the visiting order does not change the answer.
 */
function walkWide<ANY, MOLLER, POSMIN>(prims: usize, tri: usize, stack: usize, sl: usize): void {
  resK = -1;
  resT = Infinity;
  const wide = wideBase;
  let ref: u32 = 0;
  let meta: u32 = 0;
  let sp: usize = 0;
  let touched: u32 = 0;
  // The slot's constants as locals, and the slab test written out here rather than called: measured
  // 1.10x the time on camera rays with the call.
  const nX = <usize>load<u32>(sl, 144),
    nY = <usize>load<u32>(sl, 148),
    nZ = <usize>load<u32>(sl, 152);
  const fX = 48 - nX,
    fY = 80 - nY,
    fZ = 112 - nZ;
  const idX = v128.load(sl),
    idY = v128.load(sl, 16),
    idZ = v128.load(sl, 32);
  const noX = v128.load(sl, 48),
    noY = v128.load(sl, 64),
    noZ = v128.load(sl, 80);
  const foX = v128.load(sl, 96),
    foY = v128.load(sl, 112),
    foZ = v128.load(sl, 128);
  const tMin4 = f32x4.splat(load<f32>(sl, 156));
  const inf4 = f32x4.splat(Infinity);
  const farScale4 = f32x4.splat(<f32>FAR_SCALE);
  const nearScale4 = f32x4.splat(<f32>NEAR_SCALE);
  const zero4 = f32x4.splat(0);
  let limit4 = f32x4.splat(load<f32>(sl, 176));
  while (true) {
    if (meta >= 4) {
      if (!isBoolean<MOLLER>() && !wtReady) setupWatertight();
      if (leafTests<ANY, MOLLER>(sl, ref, meta, prims, tri)) break;
      limit4 = f32x4.splat(load<f32>(sl, 176));
    } else {
      const e = wide + <usize>ref * WIDE_BYTES;
      // Touch the four children's data now (their entry, or a leaf's first triangle; an unused slot reads entry 0):
      // these loads do not wait for the slab test, so the miss of the child visited next overlaps with it.
      const m0 = load<u32>(e, 112),
        m1 = load<u32>(e, 116),
        m2 = load<u32>(e, 120),
        m3 = load<u32>(e, 124);
      const r0 = load<u32>(e, 96),
        r1 = load<u32>(e, 100),
        r2 = load<u32>(e, 104),
        r3 = load<u32>(e, 108);
      touched ^=
        load<u32>(m0 >= 4 ? tri + <usize>r0 * 36 : wide + <usize>r0 * WIDE_BYTES) ^
        load<u32>(m1 >= 4 ? tri + <usize>r1 * 36 : wide + <usize>r1 * WIDE_BYTES) ^
        load<u32>(m2 >= 4 ? tri + <usize>r2 * 36 : wide + <usize>r2 * WIDE_BYTES) ^
        load<u32>(m3 >= 4 ? tri + <usize>r3 * 36 : wide + <usize>r3 * WIDE_BYTES);
      let tn = f32x4.pmax(tMin4, f32x4.mul(f32x4.sub(v128.load(e + nX), noX), idX));
      let tf = f32x4.pmin(inf4, f32x4.mul(f32x4.sub(v128.load(e + fX), foX), idX));
      tn = f32x4.pmax(tn, f32x4.mul(f32x4.sub(v128.load(e + nY), noY), idY));
      tf = f32x4.pmin(tf, f32x4.mul(f32x4.sub(v128.load(e + fY), foY), idY));
      tn = f32x4.pmax(tn, f32x4.mul(f32x4.sub(v128.load(e + nZ), noZ), idZ));
      tf = f32x4.pmin(tf, f32x4.mul(f32x4.sub(v128.load(e + fZ), foZ), idZ));
      if (isBoolean<POSMIN>()) tf = f32x4.mul(tf, farScale4);
      else tf = v128.bitselect(f32x4.mul(tf, farScale4), f32x4.mul(tf, nearScale4), f32x4.ge(tf, zero4));
      tf = f32x4.pmin(tf, limit4);
      v128.store(wideDist, tn);
      const mask = i32x4.bitmask(f32x4.le(tn, tf));
      if (mask != 0) {
        if ((mask & (mask - 1)) == 0) {
          // One child entered (the common case): go straight to it.
          const lane = (<usize>ctz(mask)) << 2;
          ref = load<u32>(e + lane, 96);
          meta = load<u32>(e + lane, 112);
          continue;
        }
        sp = pushEntered(stack, sp, e, mask) - 1;
        const top = stack + (sp << 4);
        ref = load<u32>(top);
        meta = load<u32>(top, 4);
        continue;
      }
    }
    const limit = load<f64>(sl, 168);
    let found = false;
    while (sp > 0) {
      sp--;
      const s = stack + (sp << 4);
      if (load<f64>(s, 8) <= limit) {
        ref = load<u32>(s);
        meta = load<u32>(s, 4);
        found = true;
        break;
      }
    }
    if (!found) break;
  }
  touchSink ^= touched;
  const bestK = load<i32>(sl, 184);
  if (bestK >= 0) {
    resK = bestK;
    resT = load<f64>(sl, 160);
  }
}

function closestBatch(
  nodes: usize,
  nodeCount: u32,
  prims: usize,
  tri: usize,
  rays: usize,
  rayCount: u32,
  outT: usize,
  outPrim: usize,
  stack: usize,
  test: i32,
  tMin: f64,
  tMax: f64,
  counting: bool,
): void {
  deferBoxConstants = !counting && wideBase != 0;
  for (let r: u32 = 0; r < rayCount; r++) {
    let t: f64 = Infinity;
    let prim: i32 = -1;
    if (setupRay(rays, r, tMin, tMax)) {
      if (!counting && wideBase != 0) traverseWide(nodes, nodeCount, prims, tri, stack, test, tMax, false);
      else if (auxBase != 0) traverseAux(nodes, nodeCount, prims, tri, stack, test, tMax, false, counting);
      else traverse(nodes, nodeCount, prims, tri, stack, test, tMax, false, counting);
      if (resK >= 0) {
        t = resT;
        prim = load<i32>(prims + ((<usize>resK) << 2));
      }
    }
    store<f64>(outT + ((<usize>r) << 3), t);
    store<i32>(outPrim + ((<usize>r) << 2), prim);
  }
  deferBoxConstants = false;
}

function anyBatch(
  nodes: usize,
  nodeCount: u32,
  prims: usize,
  tri: usize,
  rays: usize,
  rayCount: u32,
  outHit: usize,
  stack: usize,
  test: i32,
  tMin: f64,
  tMax: f64,
  counting: bool,
): void {
  deferBoxConstants = !counting && wideBase != 0;
  for (let r: u32 = 0; r < rayCount; r++) {
    let hit: u8 = 0;
    if (setupRay(rays, r, tMin, tMax)) {
      if (!counting && wideBase != 0) traverseWide(nodes, nodeCount, prims, tri, stack, test, tMax, true);
      else if (auxBase != 0) traverseAux(nodes, nodeCount, prims, tri, stack, test, tMax, true, counting);
      else traverse(nodes, nodeCount, prims, tri, stack, test, tMax, true, counting);
      if (resK >= 0) hit = 1;
    }
    store<u8>(outHit + <usize>r, hit);
  }
  deferBoxConstants = false;
}

// Entry distances of the last boxEntry2 call (left, right child).
let entryL: f64 = Infinity;
let entryR: f64 = Infinity;

/** [f32 at a, f32 at b] as f64x2. */
function pair(a: usize, b: usize): v128 {
  return f64x2.promote_low_f32x4(v128.load32_lane(b, v128.load32_zero(a), 1));
}

/**
 * Both children's slab tests in one pass, lane 0 = box at a, lane 1 = box at b; results in entryL/entryR. Same values
 * as two boxEntry calls: per axis, near = min and far = max of the min-plane and max-plane distances is the
 * sign-selected pair of boxEntry (the distances are ordered by the sign of the inverse, rounding is monotonic);
 * when a distance is NaN (0 * inf, only with an infinite inverse) the other one is +-inf and either way the axis
 * leaves the interval unchanged, exactly as boxEntry ignores it. pmax/pmin are boxEntry's `t > tNear` / `t < tFar`.
 */
function boxEntry2(a: usize, b: usize, limit: f64): void {
  // Four full-vector loads; lanes regrouped by shuffles: a0 = [minX, minY, minZ, maxX], a1 = [maxY, maxZ, link, meta].
  const a0 = v128.load(a),
    b0 = v128.load(b);
  const a1 = v128.load(a, 16),
    b1 = v128.load(b, 16);
  const mnXY = v128.shuffle<f32>(a0, b0, 0, 4, 1, 5); // [aMinX, bMinX, aMinY, bMinY]
  const mnZmxX = v128.shuffle<f32>(a0, b0, 2, 6, 3, 7); // [aMinZ, bMinZ, aMaxX, bMaxX]
  const mxYZ = v128.shuffle<f32>(a1, b1, 0, 4, 1, 5); // [aMaxY, bMaxY, aMaxZ, bMaxZ]
  let tA = f64x2.mul(f64x2.sub(f64x2.promote_low_f32x4(mnXY), loX2), idX2);
  let tB = f64x2.mul(f64x2.sub(f64x2.promote_low_f32x4(v128.shuffle<f32>(mnZmxX, mnZmxX, 2, 3, 2, 3)), hiX2), idX2);
  let tn = f64x2.pmax(f64x2.splat(rayTMin), f64x2.min(tA, tB));
  let tf = f64x2.pmin(f64x2.splat(Infinity), f64x2.max(tA, tB));
  tA = f64x2.mul(f64x2.sub(f64x2.promote_low_f32x4(v128.shuffle<f32>(mnXY, mnXY, 2, 3, 2, 3)), loY2), idY2);
  tB = f64x2.mul(f64x2.sub(f64x2.promote_low_f32x4(mxYZ), hiY2), idY2);
  tn = f64x2.pmax(tn, f64x2.min(tA, tB));
  tf = f64x2.pmin(tf, f64x2.max(tA, tB));
  tA = f64x2.mul(f64x2.sub(f64x2.promote_low_f32x4(mnZmxX), loZ2), idZ2);
  tB = f64x2.mul(f64x2.sub(f64x2.promote_low_f32x4(v128.shuffle<f32>(mxYZ, mxYZ, 2, 3, 2, 3)), hiZ2), idZ2);
  tn = f64x2.pmax(tn, f64x2.min(tA, tB));
  tf = f64x2.pmin(tf, f64x2.max(tA, tB));
  tf = v128.bitselect(
    f64x2.mul(tf, f64x2.splat(FAR_SCALE)),
    f64x2.mul(tf, f64x2.splat(NEAR_SCALE)),
    f64x2.ge(tf, f64x2.splat(0)),
  );
  tf = f64x2.pmin(tf, f64x2.splat(limit));
  const hit = v128.bitselect(tn, f64x2.splat(Infinity), f64x2.le(tn, tf));
  entryL = f64x2.extract_lane(hit, 0);
  entryR = f64x2.extract_lane(hit, 1);
}

/**
 * Closest hit for rays [0, rayCount) (6 f64 each) within [tMin, tMax]: outT[r] = distance as f64 (Infinity on a miss),
 * outPrim[r] = input triangle index (-1 on a miss). `stack` holds maxDepth + 1 entries of 16 B.
 */
export function traceClosest(
  nodes: usize,
  nodeCount: u32,
  prims: usize,
  tri: usize,
  rays: usize,
  rayCount: u32,
  outT: usize,
  outPrim: usize,
  stack: usize,
  test: i32,
  tMin: f64,
  tMax: f64,
  scale: f64,
): void {
  sceneScale = scale;
  closestBatch(nodes, nodeCount, prims, tri, rays, rayCount, outT, outPrim, stack, test, tMin, tMax, false);
}

/** traceClosest that also adds to the traversal counters (see counter()). */
export function traceClosestCounted(
  nodes: usize,
  nodeCount: u32,
  prims: usize,
  tri: usize,
  rays: usize,
  rayCount: u32,
  outT: usize,
  outPrim: usize,
  stack: usize,
  test: i32,
  tMin: f64,
  tMax: f64,
  scale: f64,
): void {
  sceneScale = scale;
  closestBatch(nodes, nodeCount, prims, tri, rays, rayCount, outT, outPrim, stack, test, tMin, tMax, true);
}

/** Any hit within [tMin, tMax] per ray: outHit[r] = 1 or 0 (u8). Same stack as traceClosest. */
export function traceAny(
  nodes: usize,
  nodeCount: u32,
  prims: usize,
  tri: usize,
  rays: usize,
  rayCount: u32,
  outHit: usize,
  stack: usize,
  test: i32,
  tMin: f64,
  tMax: f64,
  scale: f64,
): void {
  sceneScale = scale;
  anyBatch(nodes, nodeCount, prims, tri, rays, rayCount, outHit, stack, test, tMin, tMax, false);
}

/** traceAny that also adds to the traversal counters. */
export function traceAnyCounted(
  nodes: usize,
  nodeCount: u32,
  prims: usize,
  tri: usize,
  rays: usize,
  rayCount: u32,
  outHit: usize,
  stack: usize,
  test: i32,
  tMin: f64,
  tMax: f64,
  scale: f64,
): void {
  sceneScale = scale;
  anyBatch(nodes, nodeCount, prims, tri, rays, rayCount, outHit, stack, test, tMin, tMax, true);
}

// ---- Interleaved batch walk: several rays in flight, one node visit each in turn ----
//
// On a big mesh the four-wide walk waits on memory: an incoherent ray's next node is rarely in cache, and one ray
// alone gives the processor nothing to do meanwhile. This walk keeps SLOTS rays in flight and advances them in
// turn, one node visit per ray per round; when a visit has chosen the ray's next node it touches that node's memory
// and moves on to the next ray, so by the time the ray's turn comes again its node has arrived. Each ray's state
// lives in its slot (layout above) and its own stack; the visits are walkWide's (its slab test, pushEntered,
// leafTests), so the answers are the same. Rays that wideRay rejects are answered at once by the binary f64 walk.
/** Rays in flight (measured in docs/wasm.md: 4 to 16 gave the same time, 2 less gain). */
const SLOTS: i32 = 8;
const slotMem = memory.data(<i32>SLOT_BYTES * SLOTS, 16);

/** Bytes of traversal memory the interleaved batch kernels need for `maxDepth` (the stacks of all slots). */
export function interleavedStackBytes(maxDepth: u32): u32 {
  return <u32>SLOTS * ((3 * maxDepth + 8) * 16);
}

let nextRay: u32 = 0;

/** The answer of the current traversal (resK, resT) for ray r, to the batch outputs. */
function writeAnswer<ANY>(r: u32, prims: usize, outT: usize, outPrim: usize): void {
  if (isBoolean<ANY>()) {
    store<u8>(outT + <usize>r, resK >= 0 ? 1 : 0);
  } else {
    let t: f64 = Infinity;
    let prim: i32 = -1;
    if (resK >= 0) {
      t = resT;
      prim = load<i32>(prims + ((<usize>resK) << 2));
    }
    store<f64>(outT + ((<usize>r) << 3), t);
    store<i32>(outPrim + ((<usize>r) << 2), prim);
  }
}

/**
 * Loads the next ray into slot sl (answering at once the rays that miss by setup or that wideRay rejects, on this
 * slot's stack); false, with the slot idle, when the batch has no rays left.
 */
function startRay<ANY>(
  sl: usize,
  stack: usize,
  nodes: usize,
  nodeCount: u32,
  prims: usize,
  tri: usize,
  rays: usize,
  rayCount: u32,
  outT: usize,
  outPrim: usize,
  test: i32,
  tMin: f64,
  tMax: f64,
): bool {
  while (nextRay < rayCount) {
    const r = nextRay++;
    resK = -1;
    if (!setupRay(rays, r, tMin, tMax)) {
      writeAnswer<ANY>(r, prims, outT, outPrim);
      continue;
    }
    if (!wideRay(sl)) {
      boxConstants();
      traverseAux(nodes, nodeCount, prims, tri, stack, test, tMax, isBoolean<ANY>(), false);
      writeAnswer<ANY>(r, prims, outT, outPrim);
      continue;
    }
    initBest(sl, tMax);
    store<u32>(sl, 0, 188);
    store<u32>(sl, 0, 192);
    store<u32>(sl, 0, 196);
    store<i32>(sl, <i32>r, 200);
    store<u32>(sl, 0, 204);
    store<f64>(sl, ox, 208);
    store<f64>(sl, oy, 216);
    store<f64>(sl, oz, 224);
    store<f64>(sl, dx, 232);
    store<f64>(sl, dy, 240);
    store<f64>(sl, dz, 248);
    store<f64>(sl, rayTMin, 256);
    return true;
  }
  store<i32>(sl, -1, 200);
  return false;
}

/** Restores the triangle tests' per-ray globals from slot sl (setting up the watertight constants on first use). */
function leafRay(sl: usize, watertight: bool): void {
  ox = load<f64>(sl, 208);
  oy = load<f64>(sl, 216);
  oz = load<f64>(sl, 224);
  dx = load<f64>(sl, 232);
  dy = load<f64>(sl, 240);
  dz = load<f64>(sl, 248);
  rayTMin = load<f64>(sl, 256);
  if (!watertight) return;
  if (load<u32>(sl, 204) != 0) {
    sx = load<f64>(sl, 264);
    sy = load<f64>(sl, 272);
    sz = load<f64>(sl, 280);
    okx = load<f64>(sl, 288);
    oky = load<f64>(sl, 296);
    okz = load<f64>(sl, 304);
    kx = load<i32>(sl, 312);
    ky = load<i32>(sl, 316);
    kz = load<i32>(sl, 320);
  } else {
    setupWatertight();
    store<u32>(sl, 1, 204);
    store<f64>(sl, sx, 264);
    store<f64>(sl, sy, 272);
    store<f64>(sl, sz, 280);
    store<f64>(sl, okx, 288);
    store<f64>(sl, oky, 296);
    store<f64>(sl, okz, 304);
    store<i32>(sl, kx, 312);
    store<i32>(sl, ky, 316);
    store<i32>(sl, kz, 320);
  }
}

/**
 * Closest hits (ANY: any hits, outT then holds one u8 per ray) for a batch with the interleaved four-wide walk.
 * POSMIN: the batch's tMin is >= 0. `stack` holds interleavedStackBytes(maxDepth) bytes.
 */
function interleavedBatch<ANY, MOLLER, POSMIN>(
  nodes: usize,
  nodeCount: u32,
  prims: usize,
  tri: usize,
  rays: usize,
  rayCount: u32,
  outT: usize,
  outPrim: usize,
  stack: usize,
  maxDepth: u32,
  tMin: f64,
  tMax: f64,
): void {
  const test = isBoolean<MOLLER>() ? TEST_MOLLER : TEST_WATERTIGHT;
  const stride = <usize>(3 * maxDepth + 8) * 16;
  const wide = wideBase;
  const inf4 = f32x4.splat(Infinity);
  const farScale4 = f32x4.splat(<f32>FAR_SCALE);
  const nearScale4 = f32x4.splat(<f32>NEAR_SCALE);
  const zero4 = f32x4.splat(0);
  deferBoxConstants = true;
  nextRay = 0;
  let active: i32 = 0;
  for (let s: i32 = 0; s < SLOTS; s++) {
    const sl = slotMem + <usize>s * SLOT_BYTES;
    const st = stack + <usize>s * stride;
    if (startRay<ANY>(sl, st, nodes, nodeCount, prims, tri, rays, rayCount, outT, outPrim, test, tMin, tMax)) active++;
  }
  let touched: u32 = 0;
  while (active > 0) {
    for (let s: i32 = 0; s < SLOTS; s++) {
      const sl = slotMem + <usize>s * SLOT_BYTES;
      if (load<i32>(sl, 200) < 0) continue;
      const st = stack + <usize>s * stride;
      let ref = load<u32>(sl, 188);
      let meta = load<u32>(sl, 192);
      let sp = <usize>load<u32>(sl, 196);
      let pop = false;
      let done = false;
      if (meta >= 4) {
        leafRay(sl, test == TEST_WATERTIGHT);
        done = leafTests<ANY, MOLLER>(sl, ref, meta, prims, tri);
        pop = true;
      } else {
        const e = wide + <usize>ref * WIDE_BYTES;
        // walkWide's slab test, its constants read from the slot (written out as there: a call costs more).
        const nX = <usize>load<u32>(sl, 144),
          nY = <usize>load<u32>(sl, 148),
          nZ = <usize>load<u32>(sl, 152);
        let tn = f32x4.pmax(
          f32x4.splat(load<f32>(sl, 156)),
          f32x4.mul(f32x4.sub(v128.load(e + nX), v128.load(sl, 48)), v128.load(sl)),
        );
        let tf = f32x4.pmin(inf4, f32x4.mul(f32x4.sub(v128.load(e + (48 - nX)), v128.load(sl, 96)), v128.load(sl)));
        tn = f32x4.pmax(tn, f32x4.mul(f32x4.sub(v128.load(e + nY), v128.load(sl, 64)), v128.load(sl, 16)));
        tf = f32x4.pmin(tf, f32x4.mul(f32x4.sub(v128.load(e + (80 - nY)), v128.load(sl, 112)), v128.load(sl, 16)));
        tn = f32x4.pmax(tn, f32x4.mul(f32x4.sub(v128.load(e + nZ), v128.load(sl, 80)), v128.load(sl, 32)));
        tf = f32x4.pmin(tf, f32x4.mul(f32x4.sub(v128.load(e + (112 - nZ)), v128.load(sl, 128)), v128.load(sl, 32)));
        if (isBoolean<POSMIN>()) tf = f32x4.mul(tf, farScale4);
        else tf = v128.bitselect(f32x4.mul(tf, farScale4), f32x4.mul(tf, nearScale4), f32x4.ge(tf, zero4));
        tf = f32x4.pmin(tf, f32x4.splat(load<f32>(sl, 176)));
        v128.store(wideDist, tn);
        const mask = i32x4.bitmask(f32x4.le(tn, tf));
        if (mask == 0) pop = true;
        else if ((mask & (mask - 1)) == 0) {
          const lane = (<usize>ctz(mask)) << 2;
          ref = load<u32>(e + lane, 96);
          meta = load<u32>(e + lane, 112);
        } else {
          sp = pushEntered(st, sp, e, mask) - 1;
          const top = st + (sp << 4);
          ref = load<u32>(top);
          meta = load<u32>(top, 4);
        }
      }
      if (pop && !done) {
        const limit = load<f64>(sl, 168);
        done = true;
        while (sp > 0) {
          sp--;
          const q = st + (sp << 4);
          if (load<f64>(q, 8) <= limit) {
            ref = load<u32>(q);
            meta = load<u32>(q, 4);
            done = false;
            break;
          }
        }
      }
      if (done) {
        const bestK = load<i32>(sl, 184);
        resK = bestK;
        resT = bestK >= 0 ? load<f64>(sl, 160) : Infinity;
        writeAnswer<ANY>(<u32>load<i32>(sl, 200), prims, outT, outPrim);
        if (!startRay<ANY>(sl, st, nodes, nodeCount, prims, tri, rays, rayCount, outT, outPrim, test, tMin, tMax))
          active--;
        continue;
      }
      store<u32>(sl, ref, 188);
      store<u32>(sl, meta, 192);
      store<u32>(sl, <u32>sp, 196);
      // Ask for the next node now; its data arrives while the other slots take their turns.
      touched ^= load<u32>(meta >= 4 ? tri + <usize>ref * 36 : wide + <usize>ref * WIDE_BYTES);
      if (meta < 4) touched ^= load<u32>(wide + <usize>ref * WIDE_BYTES, 64);
    }
  }
  deferBoxConstants = false;
  touchSink ^= touched;
}

/**
 * Interleaved batch kernel (see interleavedBatch): closest hits into outT/outPrim, or with anyHit set one u8 per
 * ray into outT. Needs the four-wide entries (setWide) and interleavedStackBytes(maxDepth) bytes at `stack`.
 */
export function traceInterleaved(
  nodes: usize,
  nodeCount: u32,
  prims: usize,
  tri: usize,
  rays: usize,
  rayCount: u32,
  outT: usize,
  outPrim: usize,
  stack: usize,
  maxDepth: u32,
  test: i32,
  tMin: f64,
  tMax: f64,
  scale: f64,
  anyHit: bool,
): void {
  sceneScale = scale;
  const mo = test == TEST_MOLLER;
  if (tMin >= 0) {
    if (anyHit) {
      if (mo)
        interleavedBatch<bool, bool, bool>(
          nodes,
          nodeCount,
          prims,
          tri,
          rays,
          rayCount,
          outT,
          outPrim,
          stack,
          maxDepth,
          tMin,
          tMax,
        );
      else
        interleavedBatch<bool, i32, bool>(
          nodes,
          nodeCount,
          prims,
          tri,
          rays,
          rayCount,
          outT,
          outPrim,
          stack,
          maxDepth,
          tMin,
          tMax,
        );
    } else if (mo)
      interleavedBatch<i32, bool, bool>(
        nodes,
        nodeCount,
        prims,
        tri,
        rays,
        rayCount,
        outT,
        outPrim,
        stack,
        maxDepth,
        tMin,
        tMax,
      );
    else
      interleavedBatch<i32, i32, bool>(
        nodes,
        nodeCount,
        prims,
        tri,
        rays,
        rayCount,
        outT,
        outPrim,
        stack,
        maxDepth,
        tMin,
        tMax,
      );
  } else if (anyHit) {
    if (mo)
      interleavedBatch<bool, bool, i32>(
        nodes,
        nodeCount,
        prims,
        tri,
        rays,
        rayCount,
        outT,
        outPrim,
        stack,
        maxDepth,
        tMin,
        tMax,
      );
    else
      interleavedBatch<bool, i32, i32>(
        nodes,
        nodeCount,
        prims,
        tri,
        rays,
        rayCount,
        outT,
        outPrim,
        stack,
        maxDepth,
        tMin,
        tMax,
      );
  } else if (mo)
    interleavedBatch<i32, bool, i32>(
      nodes,
      nodeCount,
      prims,
      tri,
      rays,
      rayCount,
      outT,
      outPrim,
      stack,
      maxDepth,
      tMin,
      tMax,
    );
  else
    interleavedBatch<i32, i32, i32>(
      nodes,
      nodeCount,
      prims,
      tri,
      rays,
      rayCount,
      outT,
      outPrim,
      stack,
      maxDepth,
      tMin,
      tMax,
    );
}
