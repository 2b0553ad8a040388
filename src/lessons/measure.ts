/**
 * Measures the live facts of a lesson state (facts.ts) on a mesh with the TS core: the tree the page draws for the
 * step (same scene, strategy, bins and leaf size; the WASM builders mirror the TS ones node for node), the step's
 * ray through it with the recorded traversal (and its teaching variants), and, when a step asks, the timed
 * measurements: ns per brute-force test, the root SAH curves, builds timed with their SAH cost, SAH vs median trace
 * speed (in the TS core and, when the lessons worker has it, in the WASM core). Runs in the lessons worker (facts.worker.ts) and in the unit tests; never on the page's main thread.
 * Timed figures are medians of several rounds, measured side by side in one run.
 */
import { buildBVH, bruteForceClosestHit, closestHit, computeMetrics } from '../core';
import { computePrimData } from '../core/build/common';
import { CountingRecorder } from '../core/record/counting';
import { PRUNE_MISSED } from '../core/record/recorder';
import { recordTraversal } from '../core/record/traverse';
import type { BVH, Mesh, Strategy, TriangleTest } from '../core/types';
import type { Ray } from '../core/query/traverse';
import type { Facts, MeasureKind } from './facts';
import { slabIntervals, slabTrace } from './slab';
import { bestSweepAxis, sahCurveBinned, sahCurveNaive, sahCurveSweep } from './sah';
import {
  costFacts,
  driftFacts,
  edgeFacts,
  fanFacts,
  nearestFacts,
  overlapFacts,
  referenceFacts,
  SAMPLE_RAYS,
  stackFacts,
  wideFacts,
} from './measure-pitfalls';
import type { LessonRay, MotionStepState } from './types';
import { lbvhBuildFacts, mortonFacts } from './measure-lbvh';
import { structureFacts } from './measure-structures';
import { motionFacts } from './measure-motion';
import { instanceFacts } from './measure-instances';
import { collisionFacts, cullingFacts, probeFacts, type SceneFrame } from './measure-beyond';
import type { WasmCore } from '../wasm/wasm-core';

export interface FactsRequest {
  strategy: Strategy;
  bins: number;
  leafSize: number;
  ray: LessonRay | null;
  measure: MeasureKind[];
  /** A moving scene's frame and policy (mode 'motion'): the drift facts are measured at that frame. */
  motion?: MotionStepState | null;
  /**
   * A query or instance scene's frame (modes collide, cull, nearest, instances): the frame shown and the point the
   * learner placed; the beyond-rays and two-level facts are measured there, as the effect shows it.
   */
  frame?: SceneFrame | null;
  /** The tree on screen is the median build without the coincident-centroid fallback (default true: with it). */
  coincidentFallback?: boolean;
  /** The step's ray is traced as the page records it: with this triangle test, with unpadded boxes. */
  triangle?: TriangleTest;
  unpaddedBoxes?: boolean;
}

const PIXELS_1080 = 1920 * 1080;
/** Trees larger than this are not sent to the 2D view. */
const TREE_2D_MAX_NODES = 4096;

/** Caches trees of one mesh by build options (a lesson revisits the same few). */
export class TreeCache {
  private readonly trees = new Map<string, { bvh: BVH; ms: number }>();
  constructor(readonly mesh: Mesh) {}

  /** `coincidentFallback` false: the median build without it (the page's tree for such a state). */
  get(strategy: Strategy, bins: number, leafSize: number, coincidentFallback = true): { bvh: BVH; ms: number } {
    const fallback = coincidentFallback || strategy !== 'median';
    const key = `${strategy}/${bins}/${leafSize}${fallback ? '' : '/no-fallback'}`;
    let t = this.trees.get(key);
    if (!t) {
      const t0 = performance.now();
      const bvh = buildBVH(this.mesh, {
        strategy,
        bins,
        maxLeafSize: leafSize,
        ...(fallback ? {} : { coincidentFallback: false }),
      });
      t = { bvh, ms: performance.now() - t0 };
      this.trees.set(key, t);
    }
    return t;
  }
}

/** Records root child order and which root children were entered, plus the box tests (for the 2D view). */
class LessonRecorder extends CountingRecorder {
  first = -1;
  second = -1;
  entered = new Set<number>();
  tested: { node: number; hit: boolean }[] = [];
  keepTested = false;
  override boxTested(node: number, parent: number, hit: boolean): void {
    super.boxTested(node, parent, hit);
    if (this.keepTested) this.tested.push({ node, hit });
    if (parent === 0 && hit && this.first < 0) this.first = node; // only one child hit: that one is first
  }
  override childOrder(node: number, first: number, second: number): void {
    if (node === 0) {
      this.first = first;
      this.second = second;
    }
  }
  /** The biggest subtree skipped (either reason) and the biggest skipped beyond the closest hit. */
  biggest = { node: -1, tris: 0 };
  biggestBeyond = { node: -1, tris: 0 };
  override pruned(node: number, reason: number, trianglesSkipped: number): void {
    super.pruned(node, reason, trianglesSkipped);
    if (trianglesSkipped > this.biggest.tris) this.biggest = { node, tris: trianglesSkipped };
    if (reason !== PRUNE_MISSED && trianglesSkipped > this.biggestBeyond.tris)
      this.biggestBeyond = { node, tris: trianglesSkipped };
  }
  override nodeEntered(node: number): void {
    this.entered.add(node);
  }
  override leafEntered(node: number): void {
    this.entered.add(node);
  }
}

export function toCoreRay(r: LessonRay): Ray {
  return {
    ox: r.origin[0],
    oy: r.origin[1],
    oz: r.origin[2],
    dx: r.direction[0],
    dy: r.direction[1],
    dz: r.direction[2],
    tMin: 0,
    tMax: Infinity,
  };
}

/** The median of a list of timings (the lessons' timed figures are medians of rounds). */
export function median(xs: number[]): number {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : 0.5 * (s[m - 1] + s[m]);
}

/** Seeded rays from a sphere around the mesh toward random points of its box (a mix of hits and misses). */
export function sampleRays(bvh: BVH, count: number, seed = 1): Ray[] {
  const f = bvh.f32;
  const c = [0.5 * (f[0] + f[3]), 0.5 * (f[1] + f[4]), 0.5 * (f[2] + f[5])];
  const h = [0.5 * (f[3] - f[0]), 0.5 * (f[4] - f[1]), 0.5 * (f[5] - f[2])];
  const R = 2 * Math.hypot(h[0], h[1], h[2]) + 1e-6;
  let s = seed >>> 0 || 1;
  const rnd = () => {
    s ^= s << 13;
    s ^= s >>> 17;
    s ^= s << 5;
    return (s >>> 0) / 4294967296;
  };
  const rays: Ray[] = [];
  for (let i = 0; i < count; i++) {
    const th = 2 * Math.PI * rnd();
    const ph = Math.acos(2 * rnd() - 1);
    const ox = c[0] + R * Math.sin(ph) * Math.cos(th);
    const oy = c[1] + R * Math.sin(ph) * Math.sin(th);
    const oz = c[2] + R * Math.cos(ph);
    const tx = c[0] + h[0] * (2 * rnd() - 1);
    const ty = c[1] + h[1] * (2 * rnd() - 1);
    const tz = c[2] + h[2] * (2 * rnd() - 1);
    rays.push({ ox, oy, oz, dx: tx - ox, dy: ty - oy, dz: tz - oz, tMin: 0, tMax: Infinity });
  }
  return rays;
}

function treeFacts(bvh: BVH, f: Facts): void {
  const m = computeMetrics(bvh);
  f.triangles = m.triangles;
  f.nodes = m.nodes;
  f.leaves = m.leaves;
  f.inner = m.nodes - m.leaves;
  f.twoLeavesMinusOne = 2 * m.leaves - 1;
  f.twoTrianglesMinusOne = 2 * m.triangles - 1;
  f.maxDepth = m.maxDepth;
  f.meanLeafDepth = m.meanLeafDepth;
  f.log2Triangles = Math.log2(m.triangles);
  f.log2Leaves = Math.log2(m.leaves);
  f.nodeBytes = bvh.buffer.byteLength;
  f.bytesPerNode = bvh.nodeCount > 0 ? bvh.buffer.byteLength / bvh.nodeCount : NaN;
  f.treeMB = bvh.buffer.byteLength / 1e6;
  f.sahCost = m.sahCost;
  f.leafSize = bvh.maxLeafSize;
  f.bruteTests = m.triangles;
  f.pixels1080 = PIXELS_1080;
  f.bruteFrameTests = PIXELS_1080 * m.triangles;
  if (bvh.nodeCount > 1 && bvh.u32[7] < 4) {
    f.rootLeft = 1;
    f.rootRight = bvh.u32[6];
    f.rootSplitAxis = bvh.u32[7] & 3;
  }
  if (bvh.nodeCount > 0) {
    f.rootMinX = bvh.f32[0];
    f.rootMaxX = bvh.f32[3];
    f.rootMinZ = bvh.f32[2];
    f.rootMaxZ = bvh.f32[5];
    f.mbFor10M = (1e7 * (m.nodes / m.triangles) * f.bytesPerNode) / 1e6;
  }
  if (bvh.nodeCount <= TREE_2D_MAX_NODES) {
    const n = bvh.nodeCount;
    const bounds = new Float32Array(6 * n);
    const depth = new Int32Array(n);
    const left = new Int32Array(n).fill(-1);
    const right = new Int32Array(n).fill(-1);
    const count = new Int32Array(n);
    for (let i = 0; i < n; i++) {
      bounds.set(bvh.f32.subarray(8 * i, 8 * i + 6), 6 * i);
      if (bvh.u32[8 * i + 7] >= 4) count[i] = bvh.u32[8 * i + 7] >>> 2;
      if (bvh.u32[8 * i + 7] < 4) {
        left[i] = i + 1;
        right[i] = bvh.u32[8 * i + 6];
        depth[i + 1] = depth[i] + 1;
        depth[bvh.u32[8 * i + 6]] = depth[i] + 1;
      }
    }
    f.tree = { bounds, depth, left, right, count };
  }
}

/** The page's recording options for the step's ray (its triangle test, unpadded boxes). */
type RecordedAs = Pick<FactsRequest, 'triangle' | 'unpaddedBoxes'>;

function rayFacts(bvh: BVH, mesh: Mesh, ray: Ray, f: Facts, as: RecordedAs = {}): void {
  const rec = new LessonRecorder();
  rec.keepTested = bvh.nodeCount <= TREE_2D_MAX_NODES;
  const hit = { t: Infinity, prim: -1, u: 0, v: 0 };
  const c = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
  recordTraversal(bvh, mesh, ray, hit, rec, { counters: c, triangle: as.triangle, unpaddedBoxes: as.unpaddedBoxes });
  const n = f.triangles ?? 0;
  f.rayValid = 1;
  f.hit = hit.prim >= 0 ? 1 : 0;
  if (hit.prim >= 0) {
    f.hitPrim = hit.prim;
    f.hitT = hit.t;
  }
  f.rootHit = rec.rootHit ? 1 : 0;
  f.boxTests = c.boxTests;
  f.triangleTests = c.triangleTests;
  f.nodesVisited = c.nodesVisited;
  f.testsTotal = c.boxTests + c.triangleTests;
  if (f.testsTotal > 0) f.reduction = n / f.testsTotal;
  f.prunedMissed = rec.prunedMissed;
  f.prunedBeyond = rec.prunedBeyond;
  f.trianglesSkippedMissed = rec.trianglesSkippedMissed;
  f.trianglesSkippedBeyond = rec.trianglesSkippedBeyond;
  f.trianglesSkipped = rec.trianglesSkippedMissed + rec.trianglesSkippedBeyond;
  if (n > 0) f.skippedPct = (100 * f.trianglesSkipped) / n;
  f.maxStackDepth = rec.maxStackDepth;
  if (rec.biggest.node >= 0) {
    f.biggestPrunedNode = rec.biggest.node;
    f.biggestPrunedTriangles = rec.biggest.tris;
  }
  if (rec.biggestBeyond.node >= 0) {
    f.biggestBeyondNode = rec.biggestBeyond.node;
    f.biggestBeyondTriangles = rec.biggestBeyond.tris;
  }
  f.firstChild = rec.first;
  f.secondChild = rec.second;
  if (f.rootLeft !== undefined && f.rootRight !== undefined)
    f.bothRootChildren = rec.entered.has(f.rootLeft) && rec.entered.has(f.rootRight) ? 1 : 0;
  f.bvhFrameTests = PIXELS_1080 * f.testsTotal;
  if (bvh.nodeCount > 0) slabFacts(bvh, ray, f);
  if (rec.keepTested) f.tested = rec.tested;
}

function slabFacts(bvh: BVH, ray: Ray, f: Facts): void {
  const o = [ray.ox, ray.oy, ray.oz];
  const d = [ray.dx, ray.dy, ray.dz];
  const min = bvh.f32.subarray(0, 3);
  const max = bvh.f32.subarray(3, 6);
  const trace = slabTrace(o, d, min, max);
  const last = trace[trace.length - 1];
  f.slabHit = last.result === 'hit' ? 1 : 0;
  if (last.result === 'hit') {
    f.slabEnter = last.tEnter;
    f.slabExit = last.tExit;
  }
  const iv = slabIntervals(o, d, min, max);
  const put = (a: 0 | 2, near: 'slabXNear' | 'slabZNear', far: 'slabXFar' | 'slabZFar') => {
    if (!iv[a].parallel) {
      f[near] = iv[a].tNear;
      f[far] = iv[a].tFar;
    }
  };
  put(0, 'slabXNear', 'slabXFar');
  put(2, 'slabZNear', 'slabZFar');
  f.slabXSwapped = iv[0].swapped ? 1 : 0;
  f.slabZSwapped = iv[2].swapped ? 1 : 0;
  f.slabXParallel = iv[0].parallel ? 1 : 0;
  f.slabZParallel = iv[2].parallel ? 1 : 0;
}

function variantFacts(bvh: BVH, mesh: Mesh, ray: Ray, f: Facts): void {
  const rec = new CountingRecorder();
  const hit = { t: Infinity, prim: -1, u: 0, v: 0 };
  const count = (opts: { farFirst?: boolean; noClosestHitPruning?: boolean }) => {
    const c = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
    recordTraversal(bvh, mesh, ray, hit, rec, { ...opts, counters: c });
    return c.boxTests;
  };
  f.farFirstBoxTests = count({ farFirst: true });
  f.noPruneBoxTests = count({ noClosestHitPruning: true });
  f.bothVariantsBoxTests = count({ farFirst: true, noClosestHitPruning: true });
  if (f.boxTests) {
    f.farFirstExtra = f.farFirstBoxTests / f.boxTests;
    f.noPruneExtra = f.noPruneBoxTests / f.boxTests;
  }
}

/** Mean box tests per ray of the four variants over seeded rays from all around (one ray can go either way). */
function variantMeans(bvh: BVH, mesh: Mesh, f: Facts): void {
  const rays = sampleRays(bvh, 1000, 5);
  const rec = new CountingRecorder();
  const hit = { t: Infinity, prim: -1, u: 0, v: 0 };
  const sums = [0, 0, 0, 0];
  const variants = [
    {},
    { farFirst: true },
    { noClosestHitPruning: true },
    { farFirst: true, noClosestHitPruning: true },
  ];
  for (const ray of rays) {
    variants.forEach((opts, k) => {
      const c = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
      recordTraversal(bvh, mesh, ray, hit, rec, { ...opts, counters: c });
      sums[k] += c.boxTests;
    });
  }
  f.variantRays = rays.length;
  f.meanBoxTests = sums[0] / rays.length;
  f.meanFarFirstBoxTests = sums[1] / rays.length;
  f.meanNoPruneBoxTests = sums[2] / rays.length;
  f.meanBothBoxTests = sums[3] / rays.length;
}

/** ns per ray/triangle test, brute force over seeded rays until at least ~40 ms were spent (median of 3 runs). */
function frameFacts(bvh: BVH, mesh: Mesh, f: Facts): void {
  const n = f.triangles ?? 0;
  if (n === 0) return;
  const rays = sampleRays(bvh, 64, 7);
  const hit = { t: Infinity, prim: -1, u: 0, v: 0 };
  const runs: number[] = [];
  for (let r = 0; r < 3; r++) {
    let tests = 0;
    const t0 = performance.now();
    let el = 0;
    for (let i = 0; el < 40 || i < 4; i++) {
      bruteForceClosestHit(mesh, rays[i % rays.length], hit);
      tests += n;
      el = performance.now() - t0;
    }
    runs.push((el * 1e6) / tests);
  }
  f.nsPerTest = median(runs);
  f.bruteFrameSeconds = ((f.bruteFrameTests ?? 0) * f.nsPerTest) / 1e9;
  if (f.bvhFrameTests !== undefined) f.bvhFrameMs = (f.bvhFrameTests * f.nsPerTest) / 1e6;
}

function allPrims(n: number): Uint32Array {
  const l = new Uint32Array(n);
  for (let i = 0; i < n; i++) l[i] = i;
  return l;
}

function sahFacts(cache: TreeCache, bvh: BVH, f: Facts): void {
  const pd = computePrimData(cache.mesh);
  const b = Float32Array.from(pd.bounds); // computePrimData returns scratch reused by the next build
  const list = allPrims(pd.n);
  const curve = bestSweepAxis(b, list);
  if (!curve || curve.best < 0) return;
  const b8 = sahCurveBinned(b, list, curve.axis, 8);
  const b16 = sahCurveBinned(b, list, curve.axis, 16);
  f.sahAxis = curve.axis;
  f.sahCandidates = curve.costs.length;
  f.sahBestIndex = curve.leftCounts[curve.best];
  f.sahBestCost = curve.costs[curve.best];
  f.sahBestPosition = curve.positions[curve.best];
  f.sahLeafCost = curve.leafCost;
  f.sahMedianCost = curve.costs[(pd.n >> 1) - 1];
  if (b8.best >= 0) f.sahBin8Cost = b8.costs[b8.best];
  if (b16.best >= 0) f.sahBin16Cost = b16.costs[b16.best];
  f.sahOutlierSide = f.sahBestIndex === 1 || f.sahBestIndex === pd.n - 1 ? 1 : 0;
  f.sahCurve = {
    positions: curve.positions,
    costs: curve.costs,
    bins8: { positions: b8.positions, costs: b8.costs },
    bins16: { positions: b16.positions, costs: b16.costs },
  };
  // Leaves of two or more triangles in an SAH tree: there the split search said a leaf is cheaper.
  const sah =
    bvh.strategy === 'median' || bvh.strategy === 'lbvh' ? cache.get('sah-sweep', 16, bvh.maxLeafSize).bvh : bvh;
  let kept = 0;
  let biggest = -1;
  let biggestCount = 0;
  for (let i = 0; i < sah.nodeCount; i++) {
    const meta = sah.u32[8 * i + 7];
    if (meta >= 4 && meta >>> 2 >= 2) {
      kept++;
      if (meta >>> 2 > biggestCount) {
        biggestCount = meta >>> 2;
        biggest = i;
      }
    }
  }
  f.keptLeaves = kept;
  if (biggest >= 0) {
    const first = sah.u32[8 * biggest + 6];
    const prims = sah.primIndices.subarray(first, first + biggestCount);
    const c = bestSweepAxis(b, prims);
    f.keptLeafCount = biggestCount;
    f.keptLeafCost = biggestCount;
    if (c && c.best >= 0) f.keptLeafSplitCost = c.costs[c.best];
  }
}

const NAIVE_MAX = 20_000;

function buildFacts(cache: TreeCache, f: Facts): void {
  const pd = computePrimData(cache.mesh);
  const b = Float32Array.from(pd.bounds);
  const list = allPrims(pd.n);
  const curve = bestSweepAxis(b, list);
  const axis = curve ? curve.axis : 0;
  const time = (fn: () => void, rounds: number) => {
    const t: number[] = [];
    for (let r = 0; r < rounds; r++) {
      const t0 = performance.now();
      fn();
      t.push(performance.now() - t0);
    }
    return median(t);
  };
  if (pd.n <= NAIVE_MAX) f.naiveRootMs = time(() => sahCurveNaive(b, list, axis), pd.n > 2000 ? 1 : 3);
  f.sweepRootMs = time(() => sahCurveSweep(b, list, axis), 5);
  f.bin8RootMs = time(() => sahCurveBinned(b, list, axis, 8), 5);
  f.bin16RootMs = time(() => sahCurveBinned(b, list, axis, 16), 5);
  if (f.naiveRootMs !== undefined && f.sweepRootMs > 0) f.naiveOverSweep = f.naiveRootMs / f.sweepRootMs;
  const leaf = 4;
  const timeBuild = (strategy: Strategy, bins: number) => {
    let bvh: BVH | null = null;
    const ms = time(() => {
      bvh = buildBVH(cache.mesh, { strategy, bins, maxLeafSize: leaf });
    }, 5);
    return { ms, sah: computeMetrics(bvh!).sahCost };
  };
  // Interleaved rounds would be fairer still; five rounds each, medians, same worker, one after the other.
  const sweep = timeBuild('sah-sweep', 16);
  const b8 = timeBuild('sah-binned', 8);
  const b16 = timeBuild('sah-binned', 16);
  const med = timeBuild('median', 16);
  f.sweepBuildMs = sweep.ms;
  f.sweepSah = sweep.sah;
  f.bin8BuildMs = b8.ms;
  f.bin8Sah = b8.sah;
  f.bin16BuildMs = b16.ms;
  f.bin16Sah = b16.sah;
  f.medianBuildMs = med.ms;
  f.medianSah = med.sah;
  f.bin8Loss = 100 * (b8.sah / sweep.sah - 1);
}

/** Rays per timed round and rounds of the SAH vs median speed measurement (both engines). */
const SPEED_RAYS = 20_000;
const SPEED_ROUNDS = 7;

/**
 * Times `trace` on both trees, SPEED_ROUNDS rounds side by side after one warm-up trace of each (JIT, the
 * traversal's per-tree entries), alternating which tree goes first so drift in the machine's speed favours neither.
 * Returns each tree's times and the per-round ratios median / SAH.
 */
function sideBySide(trace: (bvh: BVH) => number, sah: BVH, med: BVH) {
  trace(sah);
  trace(med);
  const ratios: number[] = [];
  const sahMs: number[] = [];
  const medMs: number[] = [];
  for (let r = 0; r < SPEED_ROUNDS; r++) {
    const a = r % 2 === 0 ? trace(sah) : 0;
    const m = trace(med);
    const s = r % 2 === 0 ? a : trace(sah);
    sahMs.push(s);
    medMs.push(m);
    ratios.push(m / s);
  }
  return { sahMs, medMs, ratios };
}

function speedFacts(cache: TreeCache, f: Facts): void {
  const leaf = 4;
  const sah = cache.get('sah-sweep', 16, leaf).bvh;
  const med = cache.get('median', 16, leaf).bvh;
  const rays = sampleRays(sah, SPEED_RAYS, 11);
  const hit = { t: Infinity, prim: -1, u: 0, v: 0 };
  const trace = (bvh: BVH) => {
    const t0 = performance.now();
    for (let i = 0; i < rays.length; i++) closestHit(bvh, cache.mesh, rays[i], hit);
    return performance.now() - t0;
  };
  const { sahMs, medMs, ratios } = sideBySide(trace, sah, med);
  const rounds = SPEED_ROUNDS;
  const count = (bvh: BVH) => {
    const c = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
    for (let i = 0; i < rays.length; i++) closestHit(bvh, cache.mesh, rays[i], hit, { counters: c });
    return (c.boxTests + c.triangleTests) / rays.length;
  };
  f.speedRays = rays.length;
  f.speedRounds = rounds;
  f.sahMrays = rays.length / median(sahMs) / 1e3;
  f.medianMrays = rays.length / median(medMs) / 1e3;
  f.speedRatio = median(ratios);
  f.speedRatioLo = Math.min(...ratios);
  f.speedRatioHi = Math.max(...ratios);
  f.sahTestsPerRay = count(sah);
  f.medianTestsPerRay = count(med);
  f.testsRatio = f.medianTestsPerRay / f.sahTestsPerRay;
}

/**
 * SAH vs median trace speed in the WASM engine (the one the page traces rays with at scale), on the same two trees
 * and rays as the TS figures: batch closest-hit traces, each round preceded by an untimed upload of the tree (the
 * WASM memory holds one tree at a time; the page's one tree is always resident). Every WASM answer is checked
 * against the TS core's closest hit: a fast answer that is wrong is reported as wrong, and its speed not shown.
 */
function wasmSpeedFacts(cache: TreeCache, f: Facts, wasm: WasmCore): void {
  const leaf = 4;
  const sah = cache.get('sah-sweep', 16, leaf).bvh;
  const med = cache.get('median', 16, leaf).bvh;
  const rays = sampleRays(sah, SPEED_RAYS, 11);
  const flat = new Float64Array(6 * rays.length);
  rays.forEach((r, i) => flat.set([r.ox, r.oy, r.oz, r.dx, r.dy, r.dz], 6 * i));
  const outT = new Float64Array(rays.length);
  const outPrim = new Int32Array(rays.length);
  const hit = { t: Infinity, prim: -1, u: 0, v: 0 };
  let mismatches = 0;
  for (const bvh of [sah, med]) {
    wasm.traceClosest(bvh, cache.mesh, flat, outT, outPrim);
    for (let i = 0; i < rays.length; i++) {
      closestHit(bvh, cache.mesh, rays[i], hit);
      if (outPrim[i] !== hit.prim) mismatches++;
    }
  }
  f.wasmMismatches = mismatches;
  if (mismatches > 0) return;
  /** Passes over the rays per timed round: WASM is fast enough that one pass is only a few ms. */
  const passes = 3;
  const trace = (bvh: BVH) => {
    wasm.prepareQueries(bvh, cache.mesh);
    const t0 = performance.now();
    for (let p = 0; p < passes; p++) wasm.traceClosest(bvh, cache.mesh, flat, outT, outPrim);
    return performance.now() - t0;
  };
  const { sahMs, medMs, ratios } = sideBySide(trace, sah, med);
  f.wasmSahMrays = (passes * rays.length) / median(sahMs) / 1e3;
  f.wasmMedianMrays = (passes * rays.length) / median(medMs) / 1e3;
  f.wasmSpeedRatio = median(ratios);
  f.wasmSpeedRatioLo = Math.min(...ratios);
  f.wasmSpeedRatioHi = Math.max(...ratios);
}

/** What measuring may use besides the TS core: the WASM core, for the 'speed' measurement (null: TS only). */
export interface MeasureEngines {
  wasm: WasmCore | null;
  /** The instance scene's meshes (tumbleMeshes(), loaded by the worker for the 'instances' measurement). */
  tumble?: Mesh[] | null;
}

/** All the facts of one state on one mesh. */
export function measureFacts(cache: TreeCache, req: FactsRequest, engines: MeasureEngines = { wasm: null }): Facts {
  const f: Facts = {};
  const { bvh } = cache.get(req.strategy, req.bins, req.leafSize, req.coincidentFallback ?? true);
  treeFacts(bvh, f);
  const ray = req.ray ? toCoreRay(req.ray) : null;
  if (ray) rayFacts(bvh, cache.mesh, ray, f, req);
  const m = new Set(req.measure);
  if (m.has('variants')) {
    if (ray) variantFacts(bvh, cache.mesh, ray, f);
    variantMeans(bvh, cache.mesh, f);
  }
  if (m.has('frame')) frameFacts(bvh, cache.mesh, f);
  if (m.has('sah')) sahFacts(cache, bvh, f);
  if (m.has('builds')) buildFacts(cache, f);
  if (m.has('speed')) {
    speedFacts(cache, f);
    if (engines.wasm) wasmSpeedFacts(cache, f, engines.wasm);
  }
  // Second half (measure-pitfalls.ts).
  const needSample = ['fan', 'overlap', 'stack', 'drift', 'wide', 'faq'].some((k) => m.has(k as MeasureKind));
  const sample = needSample && bvh.nodeCount > 0 ? sampleRays(bvh, SAMPLE_RAYS, 5) : [];
  if (m.has('edges')) edgeFacts(bvh, cache.mesh, ray, f);
  if (m.has('fan')) fanFacts(cache.mesh, req.leafSize, sample, f);
  if (m.has('overlap') && sample.length) overlapFacts(bvh, cache.mesh, sample, f);
  if (m.has('stack') && sample.length) stackFacts(bvh, cache.mesh, sample, f);
  if (m.has('drift') && sample.length) driftFacts(cache.mesh, sample, f, req.motion ?? null);
  if (m.has('wide') && sample.length) wideFacts(bvh, cache.mesh, sample, f);
  if (m.has('faq') && sample.length) {
    referenceFacts(bvh, f);
    costFacts(bvh, cache.mesh, sample, f);
    nearestFacts(bvh, cache.mesh, sample, f);
  }
  if (m.has('morton')) mortonFacts(cache.mesh, req.leafSize, f);
  if (m.has('lbvh')) lbvhBuildFacts(cache.mesh, f);
  if (m.has('structures')) structureFacts(cache.mesh, bvh, f);
  if (m.has('motion')) motionFacts(cache.mesh, req.motion?.threshold, f);
  const at: SceneFrame = req.frame ?? { frame: 0, probe: null };
  if (req.frame) {
    f.queryFrame = at.frame;
    f.queryPlaced = at.probe ? 1 : 0;
  }
  if (m.has('collision')) collisionFacts(bvh, cache.mesh, at, f);
  if (m.has('culling')) cullingFacts(bvh, cache.mesh, at, f);
  if (m.has('nearest')) probeFacts(bvh, cache.mesh, at, f);
  if (m.has('instances') && engines.tumble) instanceFacts(engines.tumble, at, f);
  return f;
}
