/**
 * The nearest-point effect's simulation (effect worker): a probe circles the scene's mesh (or sits where the
 * learner dragged or typed it), and each frame the branch-and-bound search of core/query/nearest.ts finds the
 * closest point of the mesh to it: the search radius shrinks with each closer triangle and boxes farther than the
 * radius are pruned. Sends the probe, the closest point, its triangle and distance, and the counts; record() adds the
 * search's step events (in transferred buffers).
 */
import { nearestPoint, type NearestHit } from '../../core/query/nearest';
import { nearestRecorder } from '../../worker/proximity-events';
import { FRAME_RATE } from '../types';
import { placedPoint, querySimulation, recordEvents, type Vec3 } from '../query/sim-common';

/** Seconds for the probe to circle the mesh once. */
export const NEAREST_PERIOD_S = 10;

/** The probe at `frame`: on a wavy circle just outside the mesh's box (or at `placed`). */
export function nearestProbe(center: Vec3, radius: number, frame: number, placed: Vec3 | null): Vec3 {
  if (placed) return placed;
  const a = 0.9 + (2 * Math.PI * frame) / (FRAME_RATE * NEAREST_PERIOD_S);
  return [
    center[0] + 1.3 * radius * Math.cos(a),
    center[1] + 0.35 * radius * Math.sin(2 * a),
    center[2] + 1.3 * radius * Math.sin(a),
  ];
}

/** Scratch answer of the fast query (one simulation runs at a time in the effect worker). */
const hit: NearestHit = { prim: -1, distance: Infinity, x: NaN, y: NaN, z: NaN };

export const createNearestSimulation = querySimulation('nearest-point', (scene, params, frame, record) => {
  const p = nearestProbe(scene.center, scene.radius, frame, placedPoint(params));
  const counters = { boxTests: 0, triangleTests: 0 };
  const t0 = performance.now();
  nearestPoint(scene.bvh, scene.mesh, p[0], p[1], p[2], hit, { counters });
  const ms = performance.now() - t0;
  const rec = record
    ? recordEvents((w) =>
        nearestPoint(scene.bvh, scene.mesh, p[0], p[1], p[2], { ...hit }, { recorder: nearestRecorder(w) }),
      )
    : { events: [], transfer: [] };
  const data = {
    probe: p,
    prim: hit.prim,
    distance: hit.distance,
    point: [hit.x, hit.y, hit.z],
    boxTests: counters.boxTests,
    triangleTests: counters.triangleTests,
    triangles: scene.triangles,
    nodes: scene.bvh.nodeCount,
    ms,
    events: rec.events,
  };
  return { data, transfer: rec.transfer };
});
