/**
 * The "beyond rays" lesson's measurements (lessons worker), each on the frame its effect shows: the lesson places
 * mesh B, the second camera and the probe with the effects' own placement functions (src/effects/collision,
 * culling, nearest: the same centre and radius of the mesh, the same frame, the learner's placed point), then runs
 * the core's query on the page's tree, so the narration counts what the effect's panel counts:
 *  - broad phase: box pairs and triangle pairs the two-tree descent tested, against the n x m of brute force;
 *  - frustum culling: node boxes and triangle boxes classified, against every triangle, the kept set checked
 *    against brute force;
 *  - nearest point: boxes and triangles tested for the probe, against every triangle, the distance checked against
 *    brute force.
 */
import { bruteForceCull, bruteForceNearest, collide, frustumCull, nearestPoint, transformPoint } from '../core';
import { frustumPlanesFromMatrix } from '../core/query/cull';
import type { BVH, Mesh } from '../core/types';
import { collisionTransform } from '../effects/collision/collision-sim';
import { cullCamera, cullMatrix } from '../effects/culling/culling-sim';
import { frameOf } from '../effects/motion/deform';
import { nearestProbe } from '../effects/nearest/nearest-sim';
import type { Vec3 } from '../app/state';
import type { Facts } from './facts';

/** The frame of a query or instance scene the lesson measures: the app state's motionFrame and probe. */
export interface SceneFrame {
  frame: number;
  /** The point the learner placed (probe, centre of B, second camera's eye), or null: the path's at `frame`. */
  probe: Vec3 | null;
}

/** Broad phase at the collision effect's frame: B is the mesh under the effect's transform for that frame. */
export function collisionFacts(bvh: BVH, mesh: Mesh, q: SceneFrame, f: Facts): void {
  const n = bvh.triangleCount;
  if (n === 0) return;
  const { center, radius } = frameOf(mesh.positions);
  const t = collisionTransform(center, radius, q.frame, q.probe);
  const c = { boxPairTests: 0, trianglePairTests: 0 };
  const pairs = collide(bvh, mesh, bvh, mesh, t, { counters: c });
  // B's centre as the panel shows it: the transform applied to the mesh's centre.
  const at = new Float64Array(3);
  transformPoint(t, center[0], center[1], center[2], at, 0);
  f.collideCenterX = at[0];
  f.collideCenterY = at[1];
  f.collideCenterZ = at[2];
  f.collidePairs = pairs.length / 2;
  f.collideBoxPairs = c.boxPairTests;
  f.collideTriPairs = c.trianglePairTests;
  f.collideBrutePairs = n * n;
  f.collideSaving = (n * n) / Math.max(1, c.trianglePairTests + c.boxPairTests);
}

/** Frustum culling with the culling effect's second camera at the frame (its eye placed, or on its circle). */
export function cullingFacts(bvh: BVH, mesh: Mesh, q: SceneFrame, f: Facts): void {
  if (bvh.triangleCount === 0) return;
  const { center, radius } = frameOf(mesh.positions);
  const cam = cullCamera(center, radius, q.frame, q.probe);
  const planes = frustumPlanesFromMatrix(cullMatrix(cam));
  const c = { nodesClassified: 0, trianglesTested: 0, trianglesAccepted: 0 };
  const visible = frustumCull(bvh, mesh, planes, { counters: c });
  const brute = bruteForceCull(mesh, planes);
  f.cullEyeX = cam.eye[0];
  f.cullEyeY = cam.eye[1];
  f.cullEyeZ = cam.eye[2];
  f.cullVisible = visible.length;
  f.cullBruteVisible = brute.length;
  f.cullNodes = c.nodesClassified;
  f.cullTriTests = c.trianglesTested;
  f.cullAccepted = c.trianglesAccepted;
  f.cullTests = c.nodesClassified + c.trianglesTested;
  f.cullAgree = visible.length === brute.length && visible.every((v, i) => v === brute[i]) ? 1 : 0;
}

/** The nearest point to the nearest-point effect's probe at the frame (placed, or on its path). */
export function probeFacts(bvh: BVH, mesh: Mesh, q: SceneFrame, f: Facts): void {
  if (bvh.triangleCount === 0) return;
  const { center, radius } = frameOf(mesh.positions);
  const p = nearestProbe(center, radius, q.frame, q.probe);
  const hit = { prim: -1, distance: Infinity, x: 0, y: 0, z: 0 };
  const ref = { prim: -1, distance: Infinity, x: 0, y: 0, z: 0 };
  const c = { boxTests: 0, triangleTests: 0 };
  nearestPoint(bvh, mesh, p[0], p[1], p[2], hit, { counters: c });
  bruteForceNearest(mesh, p[0], p[1], p[2], ref);
  f.probeX = p[0];
  f.probeY = p[1];
  f.probeZ = p[2];
  f.probeDistance = hit.distance;
  f.probePrim = hit.prim;
  f.probeBruteDistance = ref.distance;
  f.probeBoxTests = c.boxTests;
  f.probeTriTests = c.triangleTests;
  // Same per-triangle function on both sides: the tree must find exactly brute force's distance.
  f.probeAgree = hit.distance === ref.distance ? 1 : 0;
}
