/**
 * The pitfalls lesson shows each failure on screen, not only in its narration: the page's own BVH worker builds the
 * failing tree (the median without its coincident-centroid fallback) and records the failing ray (unpadded boxes,
 * Moller-Trumbore), and the next step shows the fix. Every figure checked here comes from the core run in Node on
 * the same scene with the same options: the tree's words (debug-tree) and the tree view's nodes, the recorded ray's
 * answer and counts, and the failing and fixed numbers the narration gives (the lessons worker's, measured apart
 * from the page's worker).
 */
import { expect, test, type Page } from '@playwright/test';
import bunny from 'bunny';
import { stepShown, watchErrors } from './lesson-helpers';
import { buildBVH, closestHit, type BVH, type Mesh } from '../../src/core/index';
import { CountingRecorder } from '../../src/core/record/counting';
import { recordTraversal } from '../../src/core/record/traverse';
import { LESSONS } from '../../src/lessons/index';
import { factsRequestOf, measuresOf, resolveStep } from '../../src/lessons/engine';
import { measureFacts, toCoreRay, TreeCache } from '../../src/lessons/measure';
import { findScene } from '../../src/scenes/registry';
import { teachingMesh } from '../../src/scenes/teaching';
import type { Facts } from '../../src/lessons/facts';
import type { TriangleTest } from '../../src/core/types';
import { formatFact } from '../../src/lessons/narrate';

/** The trace panel's agreement line, whichever core answers the scene's fast queries (both must agree with Node). */
const AGREE = '(Both cores agree|The fast TypeScript query and the recorded traversal agree)';

/** A fact as the narration writes it without a format (grouped integers). */
const fmt = (v: number | undefined) => formatFact(v!, undefined);

const lesson = LESSONS.find((l) => l.id === 'pitfalls')!;
const stepOf = (title: string) => {
  const n = lesson.steps.findIndex((s) => s.title === title);
  expect(n, title).toBeGreaterThanOrEqual(0);
  return n;
};

/** A teaching scene's mesh, generated here as its loader does (the loader itself needs Vite). */
function sceneMesh(id: string): Mesh {
  const src = findScene(id)!.source;
  if (src.kind !== 'teaching') throw new Error(`${id} is not a teaching scene`);
  return teachingMesh(src.generator, src.seed);
}

/** The facts the lessons worker measures for step n, measured here in Node. */
function nodeFacts(n: number): { f: Facts; mesh: Mesh; bvh: BVH } {
  const s = resolveStep(lesson, n);
  const mesh = sceneMesh(s.scene);
  const cache = new TreeCache(mesh);
  const f = measureFacts(cache, factsRequestOf(s, measuresOf(lesson.steps[n])));
  return { f, mesh, bvh: cache.get(s.strategy, s.bins, s.leafSize, s.coincidentFallback).bvh };
}

/** The words of the page worker's scene tree (debug-tree). */
async function treeWords(page: Page): Promise<{ nodes: number[]; prims: number[] }> {
  return page.evaluate(async () => {
    const s = (window as unknown as { __bvhlabSession: import('../../src/app/session').Session }).__bvhlabSession;
    const t = await s.client.debugTree();
    return { nodes: Array.from(t.nodes), prims: Array.from(t.primIndices) };
  });
}

/** The tree on screen is `bvh`: the worker's words, the tree view's nodes and its summary line. */
async function expectTreeOnScreen(page: Page, bvh: BVH, depth: number): Promise<void> {
  const words = await treeWords(page);
  expect(words.nodes).toEqual(Array.from(bvh.u32.subarray(0, 8 * bvh.nodeCount)));
  expect(words.prims).toEqual(Array.from(bvh.primIndices));
  await expect(page.getByTestId('tree-svg').locator('rect[data-node]')).toHaveCount(bvh.nodeCount);
  await expect(page.getByTestId('tree-info')).toHaveText(`${bvh.nodeCount} nodes, all ${depth + 1} levels`);
  await expect(page.getByTestId('stat-nodes')).toHaveText(String(bvh.nodeCount));
  await expect(page.getByTestId('stat-maxDepth')).toHaveText(String(depth));
}

/** The ray the step records, traced here with the recorded traversal and the same options. */
function traced(bvh: BVH, mesh: Mesh, n: number) {
  const s = resolveStep(lesson, n);
  const h = { t: Infinity, prim: -1, u: 0, v: 0 };
  const c = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
  const triangle: TriangleTest = s.triangle;
  recordTraversal(bvh, mesh, toCoreRay(s.ray!), h, new CountingRecorder(), {
    triangle,
    unpaddedBoxes: s.unpaddedBoxes,
    counters: c,
  });
  const fast = { t: Infinity, prim: -1, u: 0, v: 0 };
  closestHit(bvh, mesh, toCoreRay(s.ray!), fast, { triangle });
  return { hit: h, counters: c, fast };
}

async function answerRight(page: Page): Promise<void> {
  await page.locator('[data-testid^="lesson-choice-"][data-correct="true"]').click();
  await expect(page.getByTestId('lesson-reveal')).toHaveAttribute('data-verdict', 'right');
}

test('coincident centroids: the page builds and draws the one-leaf tree, then the fallback tree', async ({ page }) => {
  const errors = watchErrors(page);
  const failing = stepOf('Coincident centroids: the split that cannot split');
  const { f, bvh } = nodeFacts(failing);
  expect(bvh.nodeCount).toBe(1);
  await page.goto(`./?lesson=pitfalls&step=${failing}`);
  await stepShown(page, 'pitfalls', failing, 'centroid-fan');
  expect(await page.evaluate(() => window.__bvhlab!.state()!)).toMatchObject({
    mode: 'build',
    strategy: 'median',
    coincidentFallback: false,
  });
  await expectTreeOnScreen(page, bvh, 0);
  // The 3D view draws that one box.
  await expect.poll(() => page.evaluate(async () => (await window.__bvhlab!.drawnBoxes()).nodes)).toEqual([0]);
  const narration = page.getByTestId('lesson-narration');
  await expect(narration).toContainText(`${fmt(f.nodes)} node, ${fmt(f.leaves)} leaf`);
  await answerRight(page);
  await expect(page.getByTestId('lesson-reveal')).toContainText(
    `Depth ${fmt(f.noFallbackDepth)}, one leaf of ${fmt(f.noFallbackLargestLeaf)} triangles: every ray that reaches it tests all ${f.noFallbackTriTests!.toFixed(1)} triangles.`,
  );

  // Fixed: the same builder with its fallback, drawn four levels deep.
  await page.getByTestId('lesson-next').click();
  await stepShown(page, 'pitfalls', failing + 1, 'centroid-fan');
  const fixed = nodeFacts(failing + 1);
  expect(fixed.bvh.nodeCount).toBe(31);
  await expectTreeOnScreen(page, fixed.bvh, 4);
  // The build's recording ends on its last step: every box of the tree drawn (the depth range covers all levels).
  await expect.poll(() => page.evaluate(async () => (await window.__bvhlab!.drawnBoxes()).nodes.length)).toBe(31);
  await expect(narration).toContainText(
    `Depth ${fmt(fixed.f.noFallbackDepth)} became ${fmt(fixed.f.fallbackDepth)}, the largest leaf ${fmt(fixed.f.noFallbackLargestLeaf)} triangles became ${fmt(fixed.f.fallbackLargestLeaf)}; over ${fmt(fixed.f.fanRays)} rays, triangle tests per ray fell from ${fixed.f.noFallbackTriTests!.toFixed(1)} to ${fixed.f.fallbackTriTests!.toFixed(1)}`,
  );
  expect(errors).toEqual([]);
});

test('unpadded boxes: the ray drawn misses through the shared edge, then the padded box keeps it', async ({ page }) => {
  const errors = watchErrors(page);
  const failing = stepOf('Boxes that hug their triangles');
  const { f, mesh, bvh } = nodeFacts(failing);
  const lost = traced(bvh, mesh, failing);
  // The failing case, as the core says in Node: the recording finds nothing, the padded fast query a triangle.
  expect(lost.hit.prim).toBe(-1);
  expect(lost.fast.prim).toBeGreaterThanOrEqual(0);
  await page.goto(`./?lesson=pitfalls&step=${failing}`);
  await stepShown(page, 'pitfalls', failing, 'shared-edges');
  expect(await page.evaluate(() => window.__bvhlab!.state()!.unpaddedBoxes)).toBe(true);
  const agreement = page.getByTestId('ray-agreement');
  await expect(agreement).toHaveText(
    new RegExp(
      `^Recorded with unpadded boxes: no hit after ${lost.counters.boxTests} box and ${lost.counters.triangleTests} triangle tests; the (TypeScript|WASM) query, with padded boxes, finds triangle ${lost.fast.prim} at t = `,
    ),
  );
  // The player steps through that traversal: its last step is the recording's.
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.recorded)).toBe(true);
  const snap = await page.evaluate(() => window.__bvhlab!.app()!);
  expect(snap.length).toBeGreaterThan(0);
  await answerRight(page);
  await expect(page.getByTestId('lesson-reveal')).toContainText(
    `${fmt(f.unpaddedLeaks)} of ${fmt(f.edgeRays)} rays (${f.unpaddedLeakPct!.toFixed(1)}%) found no hit, or a hit behind the sheet.`,
  );
  await expect(page.getByTestId('lesson-reveal')).toContainText('The ray drawn is one of them: with unpadded boxes');

  // Fixed: the same ray with the core's padded test hits.
  await page.getByTestId('lesson-next').click();
  await stepShown(page, 'pitfalls', failing + 1, 'shared-edges');
  const kept = traced(bvh, mesh, failing + 1);
  expect(kept.hit.prim).toBe(lost.fast.prim);
  await expect(agreement).toHaveText(
    new RegExp(
      `^${AGREE}: triangle ${kept.hit.prim} at t = .*, after the same ${kept.counters.boxTests} box and ${kept.counters.triangleTests} triangle tests\\.$`,
    ),
  );
  const fixed = nodeFacts(failing + 1);
  await expect(page.getByTestId('lesson-narration')).toContainText(
    `The same ${fmt(fixed.f.edgeRays)} rays: ${fmt(fixed.f.unpaddedLeaks)} lost with the article's test, ${fmt(fixed.f.paddedLeaks)} with the padded one.`,
  );
  await expect(page.getByTestId('lesson-narration')).toContainText(`hits triangle ${kept.hit.prim} at t = `);
  expect(errors).toEqual([]);
});

test('Moller-Trumbore: the ray drawn slips between two triangles, then the watertight test catches it', async ({
  page,
}) => {
  const errors = watchErrors(page);
  const failing = stepOf('Moller-Trumbore vs watertight');
  const { f, mesh, bvh } = nodeFacts(failing);
  const leak = traced(bvh, mesh, failing);
  expect(leak.hit.prim).toBe(-1);
  await page.goto(`./?lesson=pitfalls&step=${failing}`);
  await stepShown(page, 'pitfalls', failing, 'shared-edges');
  expect(await page.evaluate(() => window.__bvhlab!.state()!.triangle)).toBe('moller');
  const agreement = page.getByTestId('ray-agreement');
  await expect(agreement).toHaveText(
    new RegExp(
      `^${AGREE}: the ray hits nothing, after the same ${leak.counters.boxTests} box and ${leak.counters.triangleTests} triangle tests\\.$`,
    ),
  );
  await answerRight(page);
  await expect(page.getByTestId('lesson-reveal')).toContainText(
    `Moller-Trumbore let ${fmt(f.mollerLeaks)} of ${fmt(f.edgeRays)} rays through (${f.mollerLeakPct!.toFixed(1)}%); the watertight test ${fmt(f.watertightLeaks)}.`,
  );
  await expect(page.getByTestId('lesson-reveal')).toContainText(
    `it tested ${fmt(leak.counters.triangleTests)} triangles and hit none.`,
  );

  await page.getByTestId('lesson-next').click();
  await stepShown(page, 'pitfalls', failing + 1, 'shared-edges');
  const caught = traced(bvh, mesh, failing + 1);
  expect(caught.hit.prim).toBeGreaterThanOrEqual(0);
  await expect(agreement).toHaveText(
    new RegExp(
      `^${AGREE}: triangle ${caught.hit.prim} at t = .*, after the same ${caught.counters.boxTests} box and ${caught.counters.triangleTests} triangle tests\\.$`,
    ),
  );
  expect(await page.evaluate(() => window.__bvhlab!.state()!.triangle)).toBe('watertight');
  await expect(page.getByTestId('lesson-narration')).toContainText(
    `${fmt(f.mollerLeaks)} leaks with Moller-Trumbore, ${fmt(f.watertightLeaks)} with the watertight test.`,
  );
  expect(errors).toEqual([]);
});

test('leaving the lesson drops the failing variants: the page builds and traces the real way again', async ({
  page,
}) => {
  const failing = stepOf('Coincident centroids: the split that cannot split');
  await page.goto(`./?lesson=pitfalls&step=${failing}`);
  await stepShown(page, 'pitfalls', failing, 'centroid-fan');
  await page.getByTestId('lesson-leave').click();
  await expect(page.locator('body')).not.toHaveAttribute('data-lesson', 'pitfalls');
  expect(await page.evaluate(() => window.__bvhlab!.state()!)).toMatchObject({
    coincidentFallback: true,
    unpaddedBoxes: false,
    triangle: 'watertight',
  });
  const fan = sceneMesh('centroid-fan');
  const real = buildBVH(fan, { strategy: 'median', maxLeafSize: 2 });
  await expect(page.getByTestId('stat-nodes')).toHaveText(String(real.nodeCount));
});

test('no pruning, far child first: the ray drawn starts with both mistakes; unticking them records the real walk', async ({
  page,
}) => {
  const errors = watchErrors(page);
  const n = stepOf('No pruning, far child first (lesson 6)');
  const s = resolveStep(lesson, n);
  expect([s.farFirst, s.noClosestHitPruning]).toEqual([true, true]);
  // The scene's mesh (the npm bunny) and the step's tree, built here; the ray recorded both ways.
  const b = bunny as unknown as { positions: number[][]; cells: number[][] };
  const mesh = { positions: new Float32Array(b.positions.flat()), indices: new Uint32Array(b.cells.flat()) };
  const bvh = buildBVH(mesh, { strategy: s.strategy, bins: s.bins, maxLeafSize: s.leafSize });
  const count = (opts: { farFirst?: boolean; noClosestHitPruning?: boolean }) => {
    const c = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
    const h = { t: Infinity, prim: -1, u: 0, v: 0 };
    recordTraversal(bvh, mesh, toCoreRay(s.ray!), h, new CountingRecorder(), { ...opts, counters: c });
    return { boxes: c.boxTests, prim: h.prim };
  };
  const wrong = count({ farFirst: true, noClosestHitPruning: true });
  const right = count({});
  expect(wrong.boxes).toBeGreaterThan(right.boxes);
  expect(wrong.prim).toBe(right.prim);
  await page.goto(`./?lesson=pitfalls&step=${n}`);
  await stepShown(page, 'pitfalls', n, 'bunny');
  await expect(page.getByTestId('lesson-toggle-farFirst')).toBeChecked();
  await expect(page.getByTestId('lesson-toggle-noClosestHitPruning')).toBeChecked();
  const boxes = page.getByTestId('ray-box-tests');
  await expect(boxes).toHaveText(`${wrong.boxes} of ${wrong.boxes}`);
  await expect(page.getByTestId('ray-agreement')).toHaveText(
    /^Recorded with the far child first and no closest-hit pruning: the same answer/,
  );
  await page.getByTestId('lesson-toggle-farFirst').uncheck();
  await page.getByTestId('lesson-toggle-noClosestHitPruning').uncheck();
  await expect(boxes).toHaveText(`${right.boxes} of ${right.boxes}`);
  await expect(page.getByTestId('ray-agreement')).toHaveText(new RegExp(`^${AGREE}: triangle ${right.prim} at t = `));
  expect(errors).toEqual([]);
});

test('recursion vs a fixed stack: the ray drawn is the one that needs the deepest stack, as Node counts it', async ({
  page,
}) => {
  const n = stepOf('Recursion vs a fixed stack');
  const s = resolveStep(lesson, n);
  const b = bunny as unknown as { positions: number[][]; cells: number[][] };
  const mesh = { positions: new Float32Array(b.positions.flat()), indices: new Uint32Array(b.cells.flat()) };
  const f = measureFacts(new TreeCache(mesh), factsRequestOf(s, measuresOf(lesson.steps[n])));
  expect(f.maxStackDepth).toBe(f.stackMaxNeeded);
  await page.goto(`./?lesson=pitfalls&step=${n}`);
  await stepShown(page, 'pitfalls', n, 'bunny');
  await expect(page.getByTestId('lesson-narration')).toContainText(`grow to ${fmt(f.stackMaxNeeded)} pending nodes`);
  // The page's worker records the step's ray: the deepest its stack gets, step by step, is that figure.
  const deepest = await page.evaluate(async (ray) => {
    const tl = await window.__bvhlabSession!.recordRay(ray);
    let most = 0;
    for (let k = 0; k < tl.length; k++) most = Math.max(most, tl.step(1).stack.length);
    return most;
  }, toCoreRay(s.ray!));
  expect(deepest).toBe(f.stackMaxNeeded);
});
