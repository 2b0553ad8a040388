/**
 * Wide BVHs (BVH4 / BVH8): a binary tree collapsed so each node holds up to 4 or 8 children, the layout SIMD
 * CPUs and ray-tracing hardware walk (one node fetch, all child boxes tested at once). Same idea as the WASM
 * core's four-wide entries (src/wasm/assembly/aux.ts buildWide): a wide node starts from a binary inner node's
 * two children and repeatedly opens the inner child with the largest surface area until it has `width` children
 * or only leaves. The boxes are the binary tree's own f32 boxes, so a ray enters the same boxes as in the binary
 * walk; leaves are the binary leaves, unchanged.
 *
 * Layout (one record per wide node, `width` child slots, 32 B a slot like a binary node): slot box 6 f32 (24 B),
 * ref 4 B (wide node of an inner child, first primitive of a leaf), count 4 B (0 for an inner child, the leaf's
 * primitive count otherwise). An unused slot has the empty box (min +inf, max -inf), which every slab test misses.
 *
 * wideClosestHit traces a ray with a fixed explicit stack, children entered nearest first, pruning by the closest
 * hit; it answers exactly what closestHit answers (ties at equal t to the lowest triangle index). It counts box
 * tests (one per used child slot tested) and node fetches (wide nodes whose children were tested), the two numbers
 * a wide layout trades: more boxes tested per node, far fewer nodes fetched. Teaching and measurement code, not
 * the page's fast path: no allocation per ray, but no hand-inlined kernels either.
 */
import { gatherLeafTriangles } from './build/common';
import { intersectRayAABB, intersectRayTriangleWatertight } from './query/primitives';
import { farLimit, PreparedRay, prepareRay } from './query/ray';
import { sceneScale, type Hit, type Ray } from './query/traverse';
import type { BVH, Mesh } from './types';

/** Bytes of one child slot: a box (6 f32), a reference and a count (2 u32), as in a 32 B binary node. */
export const WIDE_SLOT_BYTES = 32;

export interface WideBVH {
  width: number;
  /** Wide nodes (0 when the binary root is a leaf: then rootLeaf is set). */
  nodeCount: number;
  /** 6 f32 per slot (min xyz, max xyz), `width` slots per node. */
  bounds: Float32Array;
  /** Per slot: wide node index of an inner child, first primitive (primIndices offset) of a leaf, -1 unused. */
  ref: Int32Array;
  /** Per slot: 0 for an inner child or an unused slot, the leaf's primitive count otherwise. */
  count: Uint32Array;
  /** Used slots per node. */
  used: Uint8Array;
  /** Depth of the deepest leaf (root node = 0, its children = 1), comparable to the binary tree's maxDepth. */
  maxDepth: number;
  /** Leaves (the binary tree's leaves, each in one slot). */
  leaves: number;
  /** nodeCount * width * WIDE_SLOT_BYTES. */
  bytes: number;
  /** Slots holding a child, over all slots: how full the nodes are. */
  fill: number;
  /** When the binary root is a leaf: its first primitive and count (the wide tree has no node). */
  rootLeaf: { first: number; count: number } | null;
}

function halfArea(f32: Float32Array, node: number): number {
  const o = node * 8;
  const ex = f32[o + 3] - f32[o];
  const ey = f32[o + 4] - f32[o + 1];
  const ez = f32[o + 5] - f32[o + 2];
  return ex * ey + ey * ez + ez * ex;
}

/** Collapses a binary tree into a `width`-wide one (width 2..8; 2 gives the binary tree itself). */
export function collapseWide(bvh: BVH, width: number): WideBVH {
  if (!Number.isInteger(width) || width < 2 || width > 8) throw new RangeError(`width must be 2..8, got ${width}`);
  const u32 = bvh.u32;
  const f32 = bvh.f32;
  const isLeaf = (n: number) => u32[8 * n + 7] >= 4;
  const empty: WideBVH = {
    width,
    nodeCount: 0,
    bounds: new Float32Array(0),
    ref: new Int32Array(0),
    count: new Uint32Array(0),
    used: new Uint8Array(0),
    maxDepth: 0,
    leaves: 0,
    bytes: 0,
    fill: 0,
    rootLeaf: null,
  };
  if (bvh.nodeCount === 0) return empty;
  if (isLeaf(0)) return { ...empty, leaves: 1, rootLeaf: { first: u32[6], count: u32[7] >>> 2 } };
  // At most one wide node per binary inner node; trimmed at the end.
  const inner = bvh.nodeCount - ((bvh.nodeCount + 1) >> 1);
  const cap = Math.max(1, inner);
  const bounds = new Float32Array(6 * width * cap);
  const ref = new Int32Array(width * cap).fill(-1);
  const count = new Uint32Array(width * cap);
  const used = new Uint8Array(cap);
  const depthOf = new Int32Array(cap);
  const work: number[] = [0]; // binary inner node, paired with its wide index below
  const workWide: number[] = [0];
  const kids = new Int32Array(width);
  let nodes = 1;
  let maxDepth = 0;
  let leaves = 0;
  let slotsUsed = 0;
  while (work.length > 0) {
    const bn = work.pop()!;
    const wi = workWide.pop()!;
    kids[0] = bn + 1;
    kids[1] = u32[8 * bn + 6];
    let n = 2;
    while (n < width) {
      let pick = -1;
      let pickArea = -1;
      for (let j = 0; j < n; j++) {
        if (isLeaf(kids[j])) continue;
        const a = halfArea(f32, kids[j]);
        if (pick < 0 || a > pickArea) {
          pick = j;
          pickArea = a;
        }
      }
      if (pick < 0) break;
      const c = kids[pick];
      kids[pick] = c + 1;
      kids[n++] = u32[8 * c + 6];
    }
    used[wi] = n;
    slotsUsed += n;
    for (let j = 0; j < width; j++) {
      const s = wi * width + j;
      if (j >= n) {
        bounds.fill(Infinity, 6 * s, 6 * s + 3);
        bounds.fill(-Infinity, 6 * s + 3, 6 * s + 6);
        continue;
      }
      const c = kids[j];
      bounds.set(f32.subarray(8 * c, 8 * c + 6), 6 * s);
      if (isLeaf(c)) {
        ref[s] = u32[8 * c + 6];
        count[s] = u32[8 * c + 7] >>> 2;
        leaves++;
        if (depthOf[wi] + 1 > maxDepth) maxDepth = depthOf[wi] + 1;
      } else {
        const w = nodes++;
        depthOf[w] = depthOf[wi] + 1;
        ref[s] = w;
        work.push(c);
        workWide.push(w);
      }
    }
  }
  return {
    width,
    nodeCount: nodes,
    bounds: bounds.slice(0, 6 * width * nodes),
    ref: ref.slice(0, width * nodes),
    count: count.slice(0, width * nodes),
    used: used.slice(0, nodes),
    maxDepth,
    leaves,
    bytes: nodes * width * WIDE_SLOT_BYTES,
    fill: slotsUsed / (nodes * width),
    rootLeaf: null,
  };
}

export interface WideCounters {
  /** Child boxes tested (one per used slot of every node fetched, plus the root box). */
  boxTests: number;
  triangleTests: number;
  /** Wide nodes fetched (their child boxes tested). */
  nodeFetches: number;
}

const pr = new PreparedRay();
// Pending entries: slot index (node * width + j) and its entry distance.
let stackSlot = new Int32Array(256);
let stackT = new Float64Array(256);
const order = new Int32Array(8);
const orderT = new Float64Array(8);

function push(slot: number, t: number, sp: number): number {
  if (sp === stackSlot.length) {
    const s = new Int32Array(sp * 2);
    s.set(stackSlot);
    stackSlot = s;
    const d = new Float64Array(sp * 2);
    d.set(stackT);
    stackT = d;
  }
  stackSlot[sp] = slot;
  stackT[sp] = t;
  return sp + 1;
}

// The closest hit so far: bestF = [t, limit (farLimit of t), u, v], bestI = [leaf-order primitive or -1, its
// input-order triangle index (the tie-break)]. Typed arrays, so no double is boxed per update.
const bestF = new Float64Array(4);
const bestI = new Int32Array(2);

/** Tests leaf-order primitives [first, first + count) and updates the closest hit; returns the tests made. */
function testLeaf(tris: Float32Array, prims: Uint32Array, first: number, count: number): number {
  for (let k = first; k < first + count; k++) {
    const a = 9 * k;
    if (intersectRayTriangleWatertight(pr, bestF[0], tris, a, a + 3, a + 6)) {
      const prim = prims[k];
      if (pr.t < bestF[0] || prim < bestI[1]) {
        bestF[0] = pr.t;
        bestF[1] = farLimit(pr.t);
        bestF[2] = pr.u;
        bestF[3] = pr.v;
        bestI[0] = k;
        bestI[1] = prim;
      }
    }
  }
  return count;
}

/**
 * Closest hit through the wide tree (watertight triangle test): fills `hit` like closestHit and returns whether
 * something was hit. Counts are ADDED to `counters`.
 */
export function wideClosestHit(
  wide: WideBVH,
  bvh: BVH,
  mesh: Mesh,
  ray: Ray,
  hit: Hit,
  counters?: WideCounters,
): boolean {
  hit.t = Infinity;
  hit.prim = -1;
  hit.u = 0;
  hit.v = 0;
  if (bvh.nodeCount === 0) return false;
  if (!prepareRay(pr, ray.ox, ray.oy, ray.oz, ray.dx, ray.dy, ray.dz, ray.tMin, ray.tMax, sceneScale(bvh)))
    return false;
  let tris = bvh.leafTriangles;
  if (tris === undefined || tris.length !== 9 * bvh.primIndices.length) {
    tris = gatherLeafTriangles(mesh, bvh.primIndices, new Float32Array(9 * bvh.primIndices.length));
    bvh.leafTriangles = tris;
  }
  const prims = bvh.primIndices;
  bestF[0] = pr.tMax;
  bestF[1] = farLimit(pr.tMax);
  bestI[0] = -1;
  bestI[1] = 0x7fffffff;
  let nBox = 1;
  let nTri = 0;
  let nFetch = 0;
  if (intersectRayAABB(pr, bvh.f32, 0, bestF[1]) !== Infinity) {
    if (wide.rootLeaf !== null) nTri += testLeaf(tris, prims, wide.rootLeaf.first, wide.rootLeaf.count);
    else {
      const w = wide.width;
      let sp = 0;
      let node = 0;
      for (;;) {
        // Fetch `node`: test its used slots, push the hit ones farthest first so the nearest is popped next.
        nFetch++;
        const used = wide.used[node];
        let m = 0;
        for (let j = 0; j < used; j++) {
          const s = node * w + j;
          nBox++;
          const t = intersectRayAABB(pr, wide.bounds, 6 * s, bestF[1]);
          if (t === Infinity) continue;
          // Insertion into order[] by ascending t (ties keep slot order).
          let i = m++;
          while (i > 0 && orderT[i - 1] > t) {
            order[i] = order[i - 1];
            orderT[i] = orderT[i - 1];
            i--;
          }
          order[i] = s;
          orderT[i] = t;
        }
        for (let i = m - 1; i >= 0; i--) sp = push(order[i], orderT[i], sp);
        // Pop until an inner child to fetch (leaves are tested as they are popped).
        let next = -1;
        while (sp > 0) {
          sp--;
          if (stackT[sp] > bestF[1]) continue;
          const s = stackSlot[sp];
          const cnt = wide.count[s];
          if (cnt > 0) nTri += testLeaf(tris, prims, wide.ref[s], cnt);
          else {
            next = wide.ref[s];
            break;
          }
        }
        if (next < 0) break;
        node = next;
      }
    }
  }
  if (counters) {
    counters.boxTests += nBox;
    counters.triangleTests += nTri;
    counters.nodeFetches += nFetch;
  }
  const k = bestI[0];
  if (k < 0) return false;
  hit.t = bestF[0];
  hit.prim = prims[k];
  hit.u = bestF[2];
  hit.v = bestF[3];
  return true;
}
