/**
 * A scene runs only the effects it declares: the centroid fan is a build-only scene, so no ray is offered,
 * clicking the view casts nothing, and the page stays still; the bunny declares rays and offers them.
 */
import { expect, test } from '@playwright/test';

test('a build-only scene offers no ray and computes none', async ({ page }) => {
  await page.goto('./?scene=centroid-fan');
  await expect(page.locator('body')).toHaveAttribute('data-scene', 'centroid-fan');
  await expect(page.getByTestId('mode-ray')).toBeHidden();
  await expect(page.getByTestId('mode-heatmap')).toBeHidden();
  await expect(page.getByTestId('mode-build')).toBeChecked();

  // A click on the view would aim a ray in a scene with rays; here nothing is recorded.
  const canvas = page.getByTestId('view-canvas');
  const box = (await canvas.boundingBox())!;
  await page.mouse.click(box.x + box.width / 2, box.y + box.height / 2);
  await page.waitForTimeout(500);
  const snap = await page.evaluate(() => window.__bvhlab!.app()!);
  expect(snap.mode).toBe('build');
  expect(snap.ray).toBeNull();
  expect(snap.recorded).toBe(false);

  // Settled: no frames are drawn while nothing changes. The click's hover highlight is one frame, which the render
  // worker reports after it drew it (a cold SwiftShader may take a while): wait until no frame is asked for or in
  // flight, then nothing may be drawn.
  const frames = () => page.evaluate(() => window.__bvhlab!.renderCount());
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.renderPending())).toBe(false);
  const before = await frames();
  await page.waitForTimeout(1500);
  expect(await frames()).toBe(before);
  expect(await page.evaluate(() => window.__bvhlab!.renderPending())).toBe(false);
});

test('a scene that declares rays offers the ray and heatmap modes', async ({ page }) => {
  await page.goto('./?scene=bunny');
  await expect(page.locator('body')).toHaveAttribute('data-scene', 'bunny');
  await expect(page.getByTestId('mode-ray')).toBeVisible();
  await expect(page.getByTestId('mode-heatmap')).toBeVisible();
  await expect(page.getByTestId('mode-ray')).toBeEnabled();
});
