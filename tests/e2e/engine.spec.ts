/**
 * The engine that builds the tree: auto picks the WASM core for meshes above its measured threshold, the user can
 * force either core from the panel or the URL (?engine=ts|wasm), and the stats say which core built the tree and
 * which core answers its rays (the heatmap and the fast answer of a cast ray).
 */
import { expect, test } from '@playwright/test';

test('auto builds the bunny with the WASM core and says so', async ({ page }) => {
  await page.goto('./?scene=bunny');
  await expect(page.locator('body')).toHaveAttribute('data-scene', 'bunny');
  await expect(page.getByTestId('engine-select')).toHaveValue('auto');
  await expect(page.getByTestId('stat-buildMs')).toHaveText(/^\d+(\.\d)? ms \(wasm\)$/);
  await expect(page.getByTestId('stat-rays')).toHaveText('wasm');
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
  const nodesBefore = await page.getByTestId('stat-nodes').textContent();
  await page.getByTestId('engine-select').selectOption('ts');
  await expect(page.getByTestId('stat-buildMs')).toHaveText(/\(ts\)$/);
  await expect(page.getByTestId('stat-rays')).toHaveText('ts');
  expect(new URL(page.url()).searchParams.get('engine')).toBe('ts');
  expect(new URL(page.url()).searchParams.get('scene')).toBe('dragon-11k');
  // Same builder, same settings: the two cores build the same tree.
  await expect(page.getByTestId('stat-nodes')).toHaveText(nodesBefore!);
  await expect(page.getByTestId('stat-triangles')).toHaveText('11,102');
});
