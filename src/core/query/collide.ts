/**
 * Collision between two meshes: BVH-vs-BVH overlap traversal (broad phase) and the exact triangle-triangle test
 * (narrow phase, tri-tri.ts). Mesh B is placed in A's space by an affine 3x4 row-major transform T (normally rigid):
 * p' = (T0 x + T1 y + T2 z + T3, T4 x + ... + T7, T8 x + ... + T11).
 *
 * Broad phase (Gottschalk et al. 1996's simultaneous descent): a stack of node pairs whose boxes overlap; a pair of
 * leaves tests its triangle pairs, otherwise the node with the larger box is split and each child is tested against
 * the other node. B's boxes are carried into A's space as axis-aligned boxes around the transformed box (Arvo 1990),
 * grown by a bound on the rounding of the transform, so a B triangle's transformed vertices (computed once, in f64,
 * by transformPoint) always lie inside its node's transformed box: pruning never loses a pair.
 *
 * Narrow phase: exact on A's f32 vertices and B's transformed f64 vertices, so the pairs equal the all-pairs test on
 * the same numbers (bruteForceCollide), and with no transform collide(A, B) is collide(B, A) with pairs swapped.
 *
 * Hot loop: flat typed arrays, a fixed stack (grown by doubling when full), no allocation per node or pair. The
 * per-query arrays (B's transformed boxes and vertices, the pair list) are module-level scratch reused across queries.
 */
import type { BVH, Mesh } from '../types';
import type { CollideRecorder } from '../record/query-recorders';
import { leafTrianglesOf } from './leaf-triangles';
import { trianglesIntersect } from './tri-tri';

/** A rigid (or any affine) transform, 12 numbers, row-major 3x4. */
export type Transform3x4 = ArrayLike<number>;

export interface CollideCounters {
  boxPairTests: number;
  trianglePairTests: number;
}

export interface CollideOptions {
  /** Stop at the first intersecting pair found (the result then holds at most one pair). */
  first?: boolean;
  recorder?: CollideRecorder | null;
  /** Counts are ADDED to these. */
  counters?: CollideCounters | null;
}

/** Relative bound on the rounding of one transformed coordinate (4 terms; about 6u needed, 18u used). */
const TRANSFORM_BOUND = 2e-15;
const TINY_MARGIN = 1e-300;

/** Throws a RangeError naming the first bad entry of a transform. */
export function validateTransform(t: Transform3x4): void {
  if (t.length !== 12) throw new RangeError(`transform has ${t.length} numbers, expected 12 (3x4 row-major)`);
  for (let i = 0; i < 12; i++) {
    if (!Number.isFinite(t[i])) {
      throw new RangeError(`transform[${i}] (row ${i >> 2}, column ${i & 3}) is ${t[i]}, not a finite number`);
    }
  }
}

/** Writes T applied to (x, y, z) into out[o..o+3): the one place B's vertices are transformed (broad, narrow, brute). */
export function transformPoint(t: Transform3x4, x: number, y: number, z: number, out: Float64Array, o: number): void {
  out[o] = t[0] * x + t[1] * y + t[2] * z + t[3];
  out[o + 1] = t[4] * x + t[5] * y + t[6] * z + t[7];
  out[o + 2] = t[8] * x + t[9] * y + t[10] * z + t[11];
}

/** B's leaf-ordered triangles in A's space (9 f64 per primitive). Throws when a coordinate overflows. */
export function transformTriangles(tris: Float32Array, t: Transform3x4, out: Float64Array): Float64Array {
  const n = tris.length / 3;
  for (let v = 0; v < n; v++) {
    transformPoint(t, tris[3 * v], tris[3 * v + 1], tris[3 * v + 2], out, 3 * v);
    if (!Number.isFinite(out[3 * v] + out[3 * v + 1] + out[3 * v + 2])) {
      throw new RangeError(`transformed vertex ${v % 3} of leaf primitive ${(v / 3) | 0} overflows f64`);
    }
  }
  return out;
}

let boxesB = new Float64Array(6 * 64);
let trisB = new Float64Array(9 * 64);
let boxStamp = new Uint32Array(64);
let triStamp = new Uint32Array(64);
let epoch = 0;
let stack = new Int32Array(2 * 256);
let pairs = new Uint32Array(2 * 256);
let pairCount = 0;

function pushPair(a: number, b: number): void {
  if (2 * pairCount === pairs.length) {
    const g = new Uint32Array(pairs.length * 2);
    g.set(pairs);
    pairs = g;
  }
  pairs[2 * pairCount] = a;
  pairs[2 * pairCount + 1] = b;
  pairCount++;
}

/** B's node box `i` carried into A's space (min xyz, max xyz at out[6i..]), grown by the rounding bound. */
function transformBox(f: Float32Array, i: number, t: Transform3x4, out: Float64Array): void {
  const o = 8 * i;
  const q = 6 * i;
  for (let r = 0; r < 3; r++) {
    let lo = t[4 * r + 3];
    let hi = lo;
    let mag = Math.abs(lo);
    for (let c = 0; c < 3; c++) {
      const m = t[4 * r + c];
      const p = m * f[o + c];
      const s = m * f[o + 3 + c];
      if (p < s) {
        lo += p;
        hi += s;
      } else {
        lo += s;
        hi += p;
      }
      mag += Math.abs(p) > Math.abs(s) ? Math.abs(p) : Math.abs(s);
    }
    const margin = TRANSFORM_BOUND * mag + TINY_MARGIN;
    out[q + r] = lo - margin;
    out[q + 3 + r] = hi + margin;
  }
}

/** B's leaf triangle k in A's space (9 f64 at out[9k..]). */
function transformTriangle(tris: Float32Array, k: number, t: Transform3x4, out: Float64Array): void {
  for (let v = 3 * k; v < 3 * k + 3; v++) transformPoint(t, tris[3 * v], tris[3 * v + 1], tris[3 * v + 2], out, 3 * v);
}

/**
 * True when no transformed coordinate of B can overflow: |T x| <= sum |T_rc| * max|x| + |t_r| stays far from the
 * f64 range. Otherwise collide transforms (and checks) every vertex first.
 */
export function cannotOverflow(bvh: BVH, t: Transform3x4): boolean {
  let m = 0;
  for (let k = 0; k < 6; k++) m = Math.max(m, Math.abs(bvh.f32[k]));
  for (let r = 0; r < 3; r++) {
    const bound = (Math.abs(t[4 * r]) + Math.abs(t[4 * r + 1]) + Math.abs(t[4 * r + 2])) * m + Math.abs(t[4 * r + 3]);
    if (!(bound < 1e300)) return false;
  }
  return true;
}

function halfAreaF32(f: Float32Array, o: number): number {
  const dx = f[o + 3] - f[o];
  const dy = f[o + 4] - f[o + 1];
  const dz = f[o + 5] - f[o + 2];
  return dx * dy + dy * dz + dz * dx;
}

/**
 * Every pair (i, j) of intersecting triangles, i in A and j in B (input-order indices), as a flat array
 * [i0, j0, i1, j1, ...] sorted by i then j. With options.first, at most the first pair found.
 * transform: B's placement in A's space (null = identity, no rounding at all).
 */
export function collide(
  bvhA: BVH,
  meshA: Mesh,
  bvhB: BVH,
  meshB: Mesh,
  transform: Transform3x4 | null,
  options?: CollideOptions,
): Uint32Array {
  if (transform !== null) validateTransform(transform);
  const rec = options?.recorder ?? null;
  const firstOnly = options?.first === true;
  pairCount = 0;
  let nBox = 0;
  let nTri = 0;
  if (bvhA.nodeCount > 0 && bvhB.nodeCount > 0) {
    const fa = bvhA.f32;
    const ua = bvhA.u32;
    const fb = bvhB.f32;
    const ub = bvhB.u32;
    const primsA = bvhA.primIndices;
    const primsB = bvhB.primIndices;
    const triA = leafTrianglesOf(bvhA, meshA);
    const triBf = leafTrianglesOf(bvhB, meshB);
    // B's boxes and triangles are carried into A's space lazily, the first time the traversal touches them (a
    // stamp per node / triangle says whether this query did it), so an early-out query pays only for what it visits.
    let triB: Float32Array | Float64Array = triBf;
    const lazy = transform !== null;
    if (lazy) {
      if (trisB.length < triBf.length) {
        trisB = new Float64Array(triBf.length);
        triStamp = new Uint32Array(triBf.length / 9);
      }
      if (boxesB.length < 6 * bvhB.nodeCount) {
        boxesB = new Float64Array(6 * bvhB.nodeCount);
        boxStamp = new Uint32Array(bvhB.nodeCount);
      }
      if (++epoch === 0xffffffff) {
        epoch = 1;
        triStamp.fill(0);
        boxStamp.fill(0);
      }
      triB = trisB;
      if (!cannotOverflow(bvhB, transform)) transformTriangles(triBf, transform, trisB);
    }
    const bb: Float32Array | Float64Array = lazy ? boxesB : fb;
    // Word offset of a B node's box: 6 per node in the transformed copy, 8 per node in the node buffer (min xyz,
    // max xyz first in both).
    const bw = lazy ? 6 : 8;
    const ep = epoch;
    if (lazy) {
      boxStamp[0] = ep;
      transformBox(fb, 0, transform, boxesB);
    }
    let sp = 0;
    nBox = 1;
    let overlap = !(fa[3] < bb[0] || bb[3] < fa[0] || fa[4] < bb[1] || bb[4] < fa[1] || fa[5] < bb[2] || bb[5] < fa[2]);
    if (rec !== null) rec.pairTested(0, 0, overlap);
    if (overlap) {
      stack[sp++] = 0;
      stack[sp++] = 0;
    }
    outer: while (sp > 0) {
      const b = stack[--sp];
      const a = stack[--sp];
      const oa = 8 * a;
      const ob = 8 * b;
      const metaA = ua[oa + 7];
      const metaB = ub[ob + 7];
      if (metaA >= 4 && metaB >= 4) {
        if (rec !== null) rec.leafPair(a, b);
        const fa0 = ua[oa + 6];
        const ea = fa0 + (metaA >>> 2);
        const fb0 = ub[ob + 6];
        const eb = fb0 + (metaB >>> 2);
        for (let i = fa0; i < ea; i++) {
          for (let j = fb0; j < eb; j++) {
            nTri++;
            if (lazy && triStamp[j] !== ep) {
              triStamp[j] = ep;
              transformTriangle(triBf, j, transform as Transform3x4, trisB);
            }
            const hit = trianglesIntersect(triA, 9 * i, triB, 9 * j);
            if (rec !== null) rec.trianglePairTested(primsA[i], primsB[j], hit);
            if (hit) {
              pushPair(primsA[i], primsB[j]);
              if (firstOnly) break outer;
            }
          }
        }
        continue;
      }
      // Split the inner node with the larger box (B's area is the same in A's space under a rigid transform).
      const splitA = metaB >= 4 || (metaA < 4 && halfAreaF32(fa, oa) >= halfAreaF32(fb, ob));
      if (rec !== null) rec.pairSplit(a, b, splitA ? 0 : 1);
      if (sp + 4 > stack.length) {
        const g = new Int32Array(stack.length * 2);
        g.set(stack);
        stack = g;
      }
      if (splitA) {
        const q = bw * b;
        const r = ua[oa + 6];
        // Right child first on the stack so the left one is visited first (depth-first order).
        for (let k = 0; k < 2; k++) {
          const c = k === 0 ? r : a + 1;
          const oc = 8 * c;
          nBox++;
          overlap = !(
            fa[oc + 3] < bb[q] ||
            bb[q + 3] < fa[oc] ||
            fa[oc + 4] < bb[q + 1] ||
            bb[q + 4] < fa[oc + 1] ||
            fa[oc + 5] < bb[q + 2] ||
            bb[q + 5] < fa[oc + 2]
          );
          if (rec !== null) rec.pairTested(c, b, overlap);
          if (overlap) {
            stack[sp++] = c;
            stack[sp++] = b;
          }
        }
      } else {
        const r = ub[ob + 6];
        for (let k = 0; k < 2; k++) {
          const c = k === 0 ? r : b + 1;
          if (lazy && boxStamp[c] !== ep) {
            boxStamp[c] = ep;
            transformBox(fb, c, transform as Transform3x4, boxesB);
          }
          const q = bw * c;
          nBox++;
          overlap = !(
            fa[oa + 3] < bb[q] ||
            bb[q + 3] < fa[oa] ||
            fa[oa + 4] < bb[q + 1] ||
            bb[q + 4] < fa[oa + 1] ||
            fa[oa + 5] < bb[q + 2] ||
            bb[q + 5] < fa[oa + 2]
          );
          if (rec !== null) rec.pairTested(a, c, overlap);
          if (overlap) {
            stack[sp++] = a;
            stack[sp++] = c;
          }
        }
      }
    }
  }
  const c = options?.counters;
  if (c !== null && c !== undefined) {
    c.boxPairTests += nBox;
    c.trianglePairTests += nTri;
  }
  const out = sortedPairs(pairs, pairCount);
  if (rec !== null) rec.done(pairCount, nBox, nTri, firstOnly && pairCount > 0);
  return out;
}

/** The first `n` pairs of `src`, sorted by (i, j), as a new array. */
export function sortedPairs(src: Uint32Array, n: number): Uint32Array {
  const keys = new Float64Array(n);
  for (let k = 0; k < n; k++) keys[k] = src[2 * k] * 4294967296 + src[2 * k + 1];
  keys.sort();
  const out = new Uint32Array(2 * n);
  for (let k = 0; k < n; k++) {
    const key = keys[k];
    const i = Math.floor(key / 4294967296);
    out[2 * k] = i;
    out[2 * k + 1] = key - i * 4294967296;
  }
  return out;
}
