/**
 * Closest-hit and any-hit traversal of the flat BVH (format.ts): iterative, with a fixed module-level explicit stack,
 * nearer child first by entry distance, pruning of boxes entered beyond the closest hit so far.
 * No allocation per ray: the prepared ray, the stacks and the results are module-level scratch.
 *
 * Ties: among triangles hit at exactly the same t, the lowest input triangle index wins (as in brute force), so
 * results do not depend on the tree.
 */
import { gatherLeafTriangles } from '../build/common';
import type { BVH, Mesh, TriangleTest } from '../types';
import { intersectRayAABB, intersectRayTriangleMoller, isZeroAreaTriangle } from './primitives';
import { farLimit, PreparedRay, prepareRay, setupWatertight, TWO_GAMMA3 } from './ray';

const FAR_SCALE = 1 + TWO_GAMMA3;
const NEAR_SCALE = 1 / FAR_SCALE;

export interface Ray {
  ox: number;
  oy: number;
  oz: number;
  dx: number;
  dy: number;
  dz: number;
  tMin: number;
  tMax: number;
}
/** A query result: prim = input-order triangle index, -1 on a miss (then t = Infinity). u, v weight vertices 1, 2. */
export interface Hit {
  t: number;
  prim: number;
  u: number;
  v: number;
}
export interface TraversalCounters {
  boxTests: number;
  triangleTests: number;
  nodesVisited: number;
}
export interface QueryOptions {
  /** Ray/triangle test, default 'watertight'. */
  triangle?: TriangleTest;
  /** When given, the counts of this query are ADDED to it. */
  counters?: TraversalCounters | null;
}

const pr = new PreparedRay();
let stackNode = new Int32Array(256);
let stackT = new Float64Array(256);
// Results of the last traversal.
let resT = Infinity;
let resK = -1;
let resU = 0;
let resV = 0;
// Counts of the last traversal.
let cBox = 0;
let cTri = 0;
let cNodes = 0;

function growStack(): void {
  const n = new Int32Array(stackNode.length * 2);
  n.set(stackNode);
  stackNode = n;
  const t = new Float64Array(stackT.length * 2);
  t.set(stackT);
  stackT = t;
}

/** The leaf-ordered triangle copy of a tree, made on first use when the tree came without one. */
function trianglesOf(bvh: BVH, mesh: Mesh): Float32Array {
  let tris = bvh.leafTriangles;
  if (tris === undefined || tris.length !== 9 * bvh.primIndices.length) {
    tris = gatherLeafTriangles(mesh, bvh.primIndices, new Float32Array(9 * bvh.primIndices.length));
    bvh.leafTriangles = tris;
  }
  return tris;
}

/**
 * Closest hit of the prepared ray `pr`; sets resT/resK/resU/resV (resK = leaf-order primitive, -1 on a miss)
 * and the counts. `anyHit` stops at the first accepted hit.
 */
function traverse(bvh: BVH, tris: Float32Array, moller: boolean, anyHit: boolean): void {
  const f32 = bvh.f32;
  const u32 = bvh.u32;
  const prims = bvh.primIndices;
  // Ray constants in locals: the box tests below are intersectRayAABB inlined by hand (same arithmetic).
  const tMin = pr.tMin;
  const idx = pr.idx;
  const idy = pr.idy;
  const idz = pr.idz;
  const onX = pr.onX;
  const onY = pr.onY;
  const onZ = pr.onZ;
  const ofX = pr.ofX;
  const ofY = pr.ofY;
  const ofZ = pr.ofZ;
  const nx = pr.nearX;
  const ny = pr.nearY + 1;
  const nz = pr.nearZ + 2;
  const fx = 3 - pr.nearX;
  const fy = 4 - pr.nearY;
  const fz = 5 - pr.nearZ;
  let best = pr.tMax;
  let bestPrim = 0x7fffffff;
  let bestK = -1;
  let bu = 0;
  let bv = 0;
  let limit = farLimit(best);
  let wt = false;
  let kx = 0,
    ky = 0,
    kz = 0,
    okx = 0,
    oky = 0,
    okz = 0,
    sx = 0,
    sy = 0,
    sz = 0;
  let nBox = 1;
  let nTri = 0;
  let nNodes = 0;
  resK = -1;
  resT = Infinity;
  if (bvh.nodeCount === 0 || intersectRayAABB(pr, f32, 0, limit) === Infinity) {
    cBox = bvh.nodeCount === 0 ? 0 : 1;
    cTri = 0;
    cNodes = 0;
    return;
  }
  let node = 0;
  let sp = 0;
  for (;;) {
    nNodes++;
    const o = node << 3;
    const meta = u32[o + 7];
    if (meta >= 4) {
      const first = u32[o + 6];
      const end = first + (meta >>> 2);
      if (moller) {
        for (let k = first; k < end; k++) {
          nTri++;
          const a = 9 * k;
          if (intersectRayTriangleMoller(pr, best, tris, a, a + 3, a + 6)) {
            const prim = prims[k];
            if (pr.t < best || prim < bestPrim) {
              best = pr.t;
              bestPrim = prim;
              bestK = k;
              bu = pr.u;
              bv = pr.v;
              limit = farLimit(best);
              if (anyHit) break;
            }
          }
        }
      } else {
        if (!wt) {
          // The watertight shear constants, set up once per ray at its first leaf (most rays miss early).
          if (!pr.wtReady) setupWatertight(pr);
          kx = pr.kx;
          ky = pr.ky;
          kz = pr.kz;
          okx = pr.okx;
          oky = pr.oky;
          okz = pr.okz;
          sx = pr.sx;
          sy = pr.sy;
          sz = pr.sz;
          wt = true;
        }
        // intersectRayTriangleWatertight inlined by hand (same arithmetic, ray constants in locals).
        for (let k = first; k < end; k++) {
          nTri++;
          const a = 9 * k;
          const b3 = a + 3;
          const c6 = a + 6;
          const az = tris[a + kz] - okz;
          const bz = tris[b3 + kz] - okz;
          const cz = tris[c6 + kz] - okz;
          const ax = tris[a + kx] - okx - sx * az;
          const ay = tris[a + ky] - oky - sy * az;
          const bx = tris[b3 + kx] - okx - sx * bz;
          const by = tris[b3 + ky] - oky - sy * bz;
          const cx = tris[c6 + kx] - okx - sx * cz;
          const cy = tris[c6 + ky] - oky - sy * cz;
          const U = cx * by - cy * bx;
          const V = ax * cy - ay * cx;
          const W = bx * ay - by * ax;
          if ((U < 0 || V < 0 || W < 0) && (U > 0 || V > 0 || W > 0)) continue;
          const det = U + V + W;
          if (det === 0) continue;
          let t = (sz * (U * az + V * bz + W * cz)) / det;
          // For a tiny direction sz = 1/d[kz] is huge and the product overflows although t ~ |edge| / |d| is finite:
          // divide first on that rare path only (ordinary rays keep the exact arithmetic of Woop et al.).
          if (t - t !== 0) t = sz * ((U * az + V * bz + W * cz) / det);
          // t must be finite: a hit that overflows to Infinity (tiny directions) is no hit.
          if (!(t >= tMin && t <= best && t < Infinity)) continue;
          if (isZeroAreaTriangle(tris, a, b3, c6)) continue;
          const prim = prims[k];
          if (t < best || prim < bestPrim) {
            best = t;
            bestPrim = prim;
            bestK = k;
            bu = V / det;
            bv = W / det;
            limit = farLimit(best);
            if (anyHit) break;
          }
        }
      }
      if (anyHit && bestK >= 0) break;
    } else {
      const left = node + 1;
      const right = u32[o + 6];
      // Left child box.
      let b = left << 3;
      let tn = tMin;
      let tf = Infinity;
      let t = (f32[b + nx] - onX) * idx;
      if (t > tn) tn = t;
      t = (f32[b + fx] - ofX) * idx;
      if (t < tf) tf = t;
      t = (f32[b + ny] - onY) * idy;
      if (t > tn) tn = t;
      t = (f32[b + fy] - ofY) * idy;
      if (t < tf) tf = t;
      t = (f32[b + nz] - onZ) * idz;
      if (t > tn) tn = t;
      t = (f32[b + fz] - ofZ) * idz;
      if (t < tf) tf = t;
      tf = tf >= 0 ? tf * FAR_SCALE : tf * NEAR_SCALE;
      if (tf > limit) tf = limit;
      const tl = tn <= tf ? tn : Infinity;
      // Right child box.
      b = right << 3;
      tn = tMin;
      tf = Infinity;
      t = (f32[b + nx] - onX) * idx;
      if (t > tn) tn = t;
      t = (f32[b + fx] - ofX) * idx;
      if (t < tf) tf = t;
      t = (f32[b + ny] - onY) * idy;
      if (t > tn) tn = t;
      t = (f32[b + fy] - ofY) * idy;
      if (t < tf) tf = t;
      t = (f32[b + nz] - onZ) * idz;
      if (t > tn) tn = t;
      t = (f32[b + fz] - ofZ) * idz;
      if (t < tf) tf = t;
      tf = tf >= 0 ? tf * FAR_SCALE : tf * NEAR_SCALE;
      if (tf > limit) tf = limit;
      const tr = tn <= tf ? tn : Infinity;
      nBox += 2;
      if (tl !== Infinity) {
        if (tr !== Infinity) {
          if (sp === stackNode.length) growStack();
          if (tr < tl) {
            stackNode[sp] = left;
            stackT[sp++] = tl;
            node = right;
          } else {
            stackNode[sp] = right;
            stackT[sp++] = tr;
            node = left;
          }
        } else node = left;
        continue;
      } else if (tr !== Infinity) {
        node = right;
        continue;
      }
    }
    // Pop the nearest pending subtree whose entry is not beyond the closest hit so far.
    let found = false;
    while (sp > 0) {
      sp--;
      if (stackT[sp] <= limit) {
        node = stackNode[sp];
        found = true;
        break;
      }
    }
    if (!found) break;
  }
  cBox = nBox;
  cTri = nTri;
  cNodes = nNodes;
  if (bestK >= 0) {
    resK = bestK;
    resT = best;
    resU = bu;
    resV = bv;
  }
}

/** Largest coordinate magnitude of the root box (0 for an empty tree): scales the box padding of prepareRay. */
export function sceneScale(bvh: BVH): number {
  if (bvh.nodeCount === 0) return 0;
  const f = bvh.f32;
  let m = 0;
  for (let k = 0; k < 6; k++) {
    const a = Math.abs(f[k]);
    if (a > m) m = a;
  }
  return m;
}

function addCounters(c: TraversalCounters | null | undefined): void {
  if (c !== null && c !== undefined) {
    c.boxTests += cBox;
    c.triangleTests += cTri;
    c.nodesVisited += cNodes;
  }
}

function missHit(hit: Hit): false {
  hit.t = Infinity;
  hit.prim = -1;
  hit.u = 0;
  hit.v = 0;
  return false;
}

/** Closest hit along the ray within [tMin, tMax]. Fills `hit` (prim -1, t Infinity on a miss). */
export function closestHit(bvh: BVH, mesh: Mesh, ray: Ray, hit: Hit, options?: QueryOptions): boolean {
  if (!prepareRay(pr, ray.ox, ray.oy, ray.oz, ray.dx, ray.dy, ray.dz, ray.tMin, ray.tMax, sceneScale(bvh))) {
    return missHit(hit);
  }
  const tris = trianglesOf(bvh, mesh);
  traverse(bvh, tris, options?.triangle === 'moller', false);
  addCounters(options?.counters);
  if (resK < 0) return missHit(hit);
  hit.t = resT;
  hit.prim = bvh.primIndices[resK];
  hit.u = resU;
  hit.v = resV;
  return true;
}

/** True when the ray hits any triangle within [tMin, tMax] (shadow rays). */
export function anyHit(bvh: BVH, mesh: Mesh, ray: Ray, options?: QueryOptions): boolean {
  if (!prepareRay(pr, ray.ox, ray.oy, ray.oz, ray.dx, ray.dy, ray.dz, ray.tMin, ray.tMax, sceneScale(bvh))) {
    return false;
  }
  const tris = trianglesOf(bvh, mesh);
  traverse(bvh, tris, options?.triangle === 'moller', true);
  addCounters(options?.counters);
  return resK >= 0;
}

/**
 * Closest hits of many rays: `rays` holds 6 floats per ray (origin, direction), tMin 0, tMax Infinity.
 * Writes outT (Infinity on a miss) and outPrim (-1 on a miss); returns the number of hits.
 */
export function traceClosestBatch(
  bvh: BVH,
  mesh: Mesh,
  rays: Float32Array,
  outT: Float32Array,
  outPrim: Int32Array,
  options?: QueryOptions,
): number {
  const n = (rays.length / 6) | 0;
  if (outT.length < n || outPrim.length < n) throw new RangeError(`output arrays hold fewer than ${n} rays`);
  const tris = trianglesOf(bvh, mesh);
  const moller = options?.triangle === 'moller';
  const counters = options?.counters;
  const prims = bvh.primIndices;
  const scale = sceneScale(bvh);
  let hits = 0;
  for (let i = 0; i < n; i++) {
    const r = 6 * i;
    if (!prepareRay(pr, rays[r], rays[r + 1], rays[r + 2], rays[r + 3], rays[r + 4], rays[r + 5], 0, Infinity, scale)) {
      outT[i] = Infinity;
      outPrim[i] = -1;
      continue;
    }
    traverse(bvh, tris, moller, false);
    addCounters(counters);
    if (resK >= 0) {
      outT[i] = resT;
      outPrim[i] = prims[resK];
      hits++;
    } else {
      outT[i] = Infinity;
      outPrim[i] = -1;
    }
  }
  return hits;
}
