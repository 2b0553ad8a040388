/**
 * The spine end to end, in Chromium against the production build: the page loads the default scene
 * through the worker, the canvas really shows the mesh and its boxes, the depth controls change
 * what is drawn, and the stats match the bunny.
 */
import { expect, test, type Page } from '@playwright/test';
import { BACKGROUND, DEPTH_COLORS, MESH_COLOR } from '../../src/view/palette';

interface PixelCensus {
  width: number;
  height: number;
  /** Pixels whose colour is one of the box colours (per palette entry). */
  boxByColor: number[];
  mesh: number;
  background: number;
  /** Bounding rectangle of box-coloured pixels, in canvas pixels (y down). */
  boxRect: [number, number, number, number] | null;
  meshRect: [number, number, number, number] | null;
}

/** Renders a frame (in the render worker) and classifies every pixel of it. */
async function census(page: Page): Promise<PixelCensus> {
  return page.evaluate(
    async ({ boxColors, meshColor, background }) => {
      const hooks = window.__bvhlab!;
      const { width, height, data } = await hooks.readPixels();
      const rgb = (hex: number) => [(hex >> 16) & 255, (hex >> 8) & 255, hex & 255];
      const bg = rgb(background);
      // Lines are drawn at 90% opacity over the background or the mesh; accept both blends.
      const targets = boxColors.map((c) => rgb(c).map((v, i) => 0.9 * v + 0.1 * bg[i]));
      const boxByColor = boxColors.map(() => 0);
      let mesh = 0;
      let backgroundCount = 0;
      let boxRect: [number, number, number, number] | null = null;
      let meshRect: [number, number, number, number] | null = null;
      const grow = (
        r: [number, number, number, number] | null,
        x: number,
        y: number,
      ): [number, number, number, number] =>
        r ? [Math.min(r[0], x), Math.min(r[1], y), Math.max(r[2], x), Math.max(r[3], y)] : [x, y, x, y];
      const m = rgb(meshColor);
      for (let y = 0; y < height; y++) {
        for (let x = 0; x < width; x++) {
          const k = ((height - 1 - y) * width + x) * 4;
          const r = data[k],
            g = data[k + 1],
            b = data[k + 2];
          if (Math.abs(r - bg[0]) + Math.abs(g - bg[1]) + Math.abs(b - bg[2]) < 6) {
            backgroundCount++;
            continue;
          }
          let matched = false;
          for (let c = 0; c < targets.length; c++) {
            const t = targets[c];
            if (Math.abs(r - t[0]) < 28 && Math.abs(g - t[1]) < 28 && Math.abs(b - t[2]) < 28) {
              boxByColor[c]++;
              boxRect = grow(boxRect, x, y);
              matched = true;
              break;
            }
          }
          if (matched) continue;
          // The lit mesh is a neutral warm grey: channels close to each other, in the mesh colour's hue.
          const spread = Math.max(r, g, b) - Math.min(r, g, b);
          if (spread < 40 && r >= b && r > 40 && Math.abs(r / Math.max(b, 1) - m[0] / m[2]) < 0.35) {
            mesh++;
            meshRect = grow(meshRect, x, y);
          }
        }
      }
      return { width, height, boxByColor, mesh, background: backgroundCount, boxRect, meshRect };
    },
    { boxColors: [...DEPTH_COLORS], meshColor: MESH_COLOR, background: BACKGROUND },
  );
}

async function openDefault(page: Page, errors: string[]) {
  page.on('console', (msg) => {
    if (msg.type() === 'error') errors.push(msg.text());
  });
  page.on('pageerror', (err) => errors.push(err.message));
  await page.goto('./');
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true');
}

const sum = (a: number[]) => a.reduce((x, y) => x + y, 0);

test('the default scene loads through the worker with no console errors', async ({ page }) => {
  const errors: string[] = [];
  await openDefault(page, errors);
  await expect(page.getByTestId('scene-title')).toHaveText('Stanford bunny');
  await expect(page.getByTestId('status')).toContainText('Ready');
  expect(errors).toEqual([]);
});

test('the stats readout matches the bunny: 3,674 triangles', async ({ page }) => {
  await openDefault(page, []);
  await expect(page.getByTestId('stat-triangles')).toHaveText('3,674');
  const nodes = Number((await page.getByTestId('stat-nodes').textContent())!.replace(/,/g, ''));
  // With at most 4 triangles per leaf a binary tree has at least 2*ceil(n/4)-1 nodes and at most 2n-1.
  expect(nodes).toBeGreaterThanOrEqual(2 * Math.ceil(3674 / 4) - 1);
  expect(nodes).toBeLessThanOrEqual(2 * 3674 - 1);
  expect(Number(await page.getByTestId('stat-maxDepth').textContent())).toBeGreaterThan(5);
  // Nodes against the article's 2n − 1 for n = 3,674 triangles.
  const leaves = Number((await page.getByTestId('stat-leaves').textContent())!.replace(/,/g, ''));
  expect(nodes).toBe(2 * leaves - 1);
  await expect(page.getByTestId('stat-twoNMinusOne')).toContainText(
    `7,347: nodes are ${((100 * nodes) / 7347).toFixed(1)}% of 2n − 1`,
  );
  // Tree bytes: the parts shown add up to the total shown (each part is its buffer's byteLength).
  const bytes = async (id: string) =>
    Number((await page.getByTestId(id).textContent())!.split(' ')[0].replace(/,/g, ''));
  await expect(page.getByTestId('stat-bytesTraversal')).toContainText('(');
  const parts = await Promise.all(
    ['stat-bytesNodes', 'stat-bytesIndex', 'stat-bytesLeafTriangles', 'stat-bytesTraversal'].map(bytes),
  );
  expect(await bytes('stat-bytes')).toBe(sum(parts));
  expect(parts[2]).toBe(36 * 3674);
  await expect(page.getByTestId('stat-buildMs')).toContainText('ms');
});

test('the canvas shows the mesh in the middle and box lines around it', async ({ page }) => {
  await openDefault(page, []);
  const c = await census(page);
  const total = c.width * c.height;
  expect(c.mesh).toBeGreaterThan(total * 0.03);
  expect(sum(c.boxByColor)).toBeGreaterThan(500);
  // The mesh is framed in the middle of the canvas.
  const [mx0, my0, mx1, my1] = c.meshRect!;
  expect((mx0 + mx1) / 2).toBeGreaterThan(c.width * 0.3);
  expect((mx0 + mx1) / 2).toBeLessThan(c.width * 0.7);
  expect((my0 + my1) / 2).toBeGreaterThan(c.height * 0.3);
  expect((my0 + my1) / 2).toBeLessThan(c.height * 0.7);
  // The boxes enclose the mesh: the box-coloured pixels span at least the mesh's extent (root box is drawn).
  const [bx0, by0, bx1, by1] = c.boxRect!;
  expect(bx0).toBeLessThanOrEqual(mx0 + 2);
  expect(by0).toBeLessThanOrEqual(my0 + 2);
  expect(bx1).toBeGreaterThanOrEqual(mx1 - 2);
  expect(by1).toBeGreaterThanOrEqual(my1 - 2);
});

test('the depth sliders change what is drawn', async ({ page }) => {
  await openDefault(page, []);
  const max = Number(await page.getByTestId('depth-max').getAttribute('max'));
  expect(max).toBeGreaterThan(5);

  // Only the root: every box pixel has the depth-0 colour.
  await page.getByTestId('depth-max').fill('0');
  expect(await page.evaluate(() => window.__bvhlab!.visibleBoxCount())).toBe(1);
  const root = await census(page);
  expect(root.boxByColor[0]).toBeGreaterThan(100);
  expect(sum(root.boxByColor) - root.boxByColor[0]).toBeLessThan(root.boxByColor[0] * 0.05);

  // Levels 1..3 only: the depth-0 colour is gone, depth 1-3 colours appear.
  await page.getByTestId('depth-max').fill('3');
  await page.getByTestId('depth-min').fill('1');
  expect(await page.evaluate(() => window.__bvhlab!.visibleBoxCount())).toBe(2 + 4 + 8);
  const mid = await census(page);
  for (const d of [1, 2, 3]) expect(mid.boxByColor[d]).toBeGreaterThan(50);
  expect(mid.boxByColor[0]).toBeLessThan(mid.boxByColor[1] * 0.05);

  // The deepest levels: many more boxes than the top levels.
  await page.getByTestId('depth-max').fill(String(max));
  await page.getByTestId('depth-min').fill('0');
  const all = await page.evaluate(() => window.__bvhlab!.visibleBoxCount());
  expect(all).toBe(Number((await page.getByTestId('stat-nodes').textContent())!.replace(/,/g, '')));
});

test('a still scene draws no frames', async ({ page }) => {
  await openDefault(page, []);
  // The frames the load asked for are drawn (by the render worker: they are reported a little after Ready).
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.renderPending())).toBe(false);
  const before = await page.evaluate(() => window.__bvhlab!.renderCount());
  await page.waitForTimeout(2000);
  const after = await page.evaluate(() => window.__bvhlab!.renderCount());
  expect(after).toBe(before);
});
