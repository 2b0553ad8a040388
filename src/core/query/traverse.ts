/**
 * Closest-hit and any-hit traversal of the flat BVH (format.ts): iterative, with a fixed module-level explicit stack,
 * nearer child first by entry distance, pruning of boxes entered beyond the closest hit so far.
 * No allocation per ray: the prepared ray, the stacks and the results are module-level scratch.
 *
 * Ties: among triangles hit at exactly the same t, the lowest input triangle index wins (as in brute force), so
 * results do not depend on the tree.
 *
 * Every query walks the tree's child-pair entries (child-pairs.ts: one 64-byte entry per inner node with both
 * children's boxes, made on a tree's first query, about 31 MB and 140 ms for the 871k dragon), which reads one cache
 * line per inner node instead of two nodes; it copies the boxes, so code that rewrites a tree's boxes in place must
 * drop it (invalidateTraversalCache; both refits call it). See docs/performance.md for what was measured.
 */
import { gatherLeafTriangles } from '../build/common';
import type { BVH, Mesh, TriangleTest } from '../types';
import { buildChildPairs, type ChildPairs } from './child-pairs';
import { intersectRayAABB, intersectRayTriangleMoller, isZeroAreaTriangle } from './primitives';
import { PreparedRay, prepareRay, setupWatertight, TWO_GAMMA3 } from './ray';

const FAR_SCALE = 1 + TWO_GAMMA3;
const NEAR_SCALE = 1 / FAR_SCALE;
/** Number.MAX_VALUE as a literal: farLimit's cap, inlined below so `limit` stays an unboxed double in V8. */
const MAX_FINITE = 1.7976931348623157e308;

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
/** Sets ray's origin and direction from a flat ray array at offset o (ox, oy, oz, dx, dy, dz); tMin, tMax kept. */
export function rayFromArray(ray: Ray, a: ArrayLike<number>, o: number): Ray {
  ray.ox = a[o];
  ray.oy = a[o + 1];
  ray.oz = a[o + 2];
  ray.dx = a[o + 3];
  ray.dy = a[o + 4];
  ray.dz = a[o + 5];
  return ray;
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
// Pending subtrees: a node index (node walk) or a child-pair slot (pair walk), and its entry distance.
let stackRef = new Int32Array(256);
let stackT = new Float64Array(256);
// State of the ray being traced and results of the last traversal, in typed arrays rather than module-level `let`
// numbers: V8 boxes a double held in a module variable, so every write of one would allocate.
// hitF = [t, u, v, limit] of the closest hit so far (limit = farLimit(t)); hitI = [leaf-order primitive or -1,
// its input-order triangle index (the tie-break)].
const hitF = new Float64Array(4);
const hitI = new Int32Array(2);
// Counts of the last traversal.
let cBox = 0;
let cTri = 0;
let cNodes = 0;

function growStack(): void {
  const n = new Int32Array(stackRef.length * 2);
  n.set(stackRef);
  stackRef = n;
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

// Child-pair entries (child-pairs.ts) of the trees queried. A WeakMap: a dropped tree drops its entries.
const pairCache = new WeakMap<BVH, ChildPairs>();

/** The child-pair entries of a tree, made on its first child-pair batch (one lookup per batch, not per ray). */
function pairsOf(bvh: BVH): ChildPairs {
  let p = pairCache.get(bvh);
  if (p === undefined || p.source !== bvh.f32 || p.nodeCount !== bvh.nodeCount) {
    p = buildChildPairs(bvh);
    pairCache.set(bvh, p);
  }
  return p;
}

/**
 * Drops the copy of a tree's boxes that the queries keep (child-pairs.ts). Code that rewrites the boxes of an
 * existing tree in place must call it (both refits do), or later queries would trace the old boxes; the next query
 * then copies the new ones.
 */
export function invalidateTraversalCache(bvh: BVH): void {
  pairCache.delete(bvh);
}

/** Bytes of the child-pair entries the queries laid out for this tree (their buffer), 0 before its first query. */
export function traversalEntryBytes(bvh: BVH): number {
  const p = pairCache.get(bvh);
  return p === undefined || p.source !== bvh.f32 || p.nodeCount !== bvh.nodeCount ? 0 : p.f32.buffer.byteLength;
}

/** Starts a ray: no hit yet (hitF, hitI), limit = farLimit(tMax). */
function resetHit(tMax: number): void {
  let limit = tMax + Math.abs(tMax) * TWO_GAMMA3; // farLimit(tMax), inlined
  if (!(limit < MAX_FINITE)) limit = MAX_FINITE;
  hitF[0] = tMax;
  hitF[1] = 0;
  hitF[2] = 0;
  hitF[3] = limit;
  hitI[0] = -1;
  hitI[1] = 0x7fffffff;
}

/**
 * Triangle tests of the leaf-order primitives [first, end) against `pr`, updating the closest hit (hitF, hitI).
 * Returns the number of triangles tested (`anyHit` stops at the first accepted hit). A function of its own so the
 * traversal loops keep only the box-test constants live. The watertight test is intersectRayTriangleWatertight
 * inlined by hand (same arithmetic, ray constants in locals).
 */
function testLeaf(
  tris: Float32Array,
  prims: Uint32Array,
  first: number,
  end: number,
  moller: boolean,
  anyHit: boolean,
): number {
  let best = hitF[0];
  let bestPrim = hitI[1];
  if (moller) {
    for (let k = first; k < end; k++) {
      const a = 9 * k;
      if (intersectRayTriangleMoller(pr, best, tris, a, a + 3, a + 6)) {
        const prim = prims[k];
        if (pr.t < best || prim < bestPrim) {
          best = pr.t;
          bestPrim = prim;
          acceptHit(k, prim, best, pr.u, pr.v);
          if (anyHit) return k - first + 1;
        }
      }
    }
    return end - first;
  }
  // The watertight shear constants, set up once per ray at its first leaf (most rays miss early).
  if (!pr.wtReady) setupWatertight(pr);
  const kx = pr.kx;
  const ky = pr.ky;
  const kz = pr.kz;
  const okx = pr.okx;
  const oky = pr.oky;
  const okz = pr.okz;
  const sx = pr.sx;
  const sy = pr.sy;
  const sz = pr.sz;
  const tMin = pr.tMin;
  for (let k = first; k < end; k++) {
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
      acceptHit(k, prim, t, V / det, W / det);
      if (anyHit) return k - first + 1;
    }
  }
  return end - first;
}

/** Records a new closest hit: leaf-order primitive k (input triangle prim) at t, barycentrics u, v. */
function acceptHit(k: number, prim: number, t: number, u: number, v: number): void {
  let limit = t + Math.abs(t) * TWO_GAMMA3; // farLimit(t), inlined
  if (!(limit < MAX_FINITE)) limit = MAX_FINITE;
  hitF[0] = t;
  hitF[1] = u;
  hitF[2] = v;
  hitF[3] = limit;
  hitI[0] = k;
  hitI[1] = prim;
}

/**
 * The walk over the child-pair entries (child-pairs.ts): nearer child first by entry distance, boxes entered beyond
 * the closest hit so far pruned; one cache line per inner node instead of two nodes. The instrumented walk of
 * src/core/record visits the same nodes in the same order with the same arithmetic over the node format, so hits
 * and counts are identical. Written for V8: entry words are the entry's first word OR a small constant (no overflow checks), and the
 * far plane of an axis is the near one's word XOR 1.
 */
function traversePairs(bvh: BVH, pairs: ChildPairs, tris: Float32Array, moller: boolean, anyHit: boolean): void {
  const f32 = pairs.f32;
  const u32 = pairs.u32;
  const prims = bvh.primIndices;
  let sRef = stackRef;
  let sT = stackT;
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
  // Word of the near plane of each axis within an entry's box (min at 2a, max at 2a + 1); far = near ^ 1.
  const cx = pr.nearX === 0 ? 0 : 1;
  const cy = pr.nearY === 0 ? 2 : 3;
  const cz = pr.nearZ === 0 ? 4 : 5;
  resetHit(pr.tMax);
  let limit = hitF[3];
  let nInner = 0;
  let nLeaf = 0;
  let nTri = 0;
  if (bvh.nodeCount === 0 || intersectRayAABB(pr, bvh.f32, 0, limit) === Infinity) {
    cBox = bvh.nodeCount === 0 ? 0 : 1;
    cTri = 0;
    cNodes = 0;
    return;
  }
  // The node to visit, as the slot (word) of its ref and meta in its parent's entry.
  let slot = pairs.rootSlot;
  let sp = 0;
  for (;;) {
    const ref = u32[slot];
    const meta = u32[slot | 1];
    if (meta >= 4) {
      nLeaf++;
      nTri += testLeaf(tris, prims, ref, ref + (meta >>> 2), moller, anyHit);
      limit = hitF[3];
      if (anyHit && hitI[0] >= 0) break;
    } else {
      nInner++;
      const e = ref << 4;
      // Left child box (words e .. e+5).
      let i = e | cx;
      let tn = tMin;
      let tf = Infinity;
      let t = (f32[i] - onX) * idx;
      if (t > tn) tn = t;
      t = (f32[i ^ 1] - ofX) * idx;
      if (t < tf) tf = t;
      i = e | cy;
      t = (f32[i] - onY) * idy;
      if (t > tn) tn = t;
      t = (f32[i ^ 1] - ofY) * idy;
      if (t < tf) tf = t;
      i = e | cz;
      t = (f32[i] - onZ) * idz;
      if (t > tn) tn = t;
      t = (f32[i ^ 1] - ofZ) * idz;
      if (t < tf) tf = t;
      tf = tf >= 0 ? tf * FAR_SCALE : tf * NEAR_SCALE;
      if (tf > limit) tf = limit;
      const tl = tn <= tf ? tn : Infinity;
      // Right child box (words e+8 .. e+13).
      const r = e | 8;
      i = r | cx;
      tn = tMin;
      tf = Infinity;
      t = (f32[i] - onX) * idx;
      if (t > tn) tn = t;
      t = (f32[i ^ 1] - ofX) * idx;
      if (t < tf) tf = t;
      i = r | cy;
      t = (f32[i] - onY) * idy;
      if (t > tn) tn = t;
      t = (f32[i ^ 1] - ofY) * idy;
      if (t < tf) tf = t;
      i = r | cz;
      t = (f32[i] - onZ) * idz;
      if (t > tn) tn = t;
      t = (f32[i ^ 1] - ofZ) * idz;
      if (t < tf) tf = t;
      tf = tf >= 0 ? tf * FAR_SCALE : tf * NEAR_SCALE;
      if (tf > limit) tf = limit;
      const tr = tn <= tf ? tn : Infinity;
      if (tl !== Infinity) {
        if (tr !== Infinity) {
          if (sp === sRef.length) {
            growStack();
            sRef = stackRef;
            sT = stackT;
          }
          // Nearer child first; the left one on a tie.
          if (tr < tl) {
            sRef[sp] = e | 6;
            sT[sp++] = tl;
            slot = e | 14;
          } else {
            sRef[sp] = e | 14;
            sT[sp++] = tr;
            slot = e | 6;
          }
        } else slot = e | 6;
        continue;
      } else if (tr !== Infinity) {
        slot = e | 14;
        continue;
      }
    }
    // Pop the nearest pending subtree whose entry is not beyond the closest hit so far.
    let found = false;
    while (sp > 0) {
      sp--;
      if (sT[sp] <= limit) {
        slot = sRef[sp];
        found = true;
        break;
      }
    }
    if (!found) break;
  }
  cBox = 1 + 2 * nInner;
  cTri = nTri;
  cNodes = nInner + nLeaf;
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
  traversePairs(bvh, pairsOf(bvh), tris, options?.triangle === 'moller', false);
  addCounters(options?.counters);
  if (hitI[0] < 0) return missHit(hit);
  hit.t = hitF[0];
  hit.prim = hitI[1];
  hit.u = hitF[1];
  hit.v = hitF[2];
  return true;
}

/** True when the ray hits any triangle within [tMin, tMax] (shadow rays). */
export function anyHit(bvh: BVH, mesh: Mesh, ray: Ray, options?: QueryOptions): boolean {
  if (!prepareRay(pr, ray.ox, ray.oy, ray.oz, ray.dx, ray.dy, ray.dz, ray.tMin, ray.tMax, sceneScale(bvh))) {
    return false;
  }
  const tris = trianglesOf(bvh, mesh);
  traversePairs(bvh, pairsOf(bvh), tris, options?.triangle === 'moller', true);
  addCounters(options?.counters);
  return hitI[0] >= 0;
}

/**
 * Closest hits of many rays: `rays` holds 6 doubles per ray (origin, direction), tMin 0, tMax Infinity. Doubles,
 * not f32: an f32 origin far from the scene's origin loses its low bits before any arithmetic runs (the f32
 * spacing at 1.5e5 is 0.0156), so a batch ray answers exactly as closestHit answers the same ray.
 * Writes outT (the f64 distance, Infinity on a miss) and outPrim (-1 on a miss); returns the number of hits.
 */
export function traceClosestBatch(
  bvh: BVH,
  mesh: Mesh,
  rays: Float64Array,
  outT: Float64Array,
  outPrim: Int32Array,
  options?: QueryOptions,
): number {
  return traceBatch(bvh, mesh, rays, outT, outPrim, options, pairsOf(bvh));
}

function traceBatch(
  bvh: BVH,
  mesh: Mesh,
  rays: Float64Array,
  outT: Float64Array,
  outPrim: Int32Array,
  options: QueryOptions | undefined,
  pairs: ChildPairs,
): number {
  const n = (rays.length / 6) | 0;
  if (outT.length < n || outPrim.length < n) throw new RangeError(`output arrays hold fewer than ${n} rays`);
  const tris = trianglesOf(bvh, mesh);
  const moller = options?.triangle === 'moller';
  const counters = options?.counters;
  const scale = sceneScale(bvh);
  let hits = 0;
  for (let i = 0; i < n; i++) {
    const r = 6 * i;
    if (!prepareRay(pr, rays[r], rays[r + 1], rays[r + 2], rays[r + 3], rays[r + 4], rays[r + 5], 0, Infinity, scale)) {
      outT[i] = Infinity;
      outPrim[i] = -1;
      continue;
    }
    traversePairs(bvh, pairs, tris, moller, false);
    addCounters(counters);
    if (hitI[0] >= 0) {
      outT[i] = hitF[0];
      outPrim[i] = hitI[1];
      hits++;
    } else {
      outT[i] = Infinity;
      outPrim[i] = -1;
    }
  }
  return hits;
}
