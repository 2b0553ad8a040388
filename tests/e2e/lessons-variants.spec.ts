/**
 * The second half's 2D pictures end to end (Chromium, production build), each against the same computation run
 * here in Node on the same scene:
 *  - LBVH: the Morton picture draws one point per centroid and the curve through them; its sorted order, root split
 *    count and split bit equal morton2D on the flat scene's primitive bounds;
 *  - BVH vs other structures: after the prediction, the counts table (kd-tree, grid, quadtree references and
 *    straddlers) equals the 2D builders run in Node, and switching to the grid numbers exactly its straddlers.
 */
import { expect, test } from '@playwright/test';
import { computePrimData } from '../../src/core/build/common';
import { trianglesFromAbove } from '../../src/lessons/measure-structures';
import { morton2D } from '../../src/lessons/morton2d';
import { buildGrid2D, buildKdTree2D, buildQuadtree2D, partitionCounts } from '../../src/lessons/structures2d';
import { findScene } from '../../src/scenes/registry';
import { teachingMesh } from '../../src/scenes/teaching';

/** The flat scene's mesh, generated here as its loader does (the loader itself needs Vite). */
function flatMesh() {
  const src = findScene('flat-2d')!.source;
  if (src.kind !== 'teaching') throw new Error('flat-2d is a teaching scene');
  return teachingMesh(src.generator, src.seed);
}

test('the LBVH picture: the Z curve through the centroids, sorted and split as computed in Node', async ({ page }) => {
  const mesh = flatMesh();
  const m = morton2D(Float32Array.from(computePrimData(mesh).bounds), 1);
  await page.goto('./?lesson=lbvh&step=0');
  const panel = page.getByTestId('lesson-2d');
  await expect(page.getByTestId('lesson-panel')).toHaveAttribute('data-facts', 'ready', { timeout: 60_000 });
  await expect(panel).toHaveAttribute('data-panel', 'morton');
  await expect(panel.locator('.morton-point')).toHaveCount(m.order.length);
  await expect(panel.locator('polyline.morton-curve')).toHaveCount(1);
  await expect(panel).toHaveAttribute('data-morton-order', Array.from(m.order).join(','));
  await expect(panel).toHaveAttribute('data-morton-left', String(m.splits[0].nLeft));
  await expect(panel).toHaveAttribute('data-morton-bit', String(m.splits[0].bit));
  await expect(page.getByTestId('morton-codes').locator('li')).toHaveCount(m.order.length);
  // Depth 0 shows the root cut only; the "show me" of step 3 shows every cut.
  await expect(panel.locator('.morton-split')).toHaveCount(1);
  // Two steps on by keyboard (N), to the task, done by its "show me".
  await page.getByTestId('lesson-narration').click();
  await page.keyboard.press('n');
  await page.keyboard.press('n');
  await expect(page.locator('body')).toHaveAttribute('data-lesson-step', '2');
  await expect(page.getByTestId('lesson-panel')).toHaveAttribute('data-facts', 'ready');
  await page.getByTestId('lesson-show-me').click();
  await expect(page.getByTestId('lesson-task-done')).toBeVisible();
  await expect(panel.locator('.morton-split')).toHaveCount(m.splits.filter((s) => s.bit >= 0).length);
});

test('the structures picture: references and straddlers of kd-tree, grid and quadtree as computed in Node', async ({
  page,
}) => {
  const tris = trianglesFromAbove(flatMesh());
  const n = tris.length / 6;
  const want = {
    kd: partitionCounts(buildKdTree2D(tris, 1), n),
    grid: partitionCounts(buildGrid2D(tris), n),
    quad: partitionCounts(buildQuadtree2D(tris, 1), n),
  };
  await page.goto('./?lesson=structures&step=1');
  await expect(page.getByTestId('lesson-panel')).toHaveAttribute('data-facts', 'ready', { timeout: 60_000 });
  // The picture waits for the prediction.
  await expect(page.getByTestId('lesson-2d')).toBeHidden();
  await page.locator('[data-testid^="lesson-choice-"][data-correct="true"]').click();
  const table = page.getByTestId('structure-counts');
  const cell = (k: string, c: string) => table.locator(`tr[data-structure="${k}"] td[data-count="${c}"]`);
  await expect(cell('bvh', 'refs')).toHaveText(String(n));
  await expect(cell('bvh', 'straddlers')).toHaveText('0');
  for (const k of ['kd', 'grid', 'quad'] as const) {
    await expect(cell(k, 'cells')).toHaveText(String(want[k].cells));
    await expect(cell(k, 'refs')).toHaveText(String(want[k].refs));
    await expect(cell(k, 'straddlers')).toHaveText(String(want[k].straddlers));
    await expect(cell(k, 'overlaps')).toHaveText('0');
  }
  expect(want.kd.refs).toBeGreaterThan(n);
  const panel = page.getByTestId('lesson-2d');
  await expect(panel.locator('.ref-count')).toHaveCount(want.kd.straddlers);
  await page.getByTestId('structure-grid').click();
  await expect(panel).toHaveAttribute('data-structure', 'grid');
  await expect(panel.locator('.ref-count')).toHaveCount(want.grid.straddlers);
  await expect(page.getByTestId('structure-grid')).toBeFocused();
});
