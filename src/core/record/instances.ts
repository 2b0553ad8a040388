/**
 * Instrumented closest-hit traversal of a two-level BVH (../instances.ts): the SAME walk as closestHitInstances
 * (../query/instances.ts) — same prepared ray and box tests on the TLAS, same near-first order and stack, the ray moved
 * into each instance's object space by the same inverse, each BLAS traced with tMax = the closest hit so far, the same
 * tie rule — with a recorder call at every decision. Inside an instance the BLAS walk is the instrumented one-level
 * traversal (./traverse.ts), whose events go to `rec.blas`, so a step list shows the ray leaving the top-level tree,
 * entering instance i (with its transform and the object-space ray) and testing that mesh's boxes and triangles.
 *
 * tests/unit/core-record-instances.test.ts checks, on random scenes with mirrored and non-uniformly scaled instances,
 * that the answer and the counts equal the fast path's, and that the instances entered are those its onEnterInstance
 * hook reports, in the same order.
 */
import { objectSpaceRay, type InstanceCounters, type InstanceHit } from '../query/instances';
import { intersectRayAABB } from '../query/primitives';
import { farLimit, PreparedRay, prepareRay } from '../query/ray';
import { sceneScale, type Hit, type Ray } from '../query/traverse';
import type { InstanceScene } from '../instances';
import type { TriangleTest } from '../types';
import { PRUNE_BEYOND_CLOSEST_HIT, PRUNE_MISSED, type TraversalRecorder } from './recorder';
import { recordTraversal, subtreeTriangleCounts } from './traverse';

/** What the two-level walk reports. TLAS node ids are TLAS nodes; BLAS events are in the entered instance's mesh. */
export interface InstanceRecorder {
  /**
   * TLAS decisions: boxTested, childOrder, pushed, popped, pruned (trianglesSkipped = instances skipped), nodeEntered,
   * leafEntered (first, count of instances in leaf order). Never triangleTested, closestHitImproved or done.
   */
  readonly tlas: TraversalRecorder;
  /** The walk enters instance `instance` (of BLAS `blas`) with the object-space ray (tMax = closest hit so far). */
  instanceEntered(instance: number, blas: number, objectRay: Readonly<Ray>): void;
  /** The BLAS traversal of the entered instance, as ./traverse.ts records it (it ends with its own done). */
  readonly blas: TraversalRecorder;
  /** The instance's BLAS walk is over: `improved` when it gave the new closest hit (prim, t). */
  instanceLeft(instance: number, improved: boolean, prim: number, t: number): void;
  done(hit: boolean, instance: number, prim: number, t: number, counters: Readonly<InstanceCounters>): void;
}

const pr = new PreparedRay();
let stackNode = new Int32Array(64);
let stackT = new Float64Array(64);
const objRay: Ray = { ox: 0, oy: 0, oz: 0, dx: 0, dy: 0, dz: 0, tMin: 0, tMax: 0 };
const blasHit: Hit = { t: 0, prim: -1, u: 0, v: 0 };

function growStack(): void {
  const n = new Int32Array(stackNode.length * 2);
  n.set(stackNode);
  stackNode = n;
  const t = new Float64Array(stackT.length * 2);
  t.set(stackT);
  stackT = t;
}

function testBox(rec: TraversalRecorder, f32: Float32Array, node: number, parent: number, limit: number): number {
  const t = intersectRayAABB(pr, f32, node << 3, limit);
  rec.boxTested(node, parent, t !== Infinity, t === Infinity ? NaN : t, NaN);
  return t;
}

/**
 * Traces `ray` through the instances, calling `rec` at every step; fills `hit` and returns what closestHitInstances
 * returns (same counters, also ADDED to options.counters when given).
 */
export function recordInstanceTraversal(
  scene: InstanceScene,
  ray: Ray,
  hit: InstanceHit,
  rec: InstanceRecorder,
  options?: { triangle?: TriangleTest; counters?: InstanceCounters | null },
): boolean {
  const counters: InstanceCounters = { boxTests: 0, triangleTests: 0, nodesVisited: 0, instanceTests: 0 };
  hit.t = Infinity;
  hit.prim = -1;
  hit.instance = -1;
  hit.u = 0;
  hit.v = 0;
  const tlas = scene.tlas;
  const ok = prepareRay(pr, ray.ox, ray.oy, ray.oz, ray.dx, ray.dy, ray.dz, ray.tMin, ray.tMax, sceneScale(tlas));
  if (!ok || tlas.nodeCount === 0) {
    rec.done(false, -1, -1, Infinity, counters);
    return false;
  }
  const f32 = tlas.f32;
  const u32 = tlas.u32;
  const prims = tlas.primIndices;
  const skipped = subtreeTriangleCounts(tlas);
  const blasOpts = { triangle: options?.triangle ?? 'watertight', counters };
  const t = rec.tlas;
  let best = ray.tMax;
  let bestInst = -1;
  let limit = farLimit(best);
  counters.boxTests = 1;
  if (testBox(t, f32, 0, -1, limit) === Infinity) {
    t.pruned(0, PRUNE_MISSED, skipped[0]);
  } else {
    let node = 0;
    let sp = 0;
    for (;;) {
      counters.nodesVisited++;
      const o = node << 3;
      const meta = u32[o + 7];
      if (meta >= 4) {
        const first = u32[o + 6];
        const end = first + (meta >>> 2);
        t.leafEntered(node, first, meta >>> 2);
        for (let k = first; k < end; k++) {
          const inst = prims[k];
          counters.instanceTests++;
          objectSpaceRay(scene.inverses, inst, ray, best, objRay);
          const b = scene.blasOf[inst];
          rec.instanceEntered(inst, b, objRay);
          const blas = scene.blases[b];
          // Same acceptance as the fast walk: the BLAS answers t <= best; at a tie the lower instance index wins.
          const found = recordTraversal(blas.bvh, blas.mesh, objRay, blasHit, rec.blas, blasOpts);
          const improved = found && (bestInst < 0 || blasHit.t < best || inst < bestInst);
          if (improved) {
            best = blasHit.t;
            bestInst = inst;
            hit.t = best;
            hit.u = blasHit.u;
            hit.v = blasHit.v;
            hit.instance = inst;
            hit.prim = blasHit.prim;
            limit = farLimit(best);
          }
          rec.instanceLeft(inst, improved, improved ? hit.prim : -1, improved ? best : NaN);
        }
      } else {
        t.nodeEntered(node, sp);
        const l = node + 1;
        const r = u32[o + 6];
        const tl = testBox(t, f32, l, node, limit);
        const tr = testBox(t, f32, r, node, limit);
        counters.boxTests += 2;
        if (tl !== Infinity && tr !== Infinity) {
          if (sp === stackNode.length) growStack();
          // Nearer child first (right only when strictly nearer), the other pushed with its entry distance.
          const rightFirst = tr < tl;
          const far = rightFirst ? l : r;
          t.childOrder(node, rightFirst ? r : l, far);
          stackNode[sp] = far;
          stackT[sp++] = rightFirst ? tl : tr;
          t.pushed(far, sp);
          node = rightFirst ? r : l;
          continue;
        }
        if (tl !== Infinity || tr !== Infinity) {
          const missed = tl !== Infinity ? r : l;
          t.pruned(missed, PRUNE_MISSED, skipped[missed]);
          node = tl !== Infinity ? l : r;
          continue;
        }
        t.pruned(l, PRUNE_MISSED, skipped[l]);
        t.pruned(r, PRUNE_MISSED, skipped[r]);
      }
      let found = false;
      while (sp > 0) {
        sp--;
        const n = stackNode[sp];
        t.popped(n, sp);
        if (stackT[sp] <= limit) {
          node = n;
          found = true;
          break;
        }
        t.pruned(n, PRUNE_BEYOND_CLOSEST_HIT, skipped[n]);
      }
      if (!found) break;
    }
  }
  const c = options?.counters;
  if (c !== null && c !== undefined) {
    c.boxTests += counters.boxTests;
    c.triangleTests += counters.triangleTests;
    c.nodesVisited += counters.nodesVisited;
    c.instanceTests += counters.instanceTests;
  }
  rec.done(bestInst >= 0, hit.instance, hit.prim, hit.t, counters);
  return bestInst >= 0;
}
