/**
 * "Watch the build" replaces the scene's tree by the recorded one: after recording each strategy's build, in both
 * cores (?engine=ts and ?engine=wasm), the default ray cast in the page and the heatmap's count of rays that hit
 * must equal brute force over the bunny's triangles, computed here in Node (every triangle, no BVH). The page's own
 * check of the fast answer against the recorded traversal must say they agree. Also the tree's stats: bytes by part
 * as the buffers hold them, nodes against 2n − 1.
 */
import { expect, test, type Page } from '@playwright/test';
import bunny from 'bunny';
import { bruteForceClosestHit, type Mesh, type Ray } from '../../src/core/index';
import type { HeatmapRequest } from '../../src/core/heatmap';
import { formatT, STRATEGY_NAMES } from '../../src/ui/narrate';

test.use({ reducedMotion: 'reduce' });

const b = bunny as unknown as { positions: number[][]; cells: number[][] };
const MESH: Mesh = { positions: new Float32Array(b.positions.flat()), indices: new Uint32Array(b.cells.flat()) };
const N = 3674;
const STRATEGIES = ['sah-binned', 'sah-sweep', 'median', 'lbvh'] as const;

function brute(ray: Ray) {
  const h = { t: Infinity, prim: -1, u: 0, v: 0 };
  bruteForceClosestHit(MESH, ray, h);
  return h;
}

/** Rays that hit among the heatmap's camera rays (pixel centres, bilinear in the corner directions), by brute force. */
const bruteHeatCache = new Map<string, number>();
function bruteHeatHits(req: HeatmapRequest): number {
  const key = JSON.stringify(req);
  const cached = bruteHeatCache.get(key);
  if (cached !== undefined) return cached;
  const c = req.corners;
  let hits = 0;
  for (let j = 0; j < req.height; j++) {
    const v = (j + 0.5) / req.height;
    const l = [0, 1, 2].map((a) => c[a] + (c[6 + a] - c[a]) * v);
    const r = [0, 1, 2].map((a) => c[3 + a] + (c[9 + a] - c[3 + a]) * v);
    for (let i = 0; i < req.width; i++) {
      const u = (i + 0.5) / req.width;
      const [dx, dy, dz] = [0, 1, 2].map((a) => l[a] + (r[a] - l[a]) * u);
      const [ox, oy, oz] = req.origin;
      if (brute({ ox, oy, oz, dx, dy, dz, tMin: 0, tMax: Infinity }).prim >= 0) hits++;
    }
  }
  bruteHeatCache.set(key, hits);
  return hits;
}

const num = (s: string | null) => Number((s ?? '').split(' ')[0].replace(/[,:]/g, ''));

async function open(page: Page, engine: string) {
  const errors: string[] = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(m.text());
  });
  await page.goto(`./?engine=${engine}`);
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true');
  return errors;
}

/** Casts the default ray; checks the page's answer and its agreement line against brute force. */
async function castAndCheck(page: Page, engine: string, label: string) {
  await page.getByTestId('mode-ray').check();
  await page.getByTestId('ray-reset').click();
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.recorded)).toBe(true);
  const ray = (await page.evaluate(() => window.__bvhlab!.app()!.ray))!;
  const want = brute(ray);
  expect(want.prim, 'the default ray hits the bunny').toBeGreaterThanOrEqual(0);
  const who = engine === 'wasm' ? 'Both cores agree' : 'The fast TypeScript query and the recorded traversal agree';
  await expect(page.getByTestId('ray-agreement'), label).toHaveText(
    new RegExp(`^${who}: triangle ${want.prim} at t = ${formatT(want.t).replace('.', '\\.')}, after the same`),
  );
  // The recorded traversal, played to its end, finds the same closest hit.
  await page.keyboard.press('End');
  await expect(page.getByTestId('ray-hit'), label).toHaveText(`triangle ${want.prim}, t = ${formatT(want.t)}`);
}

async function heatmapHitsCheck(page: Page, label: string) {
  await page.evaluate(() => delete document.body.dataset.heatmap);
  await page.getByTestId('mode-heatmap').check();
  await expect(page.locator('body')).toHaveAttribute('data-heatmap', 'ready');
  // The request and the totals shown are read together: a later heatmap (the view resized) replaces both at once.
  const { request, totals } = await page.evaluate(() => ({
    request: window.__bvhlab!.app()!.heatmap!.request,
    totals: document.querySelector('[data-testid="heatmap-totals"]')!.textContent,
  }));
  const hits = bruteHeatHits(request);
  expect(hits).toBeGreaterThan(100);
  expect(totals, label).toContain(`Rays that hit${hits.toLocaleString('en-US')}`);
}

for (const engine of ['ts', 'wasm']) {
  test(`after each recorded build (${engine} core), a cast ray and the heatmap's hits equal brute force`, async ({
    page,
  }) => {
    test.setTimeout(240_000);
    const errors = await open(page, engine);
    await expect(page.getByTestId('stat-rays')).toHaveText(engine);
    await castAndCheck(page, engine, 'as loaded');
    for (const strategy of STRATEGIES) {
      await page.getByTestId('mode-build').check();
      await page.getByTestId('build-strategy').selectOption(strategy);
      await page.getByTestId('build-record').click();
      await expect(page.getByTestId('mode-status')).toContainText(`Recorded the ${STRATEGY_NAMES[strategy]} build`);
      await expect(page.getByTestId('stat-strategy')).toHaveText(STRATEGY_NAMES[strategy]);
      await expect(page.getByTestId('stat-rays')).toHaveText(engine);
      // The recorded tree carries its leaf triangle copy: 36 bytes per triangle (the bug: 0 after the build).
      await expect(page.getByTestId('stat-bytesLeafTriangles')).toHaveText(
        `${(36 * N).toLocaleString('en-US')} (36.0 B / triangle)`,
      );
      await castAndCheck(page, engine, `after the recorded ${strategy} build`);
      await heatmapHitsCheck(page, `after the recorded ${strategy} build`);
    }
    expect(errors).toEqual([]);
  });
}

test('the stats: bytes by part add up to the total, nodes against 2n − 1 with the why', async ({ page }) => {
  await open(page, 'ts');
  const nodes = num(await page.getByTestId('stat-nodes').textContent());
  const leaves = num(await page.getByTestId('stat-leaves').textContent());
  await expect(page.getByTestId('stat-bytesNodes')).toHaveText(
    `${(32 * nodes).toLocaleString('en-US')} (32.0 B / node)`,
  );
  await expect(page.getByTestId('stat-bytesIndex')).toHaveText(`${(4 * N).toLocaleString('en-US')} (4.0 B / triangle)`);
  // The traversal entries are laid out right after the scene arrives (one 64-byte entry per inner node, plus one).
  const traversal = 64 * (nodes - leaves + 1);
  await expect(page.getByTestId('stat-bytesTraversal')).toHaveText(`${traversal.toLocaleString('en-US')} (TypeScript)`);
  const total = 32 * nodes + 40 * N + traversal;
  await expect(page.getByTestId('stat-bytes')).toHaveText(
    `${total.toLocaleString('en-US')} (${(total / N).toFixed(1)} B / triangle)`,
  );
  const two = 2 * N - 1;
  await expect(page.getByTestId('stat-twoNMinusOne')).toContainText(
    `${two.toLocaleString('en-US')}: nodes are ${((100 * nodes) / two).toFixed(1)}% of 2n − 1`,
  );
  await expect(page.getByTestId('stat-twoNMinusOne')).toContainText('exact at leaf size 1');
  await expect(page.getByTestId('stat-engineNotice')).toBeHidden();
});
