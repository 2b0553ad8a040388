/**
 * The two-level BVH lesson's measurements (lessons worker), with the TS core, on the instance scene the page shows
 * (`instances-tumble`, src/effects/instances/tumble-scene.ts: its meshes, its BLAS builds, its tumble) at the frame
 * on screen:
 *  - one BLAS per distinct mesh, in object space, each built with the scene's own BLAS build and timed;
 *  - the scene at that frame (the instances' transforms from the tumble) and its TLAS over the instances' world boxes;
 *  - "an instance moved": the TLAS rebuilt for the frame against one flat BVH over every world triangle (flattening
 *    included: the world triangles change when instances move), timed side by side in the same rounds, medians with
 *    the spread;
 *  - memory of both (node and index bytes; the world triangles the flat tree needs against the object-space meshes
 *    and the transforms);
 *  - the same seeded world rays through both trees: tests per ray, and whether both find the same hits.
 */
import { buildBVH, closestHit, computeMetrics } from '../core';
import { DEFAULT_BINS } from '../core/build/common';
import { flattenInstances, setInstanceTransforms } from '../core/instances';
import type { BVH, Mesh } from '../core/types';
import { closestHitInstances } from '../core/query/instances';
import { FRAME_RATE } from '../effects/types';
import { TUMBLE_MESH_NAMES, tumbleBlases, tumbleBlasOf, tumbleSceneAt } from '../effects/instances/tumble-scene';
import type { Facts, FactName } from './facts';
import { binnedBuildWork } from './build-work';
import { median, sampleRays } from './measure';
import type { SceneFrame } from './measure-beyond';

/** Rounds of the side-by-side timing (each: the TLAS rebuilt TLAS_REPEATS times, then one flat rebuild). */
export const INSTANCE_ROUNDS = 3;
/** A TLAS over a thousand boxes takes a few ms, near a browser's timer resolution: each round repeats it. */
const TLAS_REPEATS = 10;
export const INSTANCE_RAYS = 400;
/** Seed of the world rays (sampleRays over the flat tree's box, aimed at instances' world boxes). */
export const INSTANCE_RAY_SEED = 29;

const MESH_FACTS: Record<
  (typeof TUMBLE_MESH_NAMES)[number],
  { tris: FactName; nodes: FactName; ms: FactName; count: FactName }
> = {
  rock: { tris: 'rockTriangles', nodes: 'rockNodes', ms: 'rockBuildMs', count: 'rockInstances' },
  teapot: { tris: 'teapotTriangles', nodes: 'teapotNodes', ms: 'teapotBuildMs', count: 'teapotInstances' },
  bunny: { tris: 'bunnyTriangles', nodes: 'bunnyNodes', ms: 'bunnyBuildMs', count: 'bunnyInstances' },
};

const treeBytes = (b: BVH) => b.buffer.byteLength + b.primIndices.byteLength;

/**
 * The world rays of the lesson at this scene: seeded rays from a sphere around the flat tree's box, each aimed at a
 * point of one instance's world box (instance k mod count), so most of them hit.
 */
export function instanceRays(flat: BVH, worldBoxes: Float32Array, count: number) {
  const rays = sampleRays(flat, INSTANCE_RAYS, INSTANCE_RAY_SEED);
  rays.forEach((ray, k) => {
    const i = (k * 7919) % count;
    const b = worldBoxes.subarray(6 * i, 6 * i + 6);
    const u = ((k * 0.618034) % 1) - 0.5;
    ray.dx = 0.5 * (b[0] + b[3]) + 0.5 * u * (b[3] - b[0]) - ray.ox;
    ray.dy = 0.5 * (b[1] + b[4]) + 0.5 * u * (b[4] - b[1]) - ray.oy;
    ray.dz = 0.5 * (b[2] + b[5]) - ray.oz;
  });
  return rays;
}

/** The facts of the two-level lesson on the instance scene's meshes (tumbleMeshes()) at the frame shown. */
export function instanceFacts(meshes: Mesh[], at: SceneFrame, f: Facts): void {
  const blases = meshes.map((mesh, k) => {
    const t0 = performance.now();
    const blas = tumbleBlases([mesh])[0];
    const ms = performance.now() - t0;
    const names = MESH_FACTS[TUMBLE_MESH_NAMES[k]];
    f[names.tris] = blas.bvh.triangleCount;
    f[names.nodes] = blas.bvh.nodeCount;
    f[names.ms] = ms;
    return { blas, ms };
  });
  const time = at.frame / FRAME_RATE;
  const t0 = performance.now();
  const { scene, transforms } = tumbleSceneAt(
    blases.map((b) => b.blas),
    time,
  );
  const firstMs = performance.now() - t0;
  const blasOf = tumbleBlasOf(scene.count);
  TUMBLE_MESH_NAMES.forEach((name, k) => {
    let n = 0;
    for (let i = 0; i < blasOf.length; i++) if (blasOf[i] === k) n++;
    f[MESH_FACTS[name].count] = n;
  });
  // Side by side: each round rebuilds the TLAS for this frame's transforms, then the flat tree over the world
  // triangles at this frame (flattened again: moving instances move their world triangles).
  const tlasMs: number[] = [];
  const flatMs: number[] = [];
  let flat: Mesh | null = null;
  let flatBvh: BVH | null = null;
  for (let r = 0; r < INSTANCE_ROUNDS; r++) {
    const s0 = performance.now();
    for (let k = 0; k < TLAS_REPEATS; k++) setInstanceTransforms(scene, transforms);
    tlasMs.push((performance.now() - s0) / TLAS_REPEATS);
    const f0 = performance.now();
    flat = flattenInstances(scene);
    flatBvh = buildBVH(flat, { strategy: 'sah-binned', maxLeafSize: 4 });
    flatMs.push(performance.now() - f0);
  }
  if (!flat || !flatBvh) return;
  f.instanceCount = scene.count;
  f.blasCount = blases.length;
  f.blasBuildMs = blases.reduce((s, b) => s + b.ms, 0);
  f.blasNodes = blases.reduce((s, b) => s + b.blas.bvh.nodeCount, 0);
  f.blasTriangles = blases.reduce((s, b) => s + b.blas.bvh.triangleCount, 0);
  f.instancedTriangles = flatBvh.triangleCount;
  f.tlasFirstMs = firstMs;
  f.tlasBuildMs = median(tlasMs);
  f.tlasBuildLo = Math.min(...tlasMs);
  f.tlasBuildHi = Math.max(...tlasMs);
  f.flatBuildMs = median(flatMs);
  f.flatBuildLo = Math.min(...flatMs);
  f.flatBuildHi = Math.max(...flatMs);
  f.flatBuildFirstMs = flatMs[0];
  f.tlasRounds = INSTANCE_ROUNDS;
  f.flatOverTlas = f.flatBuildMs / f.tlasBuildMs;
  // What the question is judged on: the work counted from the two trees (build-work.ts), the same on every run where
  // the timed ratio moves with the machine's load. The TLAS rebuild reads each instance once (its world box from its
  // transform) and bins those boxes; the flat rebuild transforms every world triangle once and bins them.
  f.tlasRebuildWork = scene.count + binnedBuildWork(scene.tlas, DEFAULT_BINS);
  f.flatRebuildWork = flatBvh.triangleCount + binnedBuildWork(flatBvh, DEFAULT_BINS);
  f.flatOverTlasWork = f.flatRebuildWork / f.tlasRebuildWork;
  f.tlasNodes = scene.tlas.nodeCount;
  f.tlasSah = computeMetrics(scene.tlas).sahCost;
  f.flatNodes = flatBvh.nodeCount;
  const blasBytes = blases.reduce((s, b) => s + treeBytes(b.blas.bvh), 0);
  f.twoLevelKB = (treeBytes(scene.tlas) + blasBytes) / 1024;
  f.flatKB = treeBytes(flatBvh) / 1024;
  f.flatOverTwoLevelBytes = treeBytes(flatBvh) / (treeBytes(scene.tlas) + blasBytes);
  // What each needs besides its nodes: the world triangles, against the meshes in object space and the transforms.
  f.worldTrianglesMB = (flat.positions.byteLength + (flat.indices?.byteLength ?? 0)) / 1e6;
  f.objectMeshesKB =
    meshes.reduce((s, m) => s + m.positions.byteLength + (m.indices?.byteLength ?? 0), 0) / 1024 +
    scene.transforms.byteLength / 1024;
  // The same world rays through both trees.
  const rays = instanceRays(flatBvh, scene.worldBoxes, scene.count);
  const ih = { t: Infinity, prim: -1, instance: -1, u: 0, v: 0 };
  const fh = { t: Infinity, prim: -1, u: 0, v: 0 };
  const ic = { boxTests: 0, triangleTests: 0, nodesVisited: 0, instanceTests: 0 };
  const fc = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
  // First flat triangle of each instance (flattenInstances writes instances in order, each mesh's triangles in order).
  const firstTri = new Uint32Array(scene.count);
  for (let i = 1; i < scene.count; i++)
    firstTri[i] = firstTri[i - 1] + scene.blases[scene.blasOf[i - 1]].bvh.triangleCount;
  let same = 0;
  let hits = 0;
  for (const ray of rays) {
    closestHitInstances(scene, ray, ih, { counters: ic });
    closestHit(flatBvh, flat, ray, fh, { counters: fc });
    if (fh.prim >= 0) hits++;
    const agree =
      ih.prim < 0
        ? fh.prim < 0
        : fh.prim >= 0 &&
          (fh.prim === firstTri[ih.instance] + ih.prim || Math.abs(fh.t - ih.t) <= 1e-5 * Math.max(1, Math.abs(fh.t)));
    if (agree) same++;
  }
  f.instanceRays = rays.length;
  f.instanceRayHits = hits;
  f.instanceSameHits = same;
  f.twoLevelTestsPerRay = (ic.boxTests + ic.triangleTests) / rays.length;
  f.flatTestsPerRay = (fc.boxTests + fc.triangleTests) / rays.length;
  f.instancesEnteredPerRay = ic.instanceTests / rays.length;
}
