/**
 * The culling effect's simulation (effect worker): a second camera circles the scene's mesh looking at its centre
 * (or stands where the learner put its eye), and each frame its frustum's six planes cull the scene's tree
 * (core/query/cull.ts): subtrees wholly inside are accepted unopened, wholly outside one plane rejected, straddling
 * ones opened. Sends the planes, the frustum's corners (to draw it), each node's verdict, the visible triangles and
 * the counts; record() adds the query's step events and the tree's leaf order (which triangles each step decides,
 * so the page marks the kept ones step by step). Everything per frame is in transferred buffers.
 */
import { subtreeFirstSlots } from '../../app/proximity-timeline';
import { CULL_INSIDE, CULL_OUTSIDE, type CullRecorder } from '../../core/record/query-recorders';
import { frustumCull, frustumPlanesFromMatrix, type CullCounters } from '../../core/query/cull';
import { cullRecorder } from '../../worker/proximity-events';
import { FRAME_RATE } from '../types';
import { placedPoint, querySimulation, recordEvents, type Vec3 } from '../query/sim-common';

/** Seconds for the second camera to circle the mesh once. */
export const CULL_PERIOD_S = 12;
/** The second camera's vertical field of view (degrees) and aspect ratio. */
export const CULL_FOV_DEG = 30;
export const CULL_ASPECT = 4 / 3;

export interface FrustumCamera {
  eye: Vec3;
  target: Vec3;
  near: number;
  far: number;
}

/** The second camera at `frame`: its eye on a circle around the mesh (or at `placed`), looking at the centre. */
export function cullCamera(center: Vec3, radius: number, frame: number, placed: Vec3 | null): FrustumCamera {
  const a = 0.6 + (2 * Math.PI * frame) / (FRAME_RATE * CULL_PERIOD_S);
  const d = 2.2 * radius;
  const eye: Vec3 = placed ?? [center[0] + d * Math.cos(a), center[1] + 0.5 * radius, center[2] + d * Math.sin(a)];
  const dist = Math.hypot(eye[0] - center[0], eye[1] - center[1], eye[2] - center[2]);
  // The far plane cuts through the mesh, so some boxes fall outside it as well as outside the sides.
  return { eye, target: center, near: Math.max(0.05 * radius, dist - 1.5 * radius), far: dist + 0.3 * radius };
}

/** The camera's axes: right x, up y, and z pointing back from the target to the eye (unit vectors). */
function axes(c: FrustumCamera): { x: Vec3; y: Vec3; z: Vec3 } {
  let z: Vec3 = [c.eye[0] - c.target[0], c.eye[1] - c.target[1], c.eye[2] - c.target[2]];
  const zl = Math.hypot(...z);
  if (!(zl > 0)) throw new Error('the second camera is at the point it looks at');
  z = z.map((v) => v / zl) as Vec3;
  // up = (0, 1, 0) unless the camera looks straight up or down.
  const up: Vec3 = Math.abs(z[1]) > 0.999 ? [0, 0, 1] : [0, 1, 0];
  let x: Vec3 = [up[1] * z[2] - up[2] * z[1], up[2] * z[0] - up[0] * z[2], up[0] * z[1] - up[1] * z[0]];
  const xl = Math.hypot(...x);
  x = x.map((v) => v / xl) as Vec3;
  const y: Vec3 = [z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]];
  return { x, y, z };
}

/** The projection-view matrix of the camera (column-major 4x4, OpenGL clip space, as three.js makes it). */
export function cullMatrix(c: FrustumCamera): Float64Array {
  const { x, y, z } = axes(c);
  const e = c.eye;
  const dot = (a: Vec3, b: Vec3) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  // View rows: x, y, z with translation -axis . eye.
  const view = [
    [x[0], x[1], x[2], -dot(x, e)],
    [y[0], y[1], y[2], -dot(y, e)],
    [z[0], z[1], z[2], -dot(z, e)],
    [0, 0, 0, 1],
  ];
  const f = 1 / Math.tan((CULL_FOV_DEG * Math.PI) / 360);
  const { near: n, far: fa } = c;
  const proj = [
    [f / CULL_ASPECT, 0, 0, 0],
    [0, f, 0, 0],
    [0, 0, (fa + n) / (n - fa), (2 * fa * n) / (n - fa)],
    [0, 0, -1, 0],
  ];
  const m = new Float64Array(16);
  for (let r = 0; r < 4; r++)
    for (let col = 0; col < 4; col++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += proj[r][k] * view[k][col];
      m[4 * col + r] = s;
    }
  return m;
}

/** The frustum's 8 corners (near then far; each: left-bottom, right-bottom, right-top, left-top), 24 numbers. */
export function frustumCorners(c: FrustumCamera): Float64Array {
  const { x, y, z } = axes(c);
  const tan = Math.tan((CULL_FOV_DEG * Math.PI) / 360);
  const out = new Float64Array(24);
  let k = 0;
  for (const d of [c.near, c.far]) {
    const h = d * tan;
    const w = h * CULL_ASPECT;
    for (const [sx, sy] of [
      [-1, -1],
      [1, -1],
      [1, 1],
      [-1, 1],
    ]) {
      for (let i = 0; i < 3; i++) out[k++] = c.eye[i] - z[i] * d + x[i] * sx * w + y[i] * sy * h;
    }
  }
  return out;
}

/** Verdict marks per node (1 inside, 2 outside, 3 straddling; 0 untested), written by a recorder with no events. */
function verdictRecorder(marks: Uint8Array): CullRecorder {
  return {
    nodeClassified: (node, _parent, verdict) => {
      marks[node] = verdict === CULL_INSIDE ? 1 : verdict === CULL_OUTSIDE ? 2 : 3;
    },
    triangleTested: () => {},
    done: () => {},
  };
}

export const createCullingSimulation = querySimulation('culling', (scene, params, frame, record) => {
  const cam = cullCamera(scene.center, scene.radius, frame, placedPoint(params));
  const planes = frustumPlanesFromMatrix(cullMatrix(cam));
  const corners = frustumCorners(cam);
  const verdicts = new Uint8Array(scene.bvh.nodeCount);
  const counters: CullCounters = { nodesClassified: 0, trianglesTested: 0, trianglesAccepted: 0 };
  const t0 = performance.now();
  const visible = frustumCull(scene.bvh, scene.mesh, planes, { counters });
  const ms = performance.now() - t0;
  frustumCull(scene.bvh, scene.mesh, planes, { recorder: verdictRecorder(verdicts) });
  const rec = record
    ? recordEvents((w) => frustumCull(scene.bvh, scene.mesh, planes, { recorder: cullRecorder(w) }))
    : { events: [], transfer: [] };
  const prims = record ? scene.bvh.primIndices.slice() : null;
  const first = record ? subtreeFirstSlots(scene.bvh.u32, scene.bvh.nodeCount) : null;
  const data = {
    planes,
    corners,
    eye: cam.eye,
    verdicts,
    visible,
    visibleCount: visible.length,
    nodesClassified: counters.nodesClassified,
    trianglesTested: counters.trianglesTested,
    trianglesAccepted: counters.trianglesAccepted,
    triangles: scene.triangles,
    ms,
    events: rec.events,
    leaves: prims && first ? { prims, first } : null,
  };
  return {
    data,
    transfer: [
      planes.buffer,
      corners.buffer,
      verdicts.buffer,
      visible.buffer,
      ...rec.transfer,
      ...(prims && first ? [prims.buffer, first.buffer] : []),
    ],
  };
});
