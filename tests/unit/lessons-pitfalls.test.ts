/**
 * The pitfalls lesson's failing and fixed numbers (and the wide and FAQ lessons' figures) as the lessons worker
 * measures them for each step (measureFacts on the step's scene and state), against the core run here in Node by
 * independent means:
 *  - leaks at shared edges: the article's slab test applied along every root-to-leaf path (no traversal), brute
 *    force with Moller-Trumbore and with the watertight test;
 *  - the fan: hand-computed trees (all 32 centroids coincide: one leaf without the fallback, depth 4 with it);
 *  - overlap: the root children's boxes recomputed from their triangles' vertices;
 *  - the stack: a recursive traversal written here, its deepest nesting and pending siblings;
 *  - refitting forever: the drifted mesh's boxes recomputed from scratch over the same topology, SAH by hand.
 */
import { beforeAll, describe, expect, it } from 'vitest';
import {
  buildBVH,
  bruteForceClosestHit,
  intersectRayAABB,
  intersectRayTriangleWatertight,
  PreparedRay,
  prepareRay,
  farLimit,
  type BVH,
  type Mesh,
} from '../../src/core/index';
import { textbookSlabTest } from '../../src/core/record/traverse';
import { gatherLeafTriangles } from '../../src/core/build/common';
import { driftApartAt, makeDriftApart } from '../../src/effects/motion/deform';
import { correctChoices, factsRequestOf, resolveStep, measuresOf } from '../../src/lessons/engine';
import { CountingRecorder } from '../../src/core/record/counting';
import { recordTraversal } from '../../src/core/record/traverse';
import { findLesson } from '../../src/lessons/index';
import { measureFacts, sampleRays, toCoreRay, TreeCache } from '../../src/lessons/measure';
import { edgeAimedRays, SAMPLE_RAYS, updateWork } from '../../src/lessons/measure-pitfalls';
import { DRIFT_PARTS, DRIFT_SEED } from '../../src/effects/motion/motion-sim';
import { FRAME_RATE } from '../../src/effects/types';
import type { Facts } from '../../src/lessons/facts';
import { loadSceneMesh } from '../../src/scenes/load';
import { treeDepth } from './core-helpers';

const lesson = findLesson('pitfalls')!;
const meshes = new Map<string, Mesh>();
const stepIndex = (title: string) => lesson.steps.findIndex((s) => s.title === title);

beforeAll(async () => {
  for (const id of ['shared-edges', 'centroid-fan', 'overlap-bars', 'bunny', 'drift-apart', 'cluster-outlier'])
    meshes.set(id, await loadSceneMesh(id));
});

/** What the lessons worker measures for step `title` of the pitfalls lesson, and the tree it measured on. */
function stepFacts(title: string): { f: Facts; mesh: Mesh; bvh: BVH } {
  const n = stepIndex(title);
  expect(n, title).toBeGreaterThanOrEqual(0);
  const s = resolveStep(lesson, n);
  const mesh = meshes.get(s.scene)!;
  const cache = new TreeCache(mesh);
  const f = measureFacts(cache, factsRequestOf(s, measuresOf(lesson.steps[n])));
  return { f, mesh, bvh: cache.get(s.strategy, s.bins, s.leafSize, s.coincidentFallback).bvh };
}

const leaked = (prim: number, t: number) => prim < 0 || t > 1 + 1e-4;

describe('pitfalls: shared edges', () => {
  it("unpadded boxes leak what the article's slab test along every root-to-leaf path leaks; padded ones none", () => {
    const { f, mesh, bvh } = stepFacts('Boxes that hug their triangles');
    const rays = edgeAimedRays(mesh);
    const tris = gatherLeafTriangles(mesh, bvh.primIndices, new Float32Array(9 * bvh.primIndices.length));
    const pr = new PreparedRay();
    let leaks = 0;
    for (const r of rays) {
      prepareRay(pr, r.ox, r.oy, r.oz, r.dx, r.dy, r.dz, 0, Infinity);
      // Every leaf whose box and ancestors' boxes all pass the article's test, then its triangles (watertight).
      let best = Infinity;
      let bestPrim = -1;
      const walk = (node: number): void => {
        if (textbookSlabTest(pr, bvh.f32, 8 * node, Infinity) === Infinity) return;
        const meta = bvh.u32[8 * node + 7];
        if (meta < 4) {
          walk(node + 1);
          walk(bvh.u32[8 * node + 6]);
          return;
        }
        const first = bvh.u32[8 * node + 6];
        for (let k = first; k < first + (meta >>> 2); k++)
          if (intersectRayTriangleWatertight(pr, Infinity, tris, 9 * k, 9 * k + 3, 9 * k + 6) && pr.t < best) {
            best = pr.t;
            bestPrim = bvh.primIndices[k];
          }
      };
      walk(0);
      if (leaked(bestPrim, best)) leaks++;
    }
    expect(f.edgeRays).toBe(rays.length);
    expect(f.unpaddedLeaks).toBe(leaks);
    expect(leaks).toBeGreaterThan(0);
    // Fixed: the core's padded test loses none of them (brute force, no boxes, agrees: none leak).
    const hit = { t: 0, prim: 0, u: 0, v: 0 };
    let bruteLeaks = 0;
    for (const r of rays) {
      bruteForceClosestHit(mesh, r, hit);
      if (leaked(hit.prim, hit.t)) bruteLeaks++;
    }
    expect(bruteLeaks).toBe(0);
    expect(f.paddedLeaks).toBe(0);
    // The step's own ray is one the unpadded test loses: the page records it so (unpaddedBoxes), and the narrated
    // hit is that recording's. The fixed step traces the same ray with padded boxes: brute force's hit.
    expect(f.rayUnpaddedHit).toBe(0);
    expect(f.hit).toBe(0);
    const s0 = resolveStep(lesson, stepIndex('Boxes that hug their triangles'));
    const s1 = resolveStep(lesson, stepIndex('Fixed: the padded box'));
    expect([s0.unpaddedBoxes, s1.unpaddedBoxes]).toEqual([true, false]);
    expect(s1.ray).toEqual(s0.ray);
    const fixed = stepFacts('Fixed: the padded box').f;
    bruteForceClosestHit(mesh, toCoreRay(s0.ray!), hit);
    expect(fixed.hit).toBe(1);
    expect(fixed.hitPrim).toBe(hit.prim);
    expect(fixed.hitT).toBe(hit.t);
  });

  it('Moller-Trumbore leaks what brute-force Moller-Trumbore leaks; the watertight test none', () => {
    const { f, mesh } = stepFacts('Moller-Trumbore vs watertight');
    const rays = edgeAimedRays(mesh);
    const hit = { t: 0, prim: 0, u: 0, v: 0 };
    let moller = 0;
    let watertight = 0;
    for (const r of rays) {
      bruteForceClosestHit(mesh, r, hit, 'moller');
      if (leaked(hit.prim, hit.t)) moller++;
      bruteForceClosestHit(mesh, r, hit, 'watertight');
      if (leaked(hit.prim, hit.t)) watertight++;
    }
    expect(f.mollerLeaks).toBe(moller);
    expect(moller).toBeGreaterThan(0);
    expect(f.watertightLeaks).toBe(watertight);
    expect(watertight).toBe(0);
    expect(f.rayMollerHit).toBe(0);
    // The page records the step's ray with Moller-Trumbore (it leaks: no hit); the fixed step, the same ray
    // watertight, hits what brute force with the watertight test hits.
    const sFail = resolveStep(lesson, stepIndex('Moller-Trumbore vs watertight'));
    const sFixed = resolveStep(lesson, stepIndex('Fixed: the watertight test'));
    expect([sFail.triangle, sFixed.triangle]).toEqual(['moller', 'watertight']);
    expect(sFixed.ray).toEqual(sFail.ray);
    bruteForceClosestHit(mesh, toCoreRay(sFail.ray!), hit, 'moller');
    expect(hit.prim).toBe(-1);
    expect(f.hit).toBe(0);
    const fixed = stepFacts('Fixed: the watertight test').f;
    bruteForceClosestHit(mesh, toCoreRay(sFail.ray!), hit, 'watertight');
    expect(fixed.hit).toBe(1);
    expect(fixed.hitPrim).toBe(hit.prim);
  });
});

describe('pitfalls: coincident centroids', () => {
  it('no fallback: one leaf of all 32, every ray entering it tests 32; the fallback: depth 4, leaves of 2', () => {
    const { f, mesh, bvh: shown } = stepFacts('Coincident centroids: the split that cannot split');
    // The tree on screen (and the tree facts narrated) is the failing one; the fixed step's is the fallback's.
    expect(shown.nodeCount).toBe(1);
    expect([f.nodes, f.leaves, f.maxDepth]).toEqual([1, 1, 0]);
    const fixedStep = stepFacts('Fixed: split by triangle index');
    expect([fixedStep.f.nodes, fixedStep.f.leaves, fixedStep.f.maxDepth]).toEqual([31, 16, 4]);
    expect(f.noFallbackDepth).toBe(0);
    expect(f.noFallbackLargestLeaf).toBe(32);
    expect(f.noFallbackNodes).toBe(1);
    expect(f.fallbackDepth).toBe(4);
    expect(f.fallbackLargestLeaf).toBe(2);
    // Triangle tests per ray without the fallback: 32 for each ray that enters the fan's box (an f64 slab test
    // on the exact vertex bounds, written here), 0 for the others.
    const p = mesh.positions;
    const lo = [Infinity, Infinity, Infinity];
    const hi = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < p.length; i++) {
      lo[i % 3] = Math.min(lo[i % 3], p[i]);
      hi[i % 3] = Math.max(hi[i % 3], p[i]);
    }
    const bvh = buildBVH(mesh, { strategy: 'median', maxLeafSize: 2 });
    const rays = sampleRays(bvh, SAMPLE_RAYS, 5);
    let entering = 0;
    for (const r of rays) {
      let t0 = 0;
      let t1 = Infinity;
      const o = [r.ox, r.oy, r.oz];
      const d = [r.dx, r.dy, r.dz];
      for (let a = 0; a < 3; a++) {
        const u = (lo[a] - o[a]) / d[a];
        const v = (hi[a] - o[a]) / d[a];
        t0 = Math.max(t0, Math.min(u, v));
        t1 = Math.min(t1, Math.max(u, v));
      }
      if (t0 <= t1) entering++;
    }
    expect(f.noFallbackTriTests).toBeCloseTo((32 * entering) / rays.length, 1);
    expect(f.fallbackTriTests).toBeLessThan(f.noFallbackTriTests!);
  });
});

/** Box of the triangles under `node`, from the mesh's vertices (not the tree's stored boxes). */
function boxFromTriangles(bvh: BVH, mesh: Mesh, node: number): number[] {
  const b = [Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity];
  const visit = (n: number): void => {
    const meta = bvh.u32[8 * n + 7];
    if (meta < 4) {
      visit(n + 1);
      visit(bvh.u32[8 * n + 6]);
      return;
    }
    const first = bvh.u32[8 * n + 6];
    for (let k = first; k < first + (meta >>> 2); k++) {
      const t = bvh.primIndices[k];
      for (let c = 0; c < 3; c++) {
        const v = mesh.indices![3 * t + c];
        for (let a = 0; a < 3; a++) {
          b[a] = Math.min(b[a], mesh.positions[3 * v + a]);
          b[a + 3] = Math.max(b[a + 3], mesh.positions[3 * v + a]);
        }
      }
    }
  };
  visit(node);
  return b;
}

describe('pitfalls: overlapping siblings', () => {
  it("the median split's children overlap as their triangles' boxes say; the SAH's do not", () => {
    const failing = stepFacts('Overlapping siblings');
    const root = boxFromTriangles(failing.bvh, failing.mesh, 0);
    const l = boxFromTriangles(failing.bvh, failing.mesh, 1);
    const r = boxFromTriangles(failing.bvh, failing.mesh, failing.bvh.u32[6]);
    // The scene is flat (y = 0): the overlap is an area in x and z.
    const ox = Math.max(0, Math.min(l[3], r[3]) - Math.max(l[0], r[0]));
    const oz = Math.max(0, Math.min(l[5], r[5]) - Math.max(l[2], r[2]));
    const pct = (100 * ox * oz) / ((root[3] - root[0]) * (root[5] - root[2]));
    expect(failing.f.rootOverlapPct).toBeCloseTo(pct, 9);
    expect(pct).toBeGreaterThan(10);
    expect(failing.f.rootBothPct).toBeGreaterThan(0);
    const fixed = stepFacts('Fixed: the SAH splits between them');
    expect(fixed.f.rootOverlapPct).toBe(0);
    // Disjoint boxes in one plane: a ray crosses the plane once, so it can never enter both (hand argument).
    expect(fixed.f.rootBothPct).toBe(0);
    expect(fixed.f.overlapBoxTests).toBeLessThan(failing.f.overlapBoxTests!);
  });
});

describe('pitfalls: recursion vs a fixed stack', () => {
  it("the stack a ray needs and a recursion's nesting, from a recursive traversal written here", () => {
    const { f, mesh, bvh } = stepFacts('Recursion vs a fixed stack');
    const tris = gatherLeafTriangles(mesh, bvh.primIndices, new Float32Array(9 * bvh.primIndices.length));
    const pr = new PreparedRay();
    const rays = sampleRays(bvh, SAMPLE_RAYS, 5);
    let maxPending = 0;
    let maxCalls = 0;
    for (const r of rays) {
      prepareRay(pr, r.ox, r.oy, r.oz, r.dx, r.dy, r.dz, 0, Infinity, 0);
      let best = Infinity;
      let bestPrim = 0x7fffffff;
      const rec = (node: number, calls: number, pending: number): void => {
        maxCalls = Math.max(maxCalls, calls);
        maxPending = Math.max(maxPending, pending);
        const meta = bvh.u32[8 * node + 7];
        if (meta >= 4) {
          const first = bvh.u32[8 * node + 6];
          for (let k = first; k < first + (meta >>> 2); k++)
            if (intersectRayTriangleWatertight(pr, best, tris, 9 * k, 9 * k + 3, 9 * k + 6)) {
              const prim = bvh.primIndices[k];
              if (pr.t < best || prim < bestPrim) {
                best = pr.t;
                bestPrim = prim;
              }
            }
          return;
        }
        const a = node + 1;
        const b = bvh.u32[8 * node + 6];
        const ta = intersectRayAABB(pr, bvh.f32, 8 * a, farLimit(best));
        const tb = intersectRayAABB(pr, bvh.f32, 8 * b, farLimit(best));
        const [near, tNear, far, tFar] = tb < ta ? [b, tb, a, ta] : [a, ta, b, tb];
        if (tNear === Infinity) return;
        if (tFar === Infinity) return rec(near, calls + 1, pending);
        rec(near, calls + 1, pending + 1);
        if (tFar <= farLimit(best)) rec(far, calls + 1, pending);
      };
      if (intersectRayAABB(pr, bvh.f32, 0, Infinity) !== Infinity) rec(0, 1, 0);
    }
    expect(f.stackMaxNeeded).toBe(maxPending);
    // The ray drawn is the worst of them: its own stack reaches the deepest any of them needed.
    expect(f.maxStackDepth).toBe(maxPending);
    expect(f.recursionMaxCalls).toBe(maxCalls);
    expect(f.stackBound).toBe(treeDepth(bvh));
    expect(maxPending).toBeLessThanOrEqual(treeDepth(bvh));
  });
});

/** SAH cost (C_trav = C_tri = 1, over the root area) of a topology with boxes recomputed from `positions`. */
function sahFromScratch(bvh: BVH, positions: Float32Array): number {
  const area = (b: number[]) => {
    const dx = b[3] - b[0];
    const dy = b[4] - b[1];
    const dz = b[5] - b[2];
    return dx * dy + dy * dz + dz * dx;
  };
  let sum = 0;
  const box = (n: number): number[] => {
    const meta = bvh.u32[8 * n + 7];
    const b = [Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity];
    if (meta < 4) {
      const l = box(n + 1);
      const r = box(bvh.u32[8 * n + 6]);
      for (let a = 0; a < 3; a++) {
        b[a] = Math.min(l[a], r[a]);
        b[a + 3] = Math.max(l[a + 3], r[a + 3]);
      }
      sum += area(b);
      return b;
    }
    const first = bvh.u32[8 * n + 6];
    for (let k = first; k < first + (meta >>> 2); k++) {
      const t = bvh.primIndices[k];
      for (let c = 0; c < 9; c++) {
        const a = c % 3;
        b[a] = Math.min(b[a], positions[9 * t + c]);
        b[a + 3] = Math.max(b[a + 3], positions[9 * t + c]);
      }
    }
    sum += area(b) * (meta >>> 2);
    return b;
  };
  const root = box(0);
  return sum / area(root);
}

describe('pitfalls: refitting forever', () => {
  it('the quality ratio after the drift, from boxes recomputed from scratch over the built topology', () => {
    const { f, mesh } = stepFacts('Refitting forever');
    const frame = resolveStep(lesson, stepIndex('Refitting forever')).motion!.frame;
    const motion = makeDriftApart(mesh, DRIFT_SEED, DRIFT_PARTS);
    const soup: Mesh = { positions: motion.rest.slice(), indices: null };
    const built = buildBVH(soup, { strategy: 'sah-binned', maxLeafSize: 4 });
    const before = sahFromScratch(built, soup.positions);
    driftApartAt(motion, frame / FRAME_RATE, soup.positions);
    const after = sahFromScratch(built, soup.positions);
    expect(f.driftFrames).toBe(frame);
    expect(f.driftQuality).toBeCloseTo(after / before, 4);
    expect(f.driftQuality).toBeGreaterThan(1.3);
    expect(f.driftBoxEnd).toBeGreaterThan(f.driftBoxStart!);
    expect(f.driftBoxRebuilt).toBeLessThan(f.driftBoxEnd!);
  });

  it('the threshold policy: its rebuilds, replayed here frame by frame with boxes from scratch', () => {
    const n = stepIndex('Fixed: rebuild past a threshold');
    const s = resolveStep(lesson, n);
    const { f, mesh } = stepFacts('Fixed: rebuild past a threshold');
    const motion = makeDriftApart(mesh, DRIFT_SEED, DRIFT_PARTS);
    const soup: Mesh = { positions: motion.rest.slice(), indices: null };
    let tree = buildBVH(soup, { strategy: 'sah-binned', maxLeafSize: 4 });
    let base = sahFromScratch(tree, soup.positions);
    let rebuilds = 0;
    for (let k = 1; k <= s.motion!.frame; k++) {
      driftApartAt(motion, k / FRAME_RATE, soup.positions);
      if (sahFromScratch(tree, soup.positions) / base > s.motion!.threshold!) {
        tree = buildBVH(soup, { strategy: 'sah-binned', maxLeafSize: 4 });
        base = sahFromScratch(tree, soup.positions);
        rebuilds++;
      }
    }
    expect(f.driftRebuilds).toBe(rebuilds);
    expect(rebuilds).toBeGreaterThan(0);
    expect(f.driftPolicyQuality).toBeCloseTo(sahFromScratch(tree, soup.positions) / base, 4);
    expect(f.driftPolicyBoxTests).toBeLessThan(f.driftBoxEnd!);
  });
});

describe('wide BVHs and the FAQ: the figures on the bunny', () => {
  it('wide trees are shallower with fewer fetches, answers checked against brute force on the same rays', async () => {
    const mesh = meshes.get('bunny')!;
    const wide = findLesson('wide-bvh')!;
    const s = resolveStep(wide, 0);
    const cache = new TreeCache(mesh);
    const f = measureFacts(cache, {
      strategy: s.strategy,
      bins: s.bins,
      leafSize: s.leafSize,
      ray: null,
      measure: ['wide'],
    });
    const bvh = cache.get(s.strategy, s.bins, s.leafSize).bvh;
    expect(f.binaryLevels).toBe(treeDepth(bvh));
    // log4 and log8 of the leaves bound the depth from below; the binary depth from above.
    expect(f.wide4Levels).toBeLessThan(f.binaryLevels!);
    expect(f.wide8Levels).toBeLessThanOrEqual(f.wide4Levels!);
    expect(f.wide4Fetches).toBeLessThan(f.binaryFetches!);
    expect(f.wide8Fetches).toBeLessThan(f.wide4Fetches!);
    expect(f.binaryBytes).toBe(32 * bvh.nodeCount);
  });

  it('each triangle in exactly one leaf; the nearest-point query tests far fewer triangles than there are', () => {
    const mesh = meshes.get('bunny')!;
    const cache = new TreeCache(mesh);
    const f = measureFacts(cache, { strategy: 'sah-binned', bins: 16, leafSize: 4, ray: null, measure: ['faq'] });
    expect(f.minLeafRefs).toBe(1);
    expect(f.maxLeafRefs).toBe(1);
    expect(f.nearestTriTests).toBeLessThan(f.triangles! / 10);
  });
});

describe('check yourself: every answer judged on a count, never on a timing', () => {
  const cy = findLesson('check-yourself')!;
  /** The facts of step n measured twice, from scratch (a fresh cache: new trees, new timings). */
  function twice(n: number): [Facts, Facts] {
    const s = resolveStep(cy, n);
    const mesh = meshes.get(s.scene)!;
    const req = factsRequestOf(s, measuresOf(cy.steps[n]));
    return [measureFacts(new TreeCache(mesh), req), measureFacts(new TreeCache(mesh), req)];
  }

  it('box tests per triangle test: the counts of a recorded traversal over the same rays, the same on every run', () => {
    const n = cy.steps.findIndex((s) => s.title === 'Why axis-aligned boxes?');
    const [a, b] = twice(n);
    const s = resolveStep(cy, n);
    const mesh = meshes.get(s.scene)!;
    const bvh = buildBVH(mesh, { strategy: s.strategy, bins: s.bins, maxLeafSize: s.leafSize });
    const rays = sampleRays(bvh, SAMPLE_RAYS, 5);
    // A second count: the instrumented traversal's own counters (not the fast path the lesson counts with).
    const c = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
    const hit = { t: 0, prim: 0, u: 0, v: 0 };
    for (const r of rays) recordTraversal(bvh, mesh, r, hit, new CountingRecorder(), { counters: c });
    expect(a.faqBoxTests).toBe(c.boxTests / rays.length);
    expect(a.faqTriTests).toBe(c.triangleTests / rays.length);
    expect(b.boxesPerTriangleTest).toBe(a.boxesPerTriangleTest);
    // The timings moved between the two runs or not; the right answer did not.
    expect(correctChoices(cy.steps[n], b)).toEqual(correctChoices(cy.steps[n], a));
    expect(correctChoices(cy.steps[n], a)).toHaveLength(1);
  });

  it("refit against rebuild: the work counted from the tree's shape, against a recursion written here", () => {
    const n = cy.steps.findIndex((s) => s.title === 'How is a BVH updated when things move?');
    const [a, b] = twice(n);
    expect(correctChoices(cy.steps[n], b)).toEqual(correctChoices(cy.steps[n], a));
    expect(cy.steps[n].question!.choices[correctChoices(cy.steps[n], a)[0]].label).toBe('refitting');
    // The same counts on a tree built here: a rebuild passes over each node's triangles (the size of its subtree,
    // counted by recursion), a refit reads each leaf's triangles and each inner node's two children.
    const bvh = buildBVH(meshes.get('bunny')!, { strategy: 'sah-binned', maxLeafSize: 4 });
    let rebuild = 0;
    let refitReads = 0;
    const under = (node: number): number => {
      const meta = bvh.u32[8 * node + 7];
      const count = meta >= 4 ? meta >>> 2 : under(node + 1) + under(bvh.u32[8 * node + 6]);
      refitReads += meta >= 4 ? count : 2;
      rebuild += count;
      return count;
    };
    under(0);
    expect(updateWork(bvh)).toEqual({ refit: refitReads, rebuild });
    expect(rebuild).toBeGreaterThan(refitReads);
  });

  it('no question of the lesson is judged on a timed fact', () => {
    const timed = /Ms$|ms|^ns|speedRatio|Mrays|Cost$|boxTimePct/;
    for (let n = 0; n < cy.steps.length; n++) {
      const q = cy.steps[n].question;
      if (!q) continue;
      const [a] = twice(n);
      // Every timed fact set to nonsense (and 0): the verdict does not move.
      for (const wild of [0, 1e9]) {
        const b: Facts = { ...a };
        for (const k of Object.keys(b))
          if (timed.test(k) && typeof b[k as keyof Facts] === 'number') (b as Record<string, number>)[k] = wild;
        expect(correctChoices(cy.steps[n], b), `${cy.steps[n].title}`).toEqual(correctChoices(cy.steps[n], a));
      }
    }
  });
});
