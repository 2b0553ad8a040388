/**
 * Instrumented closest-hit / any-hit traversal: the SAME algorithm as the fast path (../query/traverse.ts) — same
 * primitives (intersectRayAABB, the two triangle tests, farLimit), same child order, same stack discipline, same
 * pruning and tie rules — with a TraversalRecorder call at every decision. The fast path carries no recording code
 * at all, so recording costs it nothing; tests/unit/record-traverse.test.ts asserts, on many random meshes and rays,
 * every builder and both triangle tests, that this function's result and counts equal the fast path's.
 *
 * Not a hot path: it allocates a little per tree (the subtree triangle counts, cached) but nothing per node.
 */
import { gatherLeafTriangles } from '../build/common';
import { intersectRayAABB, intersectRayTriangleMoller, intersectRayTriangleWatertight } from '../query/primitives';
import { farLimit, PreparedRay, prepareRay, TWO_GAMMA3 } from '../query/ray';
import type { Hit, QueryOptions, Ray, TraversalCounters } from '../query/traverse';
import type { BVH, Mesh } from '../types';
import { PRUNE_BEYOND_CLOSEST_HIT, PRUNE_MISSED, type TraversalRecorder } from './recorder';

const pr = new PreparedRay();
let stackNode = new Int32Array(256);
let stackT = new Float64Array(256);
const FAR_SCALE = 1 + TWO_GAMMA3;
const NEAR_SCALE = 1 / FAR_SCALE;

const subtreeCache = new WeakMap<BVH, Uint32Array>();

/** Number of triangles under each node (leaves: their count), cached per tree. Children follow parents. */
export function subtreeTriangleCounts(bvh: BVH): Uint32Array {
  let c = subtreeCache.get(bvh);
  if (c !== undefined && c.length === bvh.nodeCount) return c;
  const n = bvh.nodeCount;
  const u32 = bvh.u32;
  c = new Uint32Array(n);
  for (let i = n - 1; i >= 0; i--) {
    const meta = u32[8 * i + 7];
    c[i] = meta >= 4 ? meta >>> 2 : c[i + 1] + c[u32[8 * i + 6]];
  }
  subtreeCache.set(bvh, c);
  return c;
}

/** The exit distance of the slab test (display only: the decisions use intersectRayAABB's entry distance). */
function boxExit(f32: Float32Array, base: number, limit: number): number {
  let tFar = Infinity;
  let t = (f32[base + 3 - pr.nearX] - pr.ox) * pr.idx;
  if (t < tFar) tFar = t;
  t = (f32[base + 4 - pr.nearY] - pr.oy) * pr.idy;
  if (t < tFar) tFar = t;
  t = (f32[base + 5 - pr.nearZ] - pr.oz) * pr.idz;
  if (t < tFar) tFar = t;
  tFar = tFar >= 0 ? tFar * FAR_SCALE : tFar * NEAR_SCALE;
  return tFar > limit ? limit : tFar;
}

/**
 * The slab test exactly as the article prints it (hitAABB): (min - o) * invD per axis, swapped for a negative
 * direction, a miss when tMax <= tMin. No padding of the box and no widening of the far distance: a box that hugs
 * its triangle exactly can miss a ray that grazes it, where rounding puts the entry a hair after the exit. Entry
 * distance, or Infinity on a miss. The `unpaddedBoxes` teaching variant; the real test is intersectRayAABB.
 */
export function textbookSlabTest(pr: PreparedRay, f32: Float32Array, base: number, tMax: number): number {
  let tMin = pr.tMin;
  slabO[0] = pr.ox;
  slabO[1] = pr.oy;
  slabO[2] = pr.oz;
  slabInv[0] = pr.idx;
  slabInv[1] = pr.idy;
  slabInv[2] = pr.idz;
  for (let a = 0; a < 3; a++) {
    const inv = slabInv[a];
    let t0 = (f32[base + a] - slabO[a]) * inv;
    let t1 = (f32[base + 3 + a] - slabO[a]) * inv;
    if (inv < 0) {
      const s = t0;
      t0 = t1;
      t1 = s;
    }
    tMin = t0 > tMin ? t0 : tMin;
    tMax = t1 < tMax ? t1 : tMax;
    if (tMax <= tMin) return Infinity;
  }
  return tMin;
}

const slabO = new Float64Array(3);
const slabInv = new Float64Array(3);
let textbookBoxes = false;

function testBox(rec: TraversalRecorder, f32: Float32Array, node: number, parent: number, limit: number): number {
  const t = textbookBoxes ? textbookSlabTest(pr, f32, node << 3, limit) : intersectRayAABB(pr, f32, node << 3, limit);
  if (t === Infinity) rec.boxTested(node, parent, false, NaN, NaN);
  else rec.boxTested(node, parent, true, t, boxExit(f32, node << 3, limit));
  return t;
}

function growStack(): void {
  const n = new Int32Array(stackNode.length * 2);
  n.set(stackNode);
  stackNode = n;
  const t = new Float64Array(stackT.length * 2);
  t.set(stackT);
  stackT = t;
}

export interface RecordedQueryOptions extends QueryOptions {
  /** Stop at the first accepted hit (shadow ray), like anyHit. */
  anyHit?: boolean;
  /**
   * Teaching variant (the article's pitfall 3): when both children are hit, descend into the one entered LATER and
   * push the nearer one. Same answer, usually more box tests. Only the recorded traversal has it: the fast path
   * always goes near-first, so its loop carries no extra branch.
   */
  farFirst?: boolean;
  /**
   * Teaching variant (the article's pitfall 2): boxes are tested against the ray's own tMax, never against the
   * closest hit so far, and popped subtrees are always entered. Same answer, every box the ray pierces is tested.
   */
  noClosestHitPruning?: boolean;
  /**
   * Teaching variant (the article's pitfall 1, "forgetting to widen boxes for floating-point error"): boxes are
   * tested with textbookSlabTest (no padding, no widened far distance, miss when tMax <= tMin). Can lose a hit
   * that grazes a box; never reports a hit the real traversal would not.
   */
  unpaddedBoxes?: boolean;
}

/**
 * Traces one ray through `bvh`, calling `rec` at every step, and returns what closestHit (or anyHit) returns.
 * Fills `hit` like closestHit; counts are ADDED to options.counters like the fast path.
 */
export function recordTraversal(
  bvh: BVH,
  mesh: Mesh,
  ray: Ray,
  hit: Hit,
  rec: TraversalRecorder,
  options?: RecordedQueryOptions,
): boolean {
  const anyHit = options?.anyHit === true;
  const farFirst = options?.farFirst === true;
  const pruneByHit = options?.noClosestHitPruning !== true;
  textbookBoxes = options?.unpaddedBoxes === true;
  hit.t = Infinity;
  hit.prim = -1;
  hit.u = 0;
  hit.v = 0;
  if (!prepareRay(pr, ray.ox, ray.oy, ray.oz, ray.dx, ray.dy, ray.dz, ray.tMin, ray.tMax)) {
    rec.done(false, -1, Infinity, 0, 0, anyHit, 0, 0, 0);
    return false;
  }
  let tris = bvh.leafTriangles;
  if (tris === undefined || tris.length !== 9 * bvh.primIndices.length) {
    tris = gatherLeafTriangles(mesh, bvh.primIndices, new Float32Array(9 * bvh.primIndices.length));
    bvh.leafTriangles = tris;
  }
  const moller = options?.triangle === 'moller';
  const f32 = bvh.f32;
  const u32 = bvh.u32;
  const prims = bvh.primIndices;
  const skipped = subtreeTriangleCounts(bvh);
  let best = pr.tMax;
  let bestPrim = 0x7fffffff;
  let bestK = -1;
  let bu = 0;
  let bv = 0;
  let limit = farLimit(best);
  // The distance boxes are tested against: the closest hit so far (limit), or the ray's tMax when not pruning by it.
  let boxLimit = limit;
  let nBox = 0;
  let nTri = 0;
  let nNodes = 0;
  if (bvh.nodeCount > 0) {
    nBox = 1;
    if (testBox(rec, f32, 0, -1, limit) === Infinity) {
      rec.pruned(0, PRUNE_MISSED, skipped[0]);
    } else {
      let node = 0;
      let sp = 0;
      for (;;) {
        nNodes++;
        const o = node << 3;
        const meta = u32[o + 7];
        if (meta >= 4) {
          const first = u32[o + 6];
          const end = first + (meta >>> 2);
          rec.leafEntered(node, first, meta >>> 2);
          let stop = false;
          for (let k = first; k < end; k++) {
            nTri++;
            const a = 9 * k;
            const ok = moller
              ? intersectRayTriangleMoller(pr, best, tris, a, a + 3, a + 6)
              : intersectRayTriangleWatertight(pr, best, tris, a, a + 3, a + 6);
            const prim = prims[k];
            rec.triangleTested(node, prim, ok, ok ? pr.t : NaN);
            if (ok && (pr.t < best || prim < bestPrim)) {
              best = pr.t;
              bestPrim = prim;
              bestK = k;
              bu = pr.u;
              bv = pr.v;
              limit = farLimit(best);
              if (pruneByHit) boxLimit = limit;
              rec.closestHitImproved(prim, best, bu, bv);
              if (anyHit) {
                sp = 0;
                stop = true;
                break;
              }
            }
          }
          if (stop) break;
        } else {
          rec.nodeEntered(node, sp);
          const left = node + 1;
          const right = u32[o + 6];
          const tl = testBox(rec, f32, left, node, boxLimit);
          const tr = testBox(rec, f32, right, node, boxLimit);
          nBox += 2;
          if (tl !== Infinity) {
            if (tr !== Infinity) {
              if (sp === stackNode.length) growStack();
              // Near child first (tr < tl: right is nearer); farFirst inverts the choice, ties included.
              if (farFirst ? !(tr < tl) : tr < tl) {
                rec.childOrder(node, right, left);
                stackNode[sp] = left;
                stackT[sp++] = tl;
                rec.pushed(left, sp);
                node = right;
              } else {
                rec.childOrder(node, left, right);
                stackNode[sp] = right;
                stackT[sp++] = tr;
                rec.pushed(right, sp);
                node = left;
              }
            } else {
              rec.pruned(right, PRUNE_MISSED, skipped[right]);
              node = left;
            }
            continue;
          } else if (tr !== Infinity) {
            rec.pruned(left, PRUNE_MISSED, skipped[left]);
            node = right;
            continue;
          }
          rec.pruned(left, PRUNE_MISSED, skipped[left]);
          rec.pruned(right, PRUNE_MISSED, skipped[right]);
        }
        // Pop the nearest pending subtree whose entry is not beyond the closest hit so far.
        let found = false;
        while (sp > 0) {
          sp--;
          const n = stackNode[sp];
          rec.popped(n, sp);
          if (stackT[sp] <= boxLimit) {
            node = n;
            found = true;
            break;
          }
          rec.pruned(n, PRUNE_BEYOND_CLOSEST_HIT, skipped[n]);
        }
        if (!found) break;
      }
    }
  }
  const c: TraversalCounters | null | undefined = options?.counters;
  if (c !== null && c !== undefined) {
    c.boxTests += nBox;
    c.triangleTests += nTri;
    c.nodesVisited += nNodes;
  }
  if (bestK >= 0) {
    hit.t = best;
    hit.prim = prims[bestK];
    hit.u = bu;
    hit.v = bv;
  }
  rec.done(bestK >= 0, hit.prim, hit.t, hit.u, hit.v, anyHit, nBox, nTri, nNodes);
  return bestK >= 0;
}
