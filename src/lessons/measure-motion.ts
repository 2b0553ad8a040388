/**
 * The refit + rebuild lesson's measurements (lessons worker), with the core on the mesh of the step's scene and the
 * motions of the motion effect (src/effects/motion/deform.ts, same seeds and strengths as the breathing bunny's
 * simulation): the breathing twist for three seconds of frames, refitted every frame (the quality ratio, SAH cost
 * over the cost at the last build, as it climbs), rebuilt when the ratio passes a threshold (how many rebuilds),
 * with the state's threshold (the motion panel's slider), the work of one refit and one rebuild counted from the tree
 * (build-work.ts: what the lesson judges on), both timed side by side round by round as context (medians and
 * spread), and the tests per ray of the refitted tree against a fresh build at the worst frame. (Parts drifting
 * apart: measure-pitfalls.ts.)
 */
import { buildBVH, closestHit, refit } from '../core';
import type { BVH, Mesh } from '../core/types';
import { makeTwistBreathe, twistBreatheAt } from '../effects/motion/deform';
import { FRAME_RATE } from '../effects/types';
import { binnedBuildWork, refitWork } from './build-work';
import type { Facts } from './facts';
import { median, sampleRays } from './measure';

export const FRAMES = 60;
/** The breathing bunny's twist as the motion effect runs it (src/effects/motion/motion-sim.ts): seed, twist, breathe. */
export const BREATHE = [2121, 2.0, 0.12] as const;
/** The threshold measured when the state names none (the motion panel's default). */
export const DEFAULT_THRESHOLD = 1.3;
const REBUILD_ROUNDS = 5;
const RAYS = 500;

const BINS = 16;
const build = (mesh: Mesh) => buildBVH(mesh, { strategy: 'sah-binned', bins: BINS, maxLeafSize: 4 });

function testsPerRay(bvh: BVH, mesh: Mesh, rays: ReturnType<typeof sampleRays>): number {
  const hit = { t: Infinity, prim: -1, u: 0, v: 0 };
  const c = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
  for (const r of rays) closestHit(bvh, mesh, r, hit, { counters: c });
  return (c.boxTests + c.triangleTests) / rays.length;
}

export function motionFacts(source: Mesh, threshold: number | undefined, f: Facts): void {
  const limit = threshold ?? DEFAULT_THRESHOLD;
  const n = source.indices ? source.indices.length / 3 : source.positions.length / 9;
  if (n === 0) return;
  // The breathing twist, as the motion effect runs it.
  const motion = makeTwistBreathe(source.positions, ...BREATHE);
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
    if (q > limit) {
      policy = build(mesh);
      rebuilds++;
    } else policyMax = Math.max(policyMax, q);
  }
  // Rebuild and refit of the last frame timed side by side, round by round (load moves both alike), and their work
  // counted on that frame's tree.
  const rebuildMs: number[] = [];
  const sideRefitMs: number[] = [];
  let rebuilt = refitted;
  for (let r = 0; r < REBUILD_ROUNDS; r++) {
    let t0 = performance.now();
    rebuilt = build(mesh);
    rebuildMs.push(performance.now() - t0);
    t0 = performance.now();
    refit(rebuilt, mesh);
    sideRefitMs.push(performance.now() - t0);
  }
  f.motionRefitWork = refitWork(rebuilt);
  f.motionRebuildWork = binnedBuildWork(rebuilt, BINS);
  f.rebuildOverRefitWork = f.motionRebuildWork / f.motionRefitWork;
  f.motionRebuildRounds = REBUILD_ROUNDS;
  f.rebuildMsLo = Math.min(...rebuildMs);
  f.rebuildMsHi = Math.max(...rebuildMs);
  f.refitMsLo = Math.min(...refitMs);
  f.refitMsHi = Math.max(...refitMs);
  const sideRatios = rebuildMs.map((ms, r) => ms / sideRefitMs[r]);
  f.rebuildOverRefitLo = Math.min(...sideRatios);
  f.rebuildOverRefitHi = Math.max(...sideRatios);
  f.motionFrames = FRAMES;
  f.motionSeconds = FRAMES / FRAME_RATE;
  f.refitMs = median(refitMs);
  f.rebuildMs = median(rebuildMs);
  f.rebuildOverRefit = f.rebuildMs / f.refitMs;
  f.refitWorstRatio = worst;
  f.refitWorstSecond = worstFrame / FRAME_RATE;
  f.refitFinalRatio = ratio;
  f.policyThreshold = limit;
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
}
