/**
 * The engine that builds the tree: auto picks the WASM core for meshes above its measured threshold, the user can
 * force either core from the panel or the URL (?engine=ts|wasm), and the stats say which core built the tree and
 * which core answers its rays (the heatmap and the fast answer of a cast ray).
 */
import { expect, test, type Page } from '@playwright/test';
import bunny from 'bunny';
import { buildBVH } from '../../src/core/index';

/** The words of the worker's scene tree (node array, leaf-order index), through the test aid debug-tree. */
async function treeWords(page: Page): Promise<{ nodes: number[]; prims: number[] }> {
  return page.evaluate(async () => {
    const s = (window as unknown as { __bvhlabSession: import('../../src/app/session').Session }).__bvhlabSession;
    const t = await s.client.debugTree();
    return { nodes: Array.from(t.nodes), prims: Array.from(t.primIndices) };
  });
}

test('auto builds the bunny with the WASM core and says so', async ({ page }) => {
  await page.goto('./?scene=bunny');
  await expect(page.locator('body')).toHaveAttribute('data-scene', 'bunny');
  await expect(page.getByTestId('engine-select')).toHaveValue('auto');
  await expect(page.getByTestId('stat-buildMs')).toHaveText(/^\d+(\.\d)? ms \(wasm\)$/);
  await expect(page.getByTestId('stat-rays')).toHaveText('wasm');
  // The WASM core's tree is the TS core's, word for word: built here in Node from the same npm bunny with the
  // scene's settings (median, 4 per leaf).
  const b = bunny as unknown as { positions: number[][]; cells: number[][] };
  const mesh = { positions: new Float32Array(b.positions.flat()), indices: new Uint32Array(b.cells.flat()) };
  const ts = buildBVH(mesh, { strategy: 'median', maxLeafSize: 4 });
  const words = await treeWords(page);
  expect(words.nodes.length).toBe(ts.nodeCount * 8);
  expect(words.nodes).toEqual(Array.from(ts.u32.subarray(0, ts.nodeCount * 8)));
  expect(words.prims).toEqual(Array.from(ts.primIndices));
});

test('?engine=ts builds with the TypeScript core', async ({ page }) => {
  await page.goto('./?scene=bunny&engine=ts');
  await expect(page.locator('body')).toHaveAttribute('data-scene', 'bunny');
  await expect(page.getByTestId('engine-select')).toHaveValue('ts');
  await expect(page.getByTestId('stat-buildMs')).toHaveText(/ms \(ts\)$/);
  await expect(page.getByTestId('stat-rays')).toHaveText('ts');
});

test('choosing an engine in the panel rebuilds the scene with it and keeps the choice in the URL', async ({ page }) => {
  await page.goto('./?scene=dragon-11k');
  await expect(page.locator('body')).toHaveAttribute('data-scene', 'dragon-11k');
  await expect(page.getByTestId('stat-buildMs')).toHaveText(/\(wasm\)$/);
  const wasmTree = await treeWords(page);
  await page.getByTestId('engine-select').selectOption('ts');
  await expect(page.getByTestId('stat-buildMs')).toHaveText(/\(ts\)$/);
  await expect(page.getByTestId('stat-rays')).toHaveText('ts');
  expect(new URL(page.url()).searchParams.get('engine')).toBe('ts');
  expect(new URL(page.url()).searchParams.get('scene')).toBe('dragon-11k');
  await expect(page.getByTestId('stat-triangles')).toHaveText('11,102');
  // Same builder, same settings: the two cores build the same tree, word for word (boxes, links, counts, index).
  const tsTree = await treeWords(page);
  expect(tsTree.nodes.length).toBeGreaterThan(8 * 1000);
  expect(tsTree.nodes).toEqual(wasmTree.nodes);
  expect(tsTree.prims).toEqual(wasmTree.prims);
});
