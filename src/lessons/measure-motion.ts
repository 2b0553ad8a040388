/**
 * The refit + rebuild lesson's measurements (lessons worker), with the core on the mesh of the step's scene and the
 * motions of the motion effect (src/effects/motion/deform.ts, same seeds and strengths as the breathing bunny's
 * simulation): the breathing twist for three seconds of frames, refitted every frame (the quality ratio, SAH cost
 * over the cost at the last build, as it climbs), rebuilt when the ratio passes a threshold (how many rebuilds),
 * refit and rebuild each timed (medians); and the same mesh torn into parts that drift apart, refitted only, where
 * the boxes balloon: the ratio and the box + triangle tests per ray of the refitted tree against a fresh build.
 */
import { buildBVH, closestHit, refit } from '../core';
import type { BVH, Mesh } from '../core/types';
import { driftApartAt, makeDriftApart, makeTwistBreathe, twistBreatheAt } from '../effects/motion/deform';
import { FRAME_RATE } from '../effects/types';
import type { Facts } from './facts';
import { sampleRays } from './measure';

const FRAMES = 90;
/** The threshold the lesson's policy step measures (the motion panel's default). */
export const LESSON_THRESHOLD = 1.3;
const REBUILD_ROUNDS = 5;
const RAYS = 500;
const DRIFT_TIMES = [1, 2, 4, 6];

function median(xs: number[]): number {
  const s = [...xs].sort((a, b) => a - b);
  const k = s.length >> 1;
  return s.length % 2 ? s[k] : 0.5 * (s[k - 1] + s[k]);
}

const build = (mesh: Mesh) => buildBVH(mesh, { strategy: 'sah-binned', bins: 16, maxLeafSize: 4 });

function testsPerRay(bvh: BVH, mesh: Mesh, rays: ReturnType<typeof sampleRays>): number {
  const hit = { t: Infinity, prim: -1, u: 0, v: 0 };
  const c = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
  for (const r of rays) closestHit(bvh, mesh, r, hit, { counters: c });
  return (c.boxTests + c.triangleTests) / rays.length;
}

export function motionFacts(source: Mesh, f: Facts): void {
  const n = source.indices ? source.indices.length / 3 : source.positions.length / 9;
  if (n === 0) return;
  // The breathing twist, as the motion effect runs it.
  const motion = makeTwistBreathe(source.positions, 2121, 2.0, 0.12);
  const mesh: Mesh = { positions: source.positions.slice(), indices: source.indices };
  const refitted = build(mesh);
  let policy = build(mesh);
  const refitMs: number[] = [];
  let worst = 1;
  let worstFrame = 0;
  let rebuilds = 0;
  let policyMax = 1;
  let ratio = 1;
  for (let k = 1; k <= FRAMES; k++) {
    twistBreatheAt(motion, k / FRAME_RATE, mesh.positions);
    const t0 = performance.now();
    ratio = refit(refitted, mesh).qualityRatio;
    refitMs.push(performance.now() - t0);
    if (ratio > worst) {
      worst = ratio;
      worstFrame = k;
    }
    const q = refit(policy, mesh).qualityRatio;
    if (q > LESSON_THRESHOLD) {
      policy = build(mesh);
      rebuilds++;
    } else policyMax = Math.max(policyMax, q);
  }
  const rebuildMs: number[] = [];
  for (let r = 0; r < REBUILD_ROUNDS; r++) {
    const t0 = performance.now();
    build(mesh);
    rebuildMs.push(performance.now() - t0);
  }
  f.motionFrames = FRAMES;
  f.motionSeconds = FRAMES / FRAME_RATE;
  f.refitMs = median(refitMs);
  f.rebuildMs = median(rebuildMs);
  f.rebuildOverRefit = f.rebuildMs / f.refitMs;
  f.refitWorstRatio = worst;
  f.refitWorstSecond = worstFrame / FRAME_RATE;
  f.refitFinalRatio = ratio;
  f.policyThreshold = LESSON_THRESHOLD;
  f.policyRebuilds = rebuilds;
  f.policyMaxRatio = policyMax;
  f.policyMsPerFrame = ((FRAMES - rebuilds) * f.refitMs + rebuilds * (f.refitMs + f.rebuildMs)) / FRAMES;
  // At the worst frame: the refitted tree against a fresh build, same rays.
  twistBreatheAt(motion, worstFrame / FRAME_RATE, mesh.positions);
  refit(refitted, mesh);
  const fresh = build(mesh);
  const rays = sampleRays(fresh, RAYS, 17);
  f.breatheTestsRefit = testsPerRay(refitted, mesh, rays);
  f.breatheTestsRebuilt = testsPerRay(fresh, mesh, rays);
  driftFacts(source, f);
}

/** Parts drifting apart, refitted only: the ratio over time and the cost per ray at the end against a rebuild. */
function driftFacts(source: Mesh, f: Facts): void {
  const drift = makeDriftApart(source, 99);
  const mesh: Mesh = { positions: drift.rest.slice(), indices: null };
  const tree = build(mesh);
  const ratios: number[] = [];
  for (const t of DRIFT_TIMES) {
    driftApartAt(drift, t, mesh.positions);
    ratios.push(refit(tree, mesh).qualityRatio);
  }
  [f.driftRatio1s, f.driftRatio2s, f.driftRatio4s, f.driftRatio6s] = ratios;
  const fresh = build(mesh);
  const rays = sampleRays(fresh, RAYS, 19);
  f.driftTestsRefit = testsPerRay(tree, mesh, rays);
  f.driftTestsRebuilt = testsPerRay(fresh, mesh, rays);
  f.driftTestsRatio = f.driftTestsRefit / f.driftTestsRebuilt;
}
