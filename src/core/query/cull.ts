/**
 * Frustum culling against the tree: which triangles may be visible from a camera, as a conservative set.
 *
 * A frustum is planes (a, b, c, d), inside where a x + b y + c z + d >= 0 (six from a camera; any number works).
 * A box is OUTSIDE when it lies wholly on the outer side of one plane (its corner farthest along the plane's normal,
 * the "p-vertex", is outside), INSIDE when wholly on the inner side of every plane (the nearest corner, the
 * "n-vertex", is inside all), else STRADDLING (Greene 1994; Assarsson & Moller 2000). A straddling inner node tests
 * its children; an inside one is accepted with its whole subtree, children untested; an outside one is rejected.
 * At a straddling leaf each triangle's own box (exact min/max of its f32 vertices) is classified the same way.
 *
 * The signs are exact (planeSign in exact.ts), so a box touching a plane is never rejected, and the visible set is
 * exactly { triangles whose own box is not wholly outside any one plane }: the brute-force reference computes that
 * set triangle by triangle, and it contains every triangle that meets the frustum (conservative). It may hold a few
 * more: a box outside the frustum near an edge or corner, but not wholly outside one plane (the usual price).
 */
import { CULL_INSIDE, CULL_OUTSIDE, CULL_STRADDLING, type CullRecorder } from '../record/query-recorders';
import type { BVH, Mesh } from '../types';
import { planeSign } from './exact';
import { leafTrianglesOf, trianglesUnder } from './leaf-triangles';

export interface CullCounters {
  /** Node boxes classified. */
  nodesClassified: number;
  /** Triangle boxes classified (at straddling leaves). */
  trianglesTested: number;
  /** Triangles accepted without a test of their own (under inside nodes). */
  trianglesAccepted: number;
}

export interface CullOptions {
  recorder?: CullRecorder | null;
  counters?: CullCounters | null;
}

/** Throws a RangeError naming the first bad plane component. */
export function validatePlanes(planes: ArrayLike<number>): void {
  if (planes.length % 4 !== 0) throw new RangeError(`planes has ${planes.length} numbers, not a multiple of 4`);
  for (let i = 0; i < planes.length; i++) {
    if (!Number.isFinite(planes[i])) {
      throw new RangeError(`plane ${i >> 2} component ${'abcd'[i & 3]} is ${planes[i]}, not a finite number`);
    }
  }
}

/** Classification result of classifyBox: an outside plane index, or one of these. */
export const BOX_INSIDE = -1;
export const BOX_STRADDLING = -2;

/**
 * Classifies box b[o .. o+6) (min xyz, max xyz) against the planes: the index of the first plane it is wholly
 * outside of, BOX_INSIDE, or BOX_STRADDLING. Exact.
 */
export function classifyBox(planes: ArrayLike<number>, b: ArrayLike<number>, o: number): number {
  let inside = true;
  const n = planes.length;
  for (let k = 0; k < n; k += 4) {
    const a = planes[k];
    const bb = planes[k + 1];
    const c = planes[k + 2];
    const d = planes[k + 3];
    // p-vertex: the corner farthest along the normal; n-vertex: the nearest.
    const px = a >= 0 ? b[o + 3] : b[o];
    const py = bb >= 0 ? b[o + 4] : b[o + 1];
    const pz = c >= 0 ? b[o + 5] : b[o + 2];
    if (planeSign(a, bb, c, d, px, py, pz) < 0) return k >> 2;
    if (inside) {
      const nx = a >= 0 ? b[o] : b[o + 3];
      const ny = bb >= 0 ? b[o + 1] : b[o + 4];
      const nz = c >= 0 ? b[o + 2] : b[o + 5];
      if (planeSign(a, bb, c, d, nx, ny, nz) < 0) inside = false;
    }
  }
  return inside ? BOX_INSIDE : BOX_STRADDLING;
}

/** The exact box of triangle k of a 9-per-triangle vertex array, into out[0..6). */
export function triangleBox(tris: ArrayLike<number>, k: number, out: Float64Array): void {
  const o = 9 * k;
  for (let ax = 0; ax < 3; ax++) {
    const a = tris[o + ax];
    const b = tris[o + 3 + ax];
    const c = tris[o + 6 + ax];
    out[ax] = a < b ? (a < c ? a : c) : b < c ? b : c;
    out[3 + ax] = a > b ? (a > c ? a : c) : b > c ? b : c;
  }
}

const triBox = new Float64Array(6);
let stack = new Int32Array(256);
let walk = new Int32Array(256);
let visible = new Uint32Array(256);
let visibleCount = 0;
let under = new Uint32Array(0);

function addVisible(prim: number): void {
  if (visibleCount === visible.length) {
    const g = new Uint32Array(visible.length * 2);
    g.set(visible);
    visible = g;
  }
  visible[visibleCount++] = prim;
}

/** Adds every triangle under `node` (no tests: the node is inside). */
function acceptSubtree(bvh: BVH, node: number): void {
  const u32 = bvh.u32;
  const prims = bvh.primIndices;
  let sp = 0;
  walk[sp++] = node;
  while (sp > 0) {
    const n = walk[--sp];
    const meta = u32[8 * n + 7];
    if (meta >= 4) {
      const first = u32[8 * n + 6];
      const end = first + (meta >>> 2);
      for (let k = first; k < end; k++) addVisible(prims[k]);
    } else {
      if (sp + 2 > walk.length) {
        const g = new Int32Array(walk.length * 2);
        g.set(walk);
        walk = g;
      }
      walk[sp++] = u32[8 * n + 6];
      walk[sp++] = n + 1;
    }
  }
}

/** Input-order indices of the (possibly) visible triangles, sorted ascending. planes: 4 numbers per plane. */
export function frustumCull(bvh: BVH, mesh: Mesh, planes: ArrayLike<number>, options?: CullOptions): Uint32Array {
  validatePlanes(planes);
  const rec = options?.recorder ?? null;
  visibleCount = 0;
  let nNodes = 0;
  let nTris = 0;
  let nAccepted = 0;
  if (bvh.nodeCount > 0) {
    const f32 = bvh.f32;
    const u32 = bvh.u32;
    const prims = bvh.primIndices;
    const tris = leafTrianglesOf(bvh, mesh);
    if (rec !== null) {
      if (under.length < bvh.nodeCount) under = new Uint32Array(bvh.nodeCount);
      trianglesUnder(bvh, under);
    }
    let sp = 0;
    stack[sp++] = 0;
    stack[sp++] = -1;
    while (sp > 0) {
      const parent = stack[--sp];
      const node = stack[--sp];
      nNodes++;
      const cls = classifyBox(planes, f32, 8 * node);
      const meta = u32[8 * node + 7];
      if (cls >= 0) {
        if (rec !== null) rec.nodeClassified(node, parent, CULL_OUTSIDE, cls, under[node]);
        continue;
      }
      if (cls === BOX_INSIDE) {
        const before = visibleCount;
        acceptSubtree(bvh, node);
        nAccepted += visibleCount - before;
        if (rec !== null) rec.nodeClassified(node, parent, CULL_INSIDE, -1, under[node]);
        continue;
      }
      if (rec !== null) rec.nodeClassified(node, parent, CULL_STRADDLING, -1, under[node]);
      if (meta >= 4) {
        const first = u32[8 * node + 6];
        const end = first + (meta >>> 2);
        for (let k = first; k < end; k++) {
          nTris++;
          triangleBox(tris, k, triBox);
          const tc = classifyBox(planes, triBox, 0);
          if (tc < 0) addVisible(prims[k]);
          if (rec !== null) rec.triangleTested(node, prims[k], tc < 0, tc);
        }
      } else {
        if (sp + 4 > stack.length) {
          const g = new Int32Array(stack.length * 2);
          g.set(stack);
          stack = g;
        }
        stack[sp++] = u32[8 * node + 6];
        stack[sp++] = node;
        stack[sp++] = node + 1;
        stack[sp++] = node;
      }
    }
  }
  const c = options?.counters;
  if (c !== null && c !== undefined) {
    c.nodesClassified += nNodes;
    c.trianglesTested += nTris;
    c.trianglesAccepted += nAccepted;
  }
  const out = visible.slice(0, visibleCount).sort();
  if (rec !== null) rec.done(visibleCount, nNodes, nTris);
  return out;
}

/**
 * The six planes of the frustum of a combined projection-view matrix M (column-major 4x4, as three.js and WebGL
 * store it; clip = M * world, inside when -w <= x, y, z <= w): Gribb & Hartmann 2001. Order: left, right, bottom,
 * top, near, far. Not normalized (the inside test does not need it).
 */
export function frustumPlanesFromMatrix(m: ArrayLike<number>): Float64Array {
  const out = new Float64Array(24);
  // Row r of M is (m[r], m[4 + r], m[8 + r], m[12 + r]).
  for (let p = 0; p < 6; p++) {
    const r = p >> 1;
    const s = p & 1 ? -1 : 1;
    for (let col = 0; col < 4; col++) out[4 * p + col] = m[4 * col + 3] + s * m[4 * col + r];
  }
  return out;
}
