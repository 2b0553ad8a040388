/**
 * The LBVH lesson's measurements (lessons worker): the Morton codes, sorted order and splits of the scene on screen
 * seen from above (morton2d.ts; the flat scene's picture), and the LBVH build timed against binned SAH on the same
 * mesh, with both trees' SAH cost and box + triangle tests per ray over the same seeded rays, and each build's work
 * counted from the tree it made (build-work.ts: the same on every run, so the lesson judges on it). Timed figures are
 * medians of rounds run side by side in one worker, alternating which builder goes first: context, never judged.
 */
import { buildBVH, closestHit, computeMetrics } from '../core';
import { computePrimData } from '../core/build/common';
import type { BVH, Mesh, Strategy } from '../core/types';
import type { Facts } from './facts';
import { binnedBuildWork, lbvhBuildWork } from './build-work';
import { median, sampleRays } from './measure';
import { morton2D } from './morton2d';

/** Meshes up to this size get the Morton picture (codes, order and splits sent to the page). */
const MORTON_2D_MAX = 4096;

export function mortonFacts(mesh: Mesh, leafSize: number, f: Facts): void {
  const pd = computePrimData(mesh);
  if (pd.n === 0 || pd.n > MORTON_2D_MAX) return;
  const m = morton2D(Float32Array.from(pd.bounds), leafSize);
  f.mortonPoints = pd.n;
  f.mortonCells = 1024;
  const root = m.splits[0];
  if (root) {
    f.mortonRootBit = root.bit;
    f.mortonRootAxis = root.axis;
    f.mortonRootLeft = root.nLeft;
    f.mortonRootRight = root.count - root.nLeft;
    if (Number.isFinite(root.cut)) f.mortonRootCut = root.cut;
    f.mortonRootBalance = Math.abs(root.nLeft - (root.count - root.nLeft));
  }
  f.mortonSplits = m.splits.length;
  f.mortonEqualSplits = m.splits.filter((s) => s.bit < 0).length;
  f.mortonDepth = m.splits.reduce((d, s) => Math.max(d, s.depth + 1), 0);
  f.morton = {
    centroids: Array.from(m.centroids),
    codes: Array.from(m.codes),
    order: Array.from(m.order),
    splits: m.splits.map((s) => ({
      depth: s.depth,
      first: s.first,
      count: s.count,
      nLeft: s.nLeft,
      bit: s.bit,
      axis: s.axis,
      cut: s.cut,
      region: s.region,
    })),
  };
}

const LEAF = 4;
const BINS = 16;
const ROUNDS = 7;
const RAYS = 2000;

export function lbvhBuildFacts(mesh: Mesh, f: Facts): void {
  const build = (strategy: Strategy) => buildBVH(mesh, { strategy, bins: BINS, maxLeafSize: LEAF });
  // Warm both builders (JIT) before timing.
  build('lbvh');
  build('sah-binned');
  const lbvhMs: number[] = [];
  const binnedMs: number[] = [];
  let lbvh: BVH | null = null;
  let binned: BVH | null = null;
  const time = (strategy: Strategy) => {
    const t0 = performance.now();
    const bvh = build(strategy);
    const ms = performance.now() - t0;
    return { bvh, ms };
  };
  for (let r = 0; r < ROUNDS; r++) {
    const order: Strategy[] = r % 2 === 0 ? ['lbvh', 'sah-binned'] : ['sah-binned', 'lbvh'];
    for (const s of order) {
      const t = time(s);
      if (s === 'lbvh') {
        lbvhMs.push(t.ms);
        lbvh = t.bvh;
      } else {
        binnedMs.push(t.ms);
        binned = t.bvh;
      }
    }
  }
  const a = lbvh!;
  const b = binned!;
  f.lbvhBuildMs = median(lbvhMs);
  f.binnedBuildMs = median(binnedMs);
  f.lbvhBuildLo = Math.min(...lbvhMs);
  f.lbvhBuildHi = Math.max(...lbvhMs);
  f.binnedBuildLo = Math.min(...binnedMs);
  f.binnedBuildHi = Math.max(...binnedMs);
  f.lbvhRounds = ROUNDS;
  if (f.lbvhBuildMs > 0) f.lbvhBuildSpeedup = f.binnedBuildMs / f.lbvhBuildMs;
  // Each round's two builds ran back to back, so their ratio is the side-by-side figure; its range is the spread.
  const speedups = lbvhMs.map((ms, r) => binnedMs[r] / ms);
  f.lbvhBuildSpeedupLo = Math.min(...speedups);
  f.lbvhBuildSpeedupHi = Math.max(...speedups);
  f.lbvhBuildWork = lbvhBuildWork(a);
  f.binnedBuildWork = binnedBuildWork(b, BINS);
  f.lbvhWorkRatio = f.binnedBuildWork / f.lbvhBuildWork;
  f.lbvhSah = computeMetrics(a).sahCost;
  f.binnedSah = computeMetrics(b).sahCost;
  f.lbvhSahLoss = 100 * (f.lbvhSah / f.binnedSah - 1);
  const rays = sampleRays(b, RAYS, 13);
  const hit = { t: Infinity, prim: -1, u: 0, v: 0 };
  const count = (bvh: BVH) => {
    const c = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
    for (let i = 0; i < rays.length; i++) closestHit(bvh, mesh, rays[i], hit, { counters: c });
    return (c.boxTests + c.triangleTests) / rays.length;
  };
  f.lbvhTestRays = rays.length;
  f.lbvhTestsPerRay = count(a);
  f.binnedTestsPerRay = count(b);
  f.lbvhTestsRatio = f.lbvhTestsPerRay / f.binnedTestsPerRay;
}
