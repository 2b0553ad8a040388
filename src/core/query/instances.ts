/**
 * Closest-hit and any-hit queries through a two-level BVH (../instances.ts): the TLAS is walked like any tree (nearer
 * child first, boxes entered beyond the closest hit so far pruned); at a TLAS leaf each instance's BLAS is traversed
 * with the ray moved into that instance's object space by its inverse transform.
 *
 * The object-space ray is o' = M^-1 o, d' = M^-1 d with the direction NOT normalised, so a point at parameter t on
 * the object-space ray is the image of the point at the same t on the world ray: the hit distance needs no mapping
 * back, a non-uniform scale or a mirror changes nothing, and [tMin, tMax] carry over as they are. Only the rounding of
 * moving the ray (a few ulps in f64) separates the answer from intersecting the transformed triangles in world space.
 *
 * Ties: among hits at exactly the same t the lowest instance index wins, and within an instance the lowest triangle
 * index (the BLAS rule), so answers do not depend on either tree. The WASM core (src/wasm/instances.ts) mirrors this
 * walk step for step: same answers and the same counters.
 */
import { TRANSFORM_FLOATS, type InstanceScene } from '../instances';
import type { TriangleTest } from '../types';
import { intersectRayAABB } from './primitives';
import { farLimit, PreparedRay, prepareRay } from './ray';
import { anyHit, closestHit, sceneScale, type Hit, type Ray, type TraversalCounters } from './traverse';

/** A hit through the instances: `prim` is the triangle index within instance `instance`'s mesh; t is world-space. */
export interface InstanceHit {
  t: number;
  prim: number;
  instance: number;
  u: number;
  v: number;
}

/** Counters of an instance query: TLAS and BLAS box/triangle tests and nodes summed, and the BLASes entered. */
export interface InstanceCounters extends TraversalCounters {
  instanceTests: number;
}

export interface InstanceQueryOptions {
  triangle?: TriangleTest;
  /** When given, the counts of this query are ADDED to it. */
  counters?: InstanceCounters | null;
  /**
   * Called when the walk enters an instance (before its BLAS traversal) with the instance index and the
   * object-space ray it is traced with: the hook the recorded traversal uses to show rays stepping into a BLAS.
   */
  onEnterInstance?: ((instance: number, objectRay: Readonly<Ray>) => void) | null;
}

const pr = new PreparedRay();
let stackNode = new Int32Array(64);
let stackT = new Float64Array(64);
const objRay: Ray = { ox: 0, oy: 0, oz: 0, dx: 0, dy: 0, dz: 0, tMin: 0, tMax: 0 };
const blasHit: Hit = { t: 0, prim: -1, u: 0, v: 0 };
const blasCounters: TraversalCounters = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
// Closest so far: [t, u, v] and [instance, prim].
const bestF = new Float64Array(3);
const bestI = new Int32Array(2);

function growStack(): void {
  const n = new Int32Array(stackNode.length * 2);
  n.set(stackNode);
  stackNode = n;
  const t = new Float64Array(stackT.length * 2);
  t.set(stackT);
  stackT = t;
}

/** Moves the world ray into instance i's object space (into objRay), tMax = the closest hit so far. */
export function objectSpaceRay(inv: Float64Array, i: number, ray: Ray, tMax: number, out: Ray): void {
  const o = TRANSFORM_FLOATS * i;
  const x = ray.ox,
    y = ray.oy,
    z = ray.oz;
  const dx = ray.dx,
    dy = ray.dy,
    dz = ray.dz;
  out.ox = inv[o] * x + inv[o + 1] * y + inv[o + 2] * z + inv[o + 3];
  out.oy = inv[o + 4] * x + inv[o + 5] * y + inv[o + 6] * z + inv[o + 7];
  out.oz = inv[o + 8] * x + inv[o + 9] * y + inv[o + 10] * z + inv[o + 11];
  out.dx = inv[o] * dx + inv[o + 1] * dy + inv[o + 2] * dz;
  out.dy = inv[o + 4] * dx + inv[o + 5] * dy + inv[o + 6] * dz;
  out.dz = inv[o + 8] * dx + inv[o + 9] * dy + inv[o + 10] * dz;
  out.tMin = ray.tMin;
  out.tMax = tMax;
}

/** Walks the TLAS for `ray` (already prepared in pr); leaves the answer in bestF / bestI. */
function walk(scene: InstanceScene, ray: Ray, options: InstanceQueryOptions | undefined, any: boolean): void {
  const tlas = scene.tlas;
  const f32 = tlas.f32;
  const u32 = tlas.u32;
  const prims = tlas.primIndices;
  const blasOpts = { triangle: options?.triangle ?? 'watertight', counters: blasCounters };
  const onEnter = options?.onEnterInstance ?? null;
  blasCounters.boxTests = 0;
  blasCounters.triangleTests = 0;
  blasCounters.nodesVisited = 0;
  let best = ray.tMax;
  let bestInst = -1;
  bestF[0] = Infinity;
  bestI[0] = -1;
  bestI[1] = -1;
  let limit = farLimit(best);
  let nBox = 1;
  let nNodes = 0;
  let nInst = 0;
  if (tlas.nodeCount > 0 && intersectRayAABB(pr, f32, 0, limit) !== Infinity) {
    let node = 0;
    let sp = 0;
    for (;;) {
      nNodes++;
      const o = node << 3;
      const meta = u32[o + 7];
      let descend = -1;
      if (meta >= 4) {
        const first = u32[o + 6];
        const end = first + (meta >>> 2);
        let stop = false;
        for (let k = first; k < end; k++) {
          const inst = prims[k];
          nInst++;
          objectSpaceRay(scene.inverses, inst, ray, best, objRay);
          if (onEnter !== null) onEnter(inst, objRay);
          const blas = scene.blases[scene.blasOf[inst]];
          if (any) {
            if (anyHit(blas.bvh, blas.mesh, objRay, blasOpts)) {
              bestI[0] = inst;
              stop = true;
              break;
            }
            continue;
          }
          // closestHit answers t <= best; at a tie the lower instance index wins.
          if (
            closestHit(blas.bvh, blas.mesh, objRay, blasHit, blasOpts) &&
            (bestInst < 0 || blasHit.t < best || inst < bestInst)
          ) {
            best = blasHit.t;
            bestInst = inst;
            bestF[0] = best;
            bestF[1] = blasHit.u;
            bestF[2] = blasHit.v;
            bestI[0] = inst;
            bestI[1] = blasHit.prim;
            limit = farLimit(best);
          }
        }
        if (stop) break;
      } else {
        const l = node + 1;
        const r = u32[o + 6];
        const tl = intersectRayAABB(pr, f32, l << 3, limit);
        const tr = intersectRayAABB(pr, f32, r << 3, limit);
        nBox += 2;
        if (tl !== Infinity) {
          if (tr !== Infinity) {
            if (sp === stackNode.length) growStack();
            if (tr < tl) {
              stackNode[sp] = l;
              stackT[sp++] = tl;
              descend = r;
            } else {
              stackNode[sp] = r;
              stackT[sp++] = tr;
              descend = l;
            }
          } else descend = l;
        } else if (tr !== Infinity) descend = r;
      }
      if (descend >= 0) {
        node = descend;
        continue;
      }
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
  } else if (tlas.nodeCount === 0) nBox = 0;
  const c = options?.counters;
  if (c !== null && c !== undefined) {
    c.boxTests += nBox + blasCounters.boxTests;
    c.triangleTests += blasCounters.triangleTests;
    c.nodesVisited += nNodes + blasCounters.nodesVisited;
    c.instanceTests += nInst;
  }
}

function missInstance(hit: InstanceHit): false {
  hit.t = Infinity;
  hit.prim = -1;
  hit.instance = -1;
  hit.u = 0;
  hit.v = 0;
  return false;
}

/**
 * Closest hit along the world ray within [tMin, tMax] over every instance. Fills `hit` (instance and prim -1,
 * t Infinity on a miss). Rays the one-level queries reject (NaN, zero direction, tMin > tMax) are misses.
 */
export function closestHitInstances(
  scene: InstanceScene,
  ray: Ray,
  hit: InstanceHit,
  options?: InstanceQueryOptions,
): boolean {
  if (!prepareRay(pr, ray.ox, ray.oy, ray.oz, ray.dx, ray.dy, ray.dz, ray.tMin, ray.tMax, sceneScale(scene.tlas))) {
    return missInstance(hit);
  }
  walk(scene, ray, options, false);
  if (bestI[0] < 0) return missInstance(hit);
  hit.t = bestF[0];
  hit.u = bestF[1];
  hit.v = bestF[2];
  hit.instance = bestI[0];
  hit.prim = bestI[1];
  return true;
}

/** True when the world ray hits any instance's triangle within [tMin, tMax] (shadow rays). */
export function anyHitInstances(scene: InstanceScene, ray: Ray, options?: InstanceQueryOptions): boolean {
  if (!prepareRay(pr, ray.ox, ray.oy, ray.oz, ray.dx, ray.dy, ray.dz, ray.tMin, ray.tMax, sceneScale(scene.tlas))) {
    return false;
  }
  walk(scene, ray, options, true);
  return bestI[0] >= 0;
}
