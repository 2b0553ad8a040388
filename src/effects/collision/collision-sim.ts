/**
 * The collision effect's simulation (effect worker): mesh B, a copy of the scene's mesh, moves through mesh A (the
 * scene's) on a path, turning as it goes, or sits where the learner dragged its centre. Each frame runs the
 * BVH-vs-BVH query (core/query/collide.ts) with both trees the scene's own (B's is A's tree under B's transform), and
 * sends B's transform, B's boxes carried into A's space, the intersecting triangle pairs and the counts; record()
 * adds the query's step events. Everything per frame is in transferred buffers.
 */
import { collide } from '../../core/query/collide';
import type { BVH } from '../../core/types';
import { collideRecorder } from '../../worker/proximity-events';
import { FRAME_RATE } from '../types';
import { placedPoint, querySimulation, recordEvents, type Vec3 } from '../query/sim-common';

/** Seconds for B to pass through A and back. */
export const COLLISION_PERIOD_S = 8;

/**
 * B's placement at `frame`: rotated about the vertical axis through its centre by an angle that grows with time, its
 * centre at `placed` or on the path (a swing along x through A's centre, a little up and down). Row-major 3x4.
 */
export function collisionTransform(center: Vec3, radius: number, frame: number, placed: Vec3 | null): Float64Array {
  const t = frame / FRAME_RATE;
  const w = (2 * Math.PI) / COLLISION_PERIOD_S;
  // At frame 0 B's centre is 1.1 radii from A's: the two overlap in part.
  const phase = Math.acos(0.5);
  const p: Vec3 = placed ?? [
    center[0] + 2.2 * radius * Math.cos(w * t + phase),
    center[1] + 0.15 * radius * Math.sin(2 * w * t),
    center[2],
  ];
  const a = 0.5 + 0.4 * t;
  const c = Math.cos(a);
  const s = Math.sin(a);
  // x' = R (x - center) + p, with R the rotation about y.
  const r = [c, 0, s, 0, 1, 0, -s, 0, c];
  const out = new Float64Array(12);
  for (let i = 0; i < 3; i++) {
    out[4 * i] = r[3 * i];
    out[4 * i + 1] = r[3 * i + 1];
    out[4 * i + 2] = r[3 * i + 2];
    out[4 * i + 3] = p[i] - (r[3 * i] * center[0] + r[3 * i + 1] * center[1] + r[3 * i + 2] * center[2]);
  }
  return out;
}

/** Each node's box of `bvh` under `t`, as the axis-aligned box around the transformed box (6 floats per node id). */
export function transformedBoxes(bvh: BVH, t: ArrayLike<number>): Float32Array {
  const n = bvh.nodeCount;
  const f = bvh.f32;
  const out = new Float32Array(6 * n);
  for (let k = 0; k < n; k++) {
    const o = 8 * k;
    for (let i = 0; i < 3; i++) {
      let lo = t[4 * i + 3];
      let hi = lo;
      for (let j = 0; j < 3; j++) {
        const m = t[4 * i + j];
        const e = m * f[o + j];
        const g = m * f[o + 3 + j];
        lo += Math.min(e, g);
        hi += Math.max(e, g);
      }
      out[6 * k + i] = Math.fround(lo);
      out[6 * k + 3 + i] = Math.fround(hi);
    }
  }
  return out;
}

export const createCollisionSimulation = querySimulation('collision', (scene, params, frame, record) => {
  const placed = placedPoint(params);
  const transform = collisionTransform(scene.center, scene.radius, frame, placed);
  const counters = { boxPairTests: 0, trianglePairTests: 0 };
  const t0 = performance.now();
  const pairs = collide(scene.bvh, scene.mesh, scene.bvh, scene.mesh, transform, { counters });
  const ms = performance.now() - t0;
  const boxesB = transformedBoxes(scene.bvh, transform);
  const rec = record
    ? recordEvents((w) =>
        collide(scene.bvh, scene.mesh, scene.bvh, scene.mesh, transform, { recorder: collideRecorder(w) }),
      )
    : { events: [], transfer: [] };
  const data = {
    transform,
    boxesB,
    pairs,
    pairCount: pairs.length / 2,
    boxPairTests: counters.boxPairTests,
    trianglePairTests: counters.trianglePairTests,
    trianglesA: scene.triangles,
    trianglesB: scene.triangles,
    // B's centre in A's space (where its drag handle is): T applied to the mesh's centre.
    centerB: [0, 1, 2].map(
      (i) =>
        transform[4 * i] * scene.center[0] +
        transform[4 * i + 1] * scene.center[1] +
        transform[4 * i + 2] * scene.center[2] +
        transform[4 * i + 3],
    ),
    ms,
    events: rec.events,
  };
  return { data, transfer: [transform.buffer, boxesB.buffer, pairs.buffer, ...rec.transfer] };
});
