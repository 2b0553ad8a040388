/**
 * The two-level BVH lesson's measurements (lessons worker), with the core: the step's mesh as the one BLAS (built
 * once, in object space), placed INSTANCES times by the instance effect's tumbling motion (src/effects/instances/
 * tumble.ts), a TLAS over the instances' world boxes rebuilt for each of FRAMES frames (timed, median), against one
 * flat BVH over every instance's world triangles (what moving any instance would cost without two levels, timed
 * once: it is large). The same seeded rays through both: tests per ray, and whether they find the same hits.
 */
import { buildBVH, closestHit, closestHitInstances, computeMetrics } from '../core';
import { createInstanceScene, flattenInstances, setInstanceTransforms } from '../core/instances';
import type { Mesh } from '../core/types';
import { makeTumble, tumbleAt } from '../effects/instances/tumble';
import type { Facts } from './facts';
import { median, sampleRays } from './measure';

export const INSTANCES = 8;
const FRAMES = 15;
const RAYS = 400;
const REPEATS = 50;

export function instanceFacts(mesh: Mesh, f: Facts): void {
  const t0 = performance.now();
  const blas = buildBVH(mesh, { strategy: 'sah-binned', bins: 16, maxLeafSize: 4 });
  const blasMs = performance.now() - t0;
  const r = blas.f32;
  const size = 0.5 * Math.max(r[3] - r[0], r[4] - r[1], r[5] - r[2]);
  // Spread so the instances rarely overlap: about four mesh sizes apart.
  const tumble = makeTumble(INSTANCES, 23, 4 * size * Math.cbrt(INSTANCES), 1);
  const xf = new Float64Array(12 * INSTANCES);
  tumbleAt(tumble, 0, xf);
  const scene = createInstanceScene([{ bvh: blas, mesh }], new Uint32Array(INSTANCES), xf);
  const tlasMs: number[] = [];
  // A TLAS over a few boxes takes microseconds, below a browser's timer resolution: each frame's rebuild is
  // repeated REPEATS times and the time divided.
  for (let k = 1; k <= FRAMES; k++) {
    tumbleAt(tumble, k / 30, xf);
    const s0 = performance.now();
    for (let r = 0; r < REPEATS; r++) setInstanceTransforms(scene, xf);
    tlasMs.push((performance.now() - s0) / REPEATS);
  }
  const flat = flattenInstances(scene);
  const f0 = performance.now();
  const flatBvh = buildBVH(flat, { strategy: 'sah-binned', bins: 16, maxLeafSize: 4 });
  const flatMs = performance.now() - f0;
  f.instanceCount = INSTANCES;
  f.blasTriangles = blas.triangleCount;
  f.instancedTriangles = flatBvh.triangleCount;
  f.blasBuildMs = blasMs;
  f.tlasBuildMs = median(tlasMs);
  f.tlasFrames = FRAMES;
  f.flatBuildMs = flatMs;
  f.flatOverTlas = flatMs / f.tlasBuildMs;
  f.tlasNodes = scene.tlas.nodeCount;
  f.blasNodes = blas.nodeCount;
  f.flatNodes = flatBvh.nodeCount;
  f.twoLevelKB = (scene.tlas.buffer.byteLength + blas.buffer.byteLength) / 1024;
  f.flatKB = flatBvh.buffer.byteLength / 1024;
  // The same world rays through both: tests per ray and agreement of the hits (same instance triangle, same t).
  // Each ray starts on the sphere sampleRays uses and aims at a point in one instance's world box, so most hit.
  const rays = sampleRays(flatBvh, RAYS, 29);
  rays.forEach((ray, k) => {
    const b = scene.worldBoxes.subarray(6 * (k % INSTANCES), 6 * (k % INSTANCES) + 6);
    const u = ((k * 0.618034) % 1) - 0.5;
    const tx = 0.5 * (b[0] + b[3]) + 0.5 * u * (b[3] - b[0]);
    const ty = 0.5 * (b[1] + b[4]) + 0.5 * u * (b[4] - b[1]);
    const tz = 0.5 * (b[2] + b[5]);
    ray.dx = tx - ray.ox;
    ray.dy = ty - ray.oy;
    ray.dz = tz - ray.oz;
  });
  const ih = { t: Infinity, prim: -1, instance: -1, u: 0, v: 0 };
  const fh = { t: Infinity, prim: -1, u: 0, v: 0 };
  const ic = { boxTests: 0, triangleTests: 0, nodesVisited: 0, instanceTests: 0 };
  const fc = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
  let same = 0;
  let hits = 0;
  const per = blas.triangleCount;
  for (const ray of rays) {
    closestHitInstances(scene, ray, ih, { counters: ic });
    closestHit(flatBvh, flat, ray, fh, { counters: fc });
    if (fh.prim >= 0) hits++;
    const agree =
      ih.prim < 0
        ? fh.prim < 0
        : fh.prim === ih.instance * per + ih.prim || Math.abs(fh.t - ih.t) <= 1e-5 * Math.max(1, Math.abs(fh.t));
    if (agree) same++;
  }
  f.instanceRays = rays.length;
  f.instanceRayHits = hits;
  f.instanceSameHits = same;
  f.twoLevelTestsPerRay = (ic.boxTests + ic.triangleTests) / rays.length;
  f.flatTestsPerRay = (fc.boxTests + fc.triangleTests) / rays.length;
  f.instancesEnteredPerRay = ic.instanceTests / rays.length;
  f.tlasSah = computeMetrics(scene.tlas).sahCost;
}
