/**
 * The renderer's two hosts (src/view/render-host.ts): by default the page hands its canvas to the render worker
 * (an OffscreenCanvas), and with ?render=main the same renderer draws on the page. Checked by structure: the canvas
 * was transferred (the page can no longer get a context from it: the browser's own rule), the render worker exists
 * and reports the frames it drew, a still scene then draws nothing; and the picture of the same state is the same
 * on both hosts (the oracle for each host is the other one).
 */
import { expect, test, type Page } from '@playwright/test';

test.use({ reducedMotion: 'reduce' });

async function open(page: Page, search: string): Promise<string[]> {
  const errors: string[] = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(m.text());
  });
  await page.goto(`/?scene=bunny${search}`);
  await page.waitForSelector('body[data-scene="bunny"][data-ready="true"]', { state: 'attached' });
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.renderPending())).toBe(false);
  return errors;
}

/** What the page may still do with its canvas: a 2D context is refused once the canvas was transferred. */
function canvasState(page: Page) {
  return page.getByTestId('view-canvas').evaluate((c: HTMLCanvasElement) => {
    try {
      return c.getContext('2d') === null ? 'has another context' : 'page owns a 2D context';
    } catch (e) {
      return (e as Error).name;
    }
  });
}

async function picture(page: Page): Promise<{ width: number; height: number; data: number[] }> {
  return page.evaluate(async () => {
    const p = await window.__bvhlab!.readPixels();
    return { width: p.width, height: p.height, data: Array.from(p.data) };
  });
}

test('on ?scene=bunny the canvas is transferred to the render worker, which reports the frames it draws', async ({
  page,
}) => {
  const errors = await open(page, '');
  const host = await page.evaluate(() => window.__bvhlab!.renderHost());
  expect(host.kind).toBe('worker');
  expect(host.fallback).toBeNull();
  expect(host.gpu.length).toBeGreaterThan(0);
  expect(await canvasState(page)).toBe('InvalidStateError');
  expect(page.workers().some((w) => /render-worker/.test(w.url()))).toBe(true);
  const frames = await page.evaluate(() => window.__bvhlab!.renderCount());
  expect(frames).toBeGreaterThan(0);

  // A still scene draws nothing; a change draws (and the worker says so).
  await page.waitForTimeout(1500);
  expect(await page.evaluate(() => window.__bvhlab!.renderCount())).toBe(frames);
  await page.getByTestId('depth-max').fill('2');
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.renderCount())).toBeGreaterThan(frames);
  const drawn = await page.evaluate(() => window.__bvhlab!.drawnBoxes());
  expect(Math.max(...drawn.ranges.map((r) => r.depth))).toBe(2);
  expect(errors).toEqual([]);
});

test('?render=main draws the same picture on the page', async ({ page, browser }) => {
  const errors = await open(page, '&render=main');
  const host = await page.evaluate(() => window.__bvhlab!.renderHost());
  expect(host.kind).toBe('main');
  // The page kept the canvas: it holds the WebGL context, so a 2D one is refused without an exception.
  expect(await canvasState(page)).toBe('has another context');
  expect(page.workers().some((w) => /render-worker/.test(w.url()))).toBe(false);
  expect(await page.evaluate(() => window.__bvhlab!.renderCount())).toBeGreaterThan(0);
  const main = await picture(page);
  expect(errors).toEqual([]);

  const other = await browser.newPage({ reducedMotion: 'reduce', viewport: page.viewportSize()! });
  await open(other, '');
  expect((await other.evaluate(() => window.__bvhlab!.renderHost())).kind).toBe('worker');
  const worker = await picture(other);
  await other.close();

  expect([worker.width, worker.height]).toEqual([main.width, main.height]);
  const bg = [0x14, 0x16, 0x1c]; // BACKGROUND (src/view/palette.ts)
  let differ = 0;
  let drawnPixels = 0;
  for (let k = 0; k < main.data.length; k += 4) {
    const d = Math.max(...[0, 1, 2].map((c) => Math.abs(main.data[k + c] - worker.data[k + c])));
    if (d > 8) differ++;
    if ([0, 1, 2].some((c) => Math.abs(main.data[k + c] - bg[c]) > 8)) drawnPixels++;
  }
  const pixels = main.data.length / 4;
  // The mesh and its boxes cover a good part of the view, and both hosts drew them alike.
  expect(drawnPixels / pixels).toBeGreaterThan(0.1);
  expect(differ / pixels).toBeLessThan(0.005);
});
