/**
 * The live facts of the pitfalls lesson and the wide-BVH lesson (facts.ts names them), each pitfall measured
 * twice on the step's mesh with the TS core: the failing variant and the fix, same rays, same tree options.
 *   edges    rays aimed exactly at shared edges (surfaceAimedRays): leaks of the article's unpadded slab test vs
 *            the padded one, of Moller-Trumbore vs the watertight test (a leak: a miss, or a hit behind the edge)
 *   fan      the median build without and with its fallback for coincident centroids: depth, largest leaf,
 *            box and triangle tests per ray
 *   overlap  sibling overlap of the step's tree (at the root and summed), and the rays that descend both children
 *   stack    the stack depth rays need on the step's tree against its depth bound, and a recursion's call depth
 *   drift    the step's mesh drifting apart (the drift scene's motion) under always-refit: quality and box tests
 *            per ray climbing, against a rebuild, and when a threshold policy would rebuild
 *   wide     the tree collapsed to 4 and 8 children: levels, nodes, bytes, box tests and node fetches per ray
 *   faq      the check-yourself lesson's extras: leaf references per triangle, ns per box vs triangle test, the
 *            triangles a nearest-point query tests
 * Runs in the lessons worker and in the unit tests; never on the page's main thread.
 */
import {
  buildBVH,
  closestHit,
  computeMetrics,
  intersectRayAABB,
  intersectRayTriangleWatertight,
  nearestPoint,
  PreparedRay,
  prepareRay,
  refit,
} from '../core';
import { weldMesh } from '../core/measure/rays';
import { CountingRecorder } from '../core/record/counting';
import { recordTraversal } from '../core/record/traverse';
import { surfaceAimedRays } from '../core/testing/scenes';
import type { Ray } from '../core/query/traverse';
import type { BVH, Mesh } from '../core/types';
import { collapseWide, wideClosestHit } from '../core/wide';
import { DEFAULT_MOTION_THRESHOLD } from '../app/state';
import { driftApartAt, makeDriftApart } from '../effects/motion/deform';
import { DRIFT_PARTS, DRIFT_SEED } from '../effects/motion/motion-sim';
import { FRAME_RATE } from '../effects/types';
import type { Facts } from './facts';
import type { MotionStepState } from './types';

/** A hit farther than this beyond the aimed point (t = 1) went through the surface: a leak (as src/core/measure). */
const BEYOND = 1e-4;
export const EDGE_RAYS = 2000;
export const SAMPLE_RAYS = 1000;

const hit = { t: Infinity, prim: -1, u: 0, v: 0 };

function leaked(h: { prim: number; t: number }): boolean {
  return h.prim < 0 || h.t > 1 + BEYOND;
}

/** Rays aimed exactly at the mesh's shared edges (none for a mesh without any). */
export function edgeAimedRays(mesh: Mesh, count = EDGE_RAYS, seed = 21): Ray[] {
  return surfaceAimedRays(weldMesh(mesh), count, seed, 0.5, 0);
}

export function edgeFacts(bvh: BVH, mesh: Mesh, stepRay: Ray | null, f: Facts): void {
  const rays = edgeAimedRays(mesh);
  if (rays.length === 0) return;
  const rec = new CountingRecorder();
  let unpadded = 0;
  let padded = 0;
  let moller = 0;
  let watertight = 0;
  for (const r of rays) {
    recordTraversal(bvh, mesh, r, hit, rec, { unpaddedBoxes: true });
    if (leaked(hit)) unpadded++;
    recordTraversal(bvh, mesh, r, hit, rec);
    if (leaked(hit)) padded++;
    closestHit(bvh, mesh, r, hit, { triangle: 'moller' });
    if (leaked(hit)) moller++;
    closestHit(bvh, mesh, r, hit);
    if (leaked(hit)) watertight++;
  }
  f.edgeRays = rays.length;
  f.unpaddedLeaks = unpadded;
  f.paddedLeaks = padded;
  f.mollerLeaks = moller;
  f.watertightLeaks = watertight;
  f.unpaddedLeakPct = (100 * unpadded) / rays.length;
  f.mollerLeakPct = (100 * moller) / rays.length;
  if (stepRay) {
    recordTraversal(bvh, mesh, stepRay, hit, rec, { unpaddedBoxes: true });
    f.rayUnpaddedHit = hit.prim >= 0 ? 1 : 0;
    closestHit(bvh, mesh, stepRay, hit, { triangle: 'moller' });
    f.rayMollerHit = hit.prim >= 0 ? 1 : 0;
  }
}

/** Mean box and triangle tests per ray of `rays` through `bvh` (the fast path's counters). */
export function testsPerRay(bvh: BVH, mesh: Mesh, rays: Ray[]): { box: number; tri: number } {
  const c = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
  for (const r of rays) closestHit(bvh, mesh, r, hit, { counters: c });
  return { box: c.boxTests / rays.length, tri: c.triangleTests / rays.length };
}

function largestLeaf(bvh: BVH): number {
  let m = 0;
  for (let i = 0; i < bvh.nodeCount; i++) {
    const meta = bvh.u32[8 * i + 7];
    if (meta >= 4 && meta >>> 2 > m) m = meta >>> 2;
  }
  return m;
}

export function fanFacts(mesh: Mesh, leafSize: number, rays: Ray[], f: Facts): void {
  const before = buildBVH(mesh, { strategy: 'median', maxLeafSize: leafSize, coincidentFallback: false });
  const after = buildBVH(mesh, { strategy: 'median', maxLeafSize: leafSize });
  const a = testsPerRay(before, mesh, rays);
  const b = testsPerRay(after, mesh, rays);
  const ma = computeMetrics(before);
  const mb = computeMetrics(after);
  f.fanRays = rays.length;
  f.noFallbackDepth = ma.maxDepth;
  f.fallbackDepth = mb.maxDepth;
  f.noFallbackNodes = ma.nodes;
  f.fallbackNodes = mb.nodes;
  f.noFallbackLargestLeaf = largestLeaf(before);
  f.fallbackLargestLeaf = largestLeaf(after);
  f.noFallbackBoxTests = a.box;
  f.fallbackBoxTests = b.box;
  f.noFallbackTriTests = a.tri;
  f.fallbackTriTests = b.tri;
  f.noFallbackTests = a.box + a.tri;
  f.fallbackTests = b.box + b.tri;
}

/**
 * How much two boxes (word offsets a, b into f32) overlap, as a fraction of the parent box (offset p), measured on
 * the axes where the parent has extent (a volume in 3D, an area for a flat scene, a length for a line).
 */
export function overlapFraction(f32: Float32Array, p: number, a: number, b: number): number {
  let frac = 1;
  let axes = 0;
  for (let k = 0; k < 3; k++) {
    const ext = f32[p + 3 + k] - f32[p + k];
    if (!(ext > 0)) continue;
    axes++;
    const lo = Math.max(f32[a + k], f32[b + k]);
    const hi = Math.min(f32[a + 3 + k], f32[b + 3 + k]);
    frac *= Math.max(0, hi - lo) / ext;
  }
  return axes > 0 ? frac : 0;
}

/** Records, per ray, the inner nodes whose two children were both entered. */
class BothRecorder extends CountingRecorder {
  entered = new Set<number>();
  override nodeEntered(node: number): void {
    this.entered.add(node);
  }
  override leafEntered(node: number): void {
    this.entered.add(node);
  }
}

export function overlapFacts(bvh: BVH, mesh: Mesh, rays: Ray[], f: Facts): void {
  const u32 = bvh.u32;
  const f32 = bvh.f32;
  if (bvh.nodeCount < 3) return;
  f.rootOverlapPct = 100 * overlapFraction(f32, 0, 8, 8 * u32[6]);
  let sum = 0;
  let overlapping = 0;
  let inner = 0;
  for (let i = 0; i < bvh.nodeCount; i++) {
    if (u32[8 * i + 7] >= 4) continue;
    inner++;
    const o = overlapFraction(f32, 8 * i, 8 * (i + 1), 8 * u32[8 * i + 6]);
    sum += o;
    if (o > 0) overlapping++;
  }
  f.overlappingNodes = overlapping;
  f.meanOverlapPct = (100 * sum) / inner;
  const rec = new BothRecorder();
  let both = 0;
  let rootBoth = 0;
  let boxes = 0;
  for (const r of rays) {
    rec.entered.clear();
    const c = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
    recordTraversal(bvh, mesh, r, hit, rec, { counters: c });
    boxes += c.boxTests;
    for (const n of rec.entered) {
      if (u32[8 * n + 7] >= 4) continue;
      if (rec.entered.has(n + 1) && rec.entered.has(u32[8 * n + 6])) {
        both++;
        if (n === 0) rootBoth++;
      }
    }
  }
  f.overlapRays = rays.length;
  f.bothPerRay = both / rays.length;
  f.rootBothPct = (100 * rootBoth) / rays.length;
  f.overlapBoxTests = boxes / rays.length;
}

/** Depth of every node (root 0), from the depth-first layout. */
export function nodeDepths(bvh: BVH): Int32Array {
  const d = new Int32Array(bvh.nodeCount);
  for (let i = 0; i < bvh.nodeCount; i++) {
    if (bvh.u32[8 * i + 7] >= 4) continue;
    d[i + 1] = d[i] + 1;
    d[bvh.u32[8 * i + 6]] = d[i] + 1;
  }
  return d;
}

class DepthRecorder extends CountingRecorder {
  deepest = 0;
  depth: Int32Array = new Int32Array(0);
  override nodeEntered(node: number): void {
    if (this.depth[node] > this.deepest) this.deepest = this.depth[node];
  }
  override leafEntered(node: number): void {
    if (this.depth[node] > this.deepest) this.deepest = this.depth[node];
  }
}

export function stackFacts(bvh: BVH, mesh: Mesh, rays: Ray[], f: Facts): void {
  const rec = new DepthRecorder();
  rec.depth = nodeDepths(bvh);
  let maxStack = 0;
  let sumStack = 0;
  let maxCall = 0;
  for (const r of rays) {
    rec.reset();
    rec.deepest = 0;
    recordTraversal(bvh, mesh, r, hit, rec);
    if (rec.maxStackDepth > maxStack) maxStack = rec.maxStackDepth;
    sumStack += rec.maxStackDepth;
    if (rec.deepest > maxCall) maxCall = rec.deepest;
  }
  f.stackRays = rays.length;
  f.stackMaxNeeded = maxStack;
  f.stackMeanNeeded = sumStack / rays.length;
  // A recursive traversal nests one call per level: the deepest node a ray reached, plus the root's call.
  f.recursionMaxCalls = maxCall + 1;
  // The bound: one pending sibling per level above the deepest leaf.
  f.stackBound = computeMetrics(bvh).maxDepth;
}

/** Rounds of the side-by-side rebuild and refit timing of the last frame. */
export const DRIFT_ROUNDS = 5;

/**
 * The work of one refit and one rebuild of `bvh`, counted from its shape (the same every run, unlike a timing):
 * a refit reads each leaf's triangles and each inner node's two child boxes once (O(n)); a rebuild passes over
 * every triangle at each node above it, once to choose the split and once to partition, so at least the sum over
 * leaves of triangles times (depth + 1) (O(n log n)).
 */
export function updateWork(bvh: BVH): { refit: number; rebuild: number } {
  const depth = nodeDepths(bvh);
  let refitWork = 0;
  let rebuildWork = 0;
  for (let i = 0; i < bvh.nodeCount; i++) {
    const meta = bvh.u32[8 * i + 7];
    if (meta < 4) {
      refitWork += 2;
      continue;
    }
    refitWork += meta >>> 2;
    rebuildWork += (meta >>> 2) * (depth[i] + 1);
  }
  return { refit: refitWork, rebuild: rebuildWork };
}

/** The frame measured when the step names none: 5 s of drifting apart (docs/motion.md's example). */
export const DRIFT_FRAMES = 150;
/** The threshold of the threshold policy when the step names none (the motion scenes' default). */
export const DRIFT_THRESHOLD = DEFAULT_MOTION_THRESHOLD;

/**
 * The drift-apart motion (the drift-apart scene's: same seed, parts and frame rate) on the step's mesh, from the
 * rest pose to frame `motion.frame` (default DRIFT_FRAMES): refit only (the quality ratio and box tests per ray of
 * that tree are those of the scene's "always refit" frame), a rebuild of the last frame, and the threshold policy
 * replayed frame by frame (its rebuilds, and its tree at the last frame).
 */
export function driftFacts(mesh: Mesh, rays: Ray[], f: Facts, step: MotionStepState | null = null): void {
  const frames = step?.frame ?? DRIFT_FRAMES;
  const threshold = step?.threshold ?? DRIFT_THRESHOLD;
  const motion = makeDriftApart(mesh, DRIFT_SEED, DRIFT_PARTS);
  const moving: Mesh = { positions: motion.rest.slice(), indices: null };
  // The motion simulation's tree (src/effects/motion/motion-sim.ts), whatever the step's build settings.
  const opts = { strategy: 'sah-binned' as const, maxLeafSize: 4 };
  const refitted = buildBVH(moving, opts);
  // The threshold policy runs beside it on its own tree: refit, rebuild when the quality ratio passes the threshold.
  let policy = buildBVH(moving, opts);
  const start = testsPerRay(refitted, moving, rays);
  let rebuilds = 0;
  let firstRebuild = -1;
  const refitMs: number[] = [];
  let quality = 1;
  let policyQuality = 1;
  for (let frame = 1; frame <= frames; frame++) {
    driftApartAt(motion, frame / FRAME_RATE, moving.positions);
    const t0 = performance.now();
    quality = refit(refitted, moving).qualityRatio;
    refitMs.push(performance.now() - t0);
    policyQuality = refit(policy, moving).qualityRatio;
    if (policyQuality > threshold) {
      policy = buildBVH(moving, opts);
      policyQuality = 1;
      rebuilds++;
      if (firstRebuild < 0) firstRebuild = frame;
    }
  }
  const end = testsPerRay(refitted, moving, rays);
  const kept = testsPerRay(policy, moving, rays);
  // Rebuild and refit timed side by side, round by round, on the last frame (a rebuild is one figure per round,
  // so its median and spread need several).
  let rebuilt = refitted;
  const rebuildMs: number[] = [];
  const refitSideMs: number[] = [];
  for (let r = 0; r < DRIFT_ROUNDS; r++) {
    let t0 = performance.now();
    rebuilt = buildBVH(moving, opts);
    rebuildMs.push(performance.now() - t0);
    t0 = performance.now();
    refit(rebuilt, moving);
    refitSideMs.push(performance.now() - t0);
  }
  const fresh = testsPerRay(rebuilt, moving, rays);
  const work = updateWork(rebuilt);
  refitMs.sort((a, b) => a - b);
  rebuildMs.sort((a, b) => a - b);
  refitSideMs.sort((a, b) => a - b);
  f.driftFrames = frames;
  f.driftSeconds = frames / FRAME_RATE;
  f.driftPolicyQuality = policyQuality;
  f.driftPolicyBoxTests = kept.box;
  f.driftQuality = quality;
  f.driftBoxStart = start.box;
  f.driftBoxEnd = end.box;
  f.driftBoxRebuilt = fresh.box;
  f.driftRefitMs = refitMs[refitMs.length >> 1];
  f.driftRefitMsLo = refitMs[0];
  f.driftRefitMsHi = refitMs[refitMs.length - 1];
  f.driftRebuildMs = rebuildMs[rebuildMs.length >> 1];
  f.driftRebuildMsLo = rebuildMs[0];
  f.driftRebuildMsHi = rebuildMs[rebuildMs.length - 1];
  f.driftRounds = DRIFT_ROUNDS;
  f.driftSideRefitMs = refitSideMs[refitSideMs.length >> 1];
  f.driftRefitVisits = work.refit;
  f.driftRebuildVisits = work.rebuild;
  f.rebuildOverRefitVisits = work.rebuild / work.refit;
  f.driftThreshold = threshold;
  f.driftRebuilds = rebuilds;
  if (firstRebuild > 0) f.driftFirstRebuildSecond = firstRebuild / FRAME_RATE;
}

export function wideFacts(bvh: BVH, mesh: Mesh, rays: Ray[], f: Facts): void {
  const m = computeMetrics(bvh);
  const bin = { box: 0, fetch: 0 };
  const c = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
  for (const r of rays) closestHit(bvh, mesh, r, hit, { counters: c });
  bin.box = c.boxTests / rays.length;
  // The binary walk fetches one node per inner node entered, and tests its two children's boxes.
  bin.fetch = (c.boxTests - rays.length) / 2 / rays.length;
  f.wideRays = rays.length;
  f.binaryLevels = m.maxDepth;
  f.binaryInner = m.nodes - m.leaves;
  f.binaryBytes = bvh.buffer.byteLength;
  f.binaryBoxTests = bin.box;
  f.binaryFetches = bin.fetch;
  for (const width of [4, 8] as const) {
    const w = collapseWide(bvh, width);
    const wc = { boxTests: 0, triangleTests: 0, nodeFetches: 0 };
    for (const r of rays) wideClosestHit(w, bvh, mesh, r, hit, wc);
    const p = width === 4 ? 'wide4' : 'wide8';
    f[`${p}Levels` as const] = w.maxDepth;
    f[`${p}Nodes` as const] = w.nodeCount;
    f[`${p}Bytes` as const] = w.bytes;
    f[`${p}Fill` as const] = 100 * w.fill;
    f[`${p}BoxTests` as const] = wc.boxTests / rays.length;
    f[`${p}Fetches` as const] = wc.nodeFetches / rays.length;
  }
}

/** Each triangle's number of leaf references (the FAQ: a BVH keeps each triangle in exactly one leaf). */
export function referenceFacts(bvh: BVH, f: Facts): void {
  const refs = new Uint32Array(bvh.triangleCount);
  for (let i = 0; i < bvh.nodeCount; i++) {
    const meta = bvh.u32[8 * i + 7];
    if (meta < 4) continue;
    const first = bvh.u32[8 * i + 6];
    for (let k = first; k < first + (meta >>> 2); k++) refs[bvh.primIndices[k]]++;
  }
  let min = Infinity;
  let max = 0;
  for (const r of refs) {
    if (r < min) min = r;
    if (r > max) max = r;
  }
  f.minLeafRefs = min;
  f.maxLeafRefs = max;
  if (bvh.nodeCount >= 3) f.rootOverlapPct = 100 * overlapFraction(bvh.f32, 0, 8, 8 * bvh.u32[6]);
}

/**
 * ns per box test and per triangle test, timed side by side in one run: the same rays against every node box
 * (the core's padded slab test) and against every triangle (the watertight test), median of 5 rounds.
 */
export function costFacts(bvh: BVH, mesh: Mesh, rays: Ray[], f: Facts): void {
  const pr = new PreparedRay();
  let tris = bvh.leafTriangles;
  if (tris === undefined || tris.length !== 9 * bvh.primIndices.length) {
    closestHit(bvh, mesh, rays[0], hit); // makes the leaf-ordered triangle copy
    tris = bvh.leafTriangles!;
  }
  const nTri = bvh.primIndices.length;
  const use = rays.slice(0, 64);
  const boxRounds: number[] = [];
  const triRounds: number[] = [];
  let sink = 0;
  for (let round = 0; round < 5; round++) {
    let t0 = performance.now();
    for (const r of use) {
      prepareRay(pr, r.ox, r.oy, r.oz, r.dx, r.dy, r.dz, 0, Infinity);
      for (let n = 0; n < bvh.nodeCount; n++) if (intersectRayAABB(pr, bvh.f32, 8 * n, Infinity) < Infinity) sink++;
    }
    boxRounds.push(((performance.now() - t0) * 1e6) / (use.length * bvh.nodeCount));
    t0 = performance.now();
    for (const r of use) {
      prepareRay(pr, r.ox, r.oy, r.oz, r.dx, r.dy, r.dz, 0, Infinity);
      for (let k = 0; k < nTri; k++)
        if (intersectRayTriangleWatertight(pr, Infinity, tris, 9 * k, 9 * k + 3, 9 * k + 6)) sink++;
    }
    triRounds.push(((performance.now() - t0) * 1e6) / (use.length * nTri));
  }
  boxRounds.sort((a, b) => a - b);
  triRounds.sort((a, b) => a - b);
  f.costRounds = boxRounds.length;
  f.nsPerBoxTest = boxRounds[2];
  f.nsPerBoxTestLo = boxRounds[0];
  f.nsPerBoxTestHi = boxRounds[4];
  f.nsPerTriangleTest = triRounds[2];
  f.nsPerTriangleTestLo = triRounds[0];
  f.nsPerTriangleTestHi = triRounds[4];
  f.triOverBoxCost = triRounds[2] / boxRounds[2];
  // What a traversal does, counted (the same every run): the question is judged on these, the timings are context.
  const per = testsPerRay(bvh, mesh, rays);
  f.costRays = rays.length;
  f.faqBoxTests = per.box;
  f.faqTriTests = per.tri;
  f.boxesPerTriangleTest = per.box / per.tri;
  const boxTime = per.box * boxRounds[2];
  f.boxTimePct = (100 * boxTime) / (boxTime + per.tri * triRounds[2]);
  f.costSink = sink > 0 ? 1 : 0;
}

/** Nearest-point queries from seeded points around the mesh: triangles tested against the mesh's triangles. */
export function nearestFacts(bvh: BVH, mesh: Mesh, rays: Ray[], f: Facts): void {
  const near = { prim: -1, distance: Infinity, x: 0, y: 0, z: 0 };
  const c = { boxTests: 0, triangleTests: 0 };
  const points = rays.slice(0, 200);
  for (const r of points)
    nearestPoint(bvh, mesh, r.ox + 0.6 * r.dx, r.oy + 0.6 * r.dy, r.oz + 0.6 * r.dz, near, { counters: c });
  f.nearestPoints = points.length;
  f.nearestTriTests = c.triangleTests / points.length;
  f.nearestBoxTests = c.boxTests / points.length;
}
