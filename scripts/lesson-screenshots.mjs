// Screenshots of one step of every lesson and of the tour, for docs/images/lessons/ (the lesson issue's closing
// note): node scripts/lesson-screenshots.mjs [outDir] [port]
// Builds the app into a temporary folder, serves it with `vite preview` on 127.0.0.1:<port> (default 4198; both
// from page-server.mjs, as the page benchmarks do) and drives Chromium (SwiftShader) at 1400 x 860, device scale 1,
// reduced motion (the tour then waits on its step). The lessons are read from the page's own lesson list, so a new lesson gets its
// picture without editing this file: the step in PICKS, else its middle step. A step with a question is shown
// answered (first choice), a step with traversal toggles with "no closest-hit pruning" on.
// BVHLAB_SHOT_LESSONS=id,id (optional) shoots only those lessons.
import { join } from 'node:path';
import { chromium } from '@playwright/test';
import { buildAndServe, LAUNCH } from './page-server.mjs';

const outDir = process.argv[2] ?? 'docs/images/lessons';
const PORT = Number(process.argv[3] ?? 4198);
/** The step shown per lesson (0-based): one that shows the lesson's idea at a glance. */
const PICKS = {
  'brute-force': 2,
  'slab-test': 3,
  pruning: 2,
  'median-split': 2,
  sah: 2,
  traversal: 3,
  numbers: 3,
  pitfalls: 5,
  'wide-bvh': 2,
  'two-level': 2,
  'beyond-rays': 0,
  'check-yourself': 3,
  tour: 2,
};

const { base: root, server } = buildAndServe({ port: PORT, prefix: 'bvhlab-lesson-shots-' });
const base = `${root}/`;
const shots = [];
let browser = null;
try {
  // Wait for the server to answer (not a fixed sleep).
  for (let i = 0; ; i++) {
    try {
      if ((await fetch(base)).ok) break;
    } catch {
      /* not up yet */
    }
    if (i > 300) throw new Error(`vite preview did not answer on ${base}`);
    await new Promise((r) => setTimeout(r, 200));
  }
  browser = await chromium.launch(LAUNCH);
  const page = await browser.newPage({
    viewport: { width: 1400, height: 860 },
    deviceScaleFactor: 1,
    reducedMotion: 'reduce',
  });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => m.type() === 'error' && errors.push(m.text()));
  const settled = async (id, n) => {
    await page.waitForSelector(`body[data-lesson="${id}"][data-lesson-step="${n}"][data-ready="true"]`, {
      state: 'attached',
      timeout: 120_000,
    });
    await page.waitForSelector('[data-testid="lesson-panel"][data-facts="ready"]', {
      state: 'attached',
      timeout: 120_000,
    });
    // The recorded ray or build is on screen once the player has its timeline at the step's cursor.
    await page.waitForFunction(() => (window.__bvhlab?.renderCount() ?? 0) > 0, null, { timeout: 60_000 });
  };

  await page.goto(`${base}?lesson=brute-force&step=0`);
  await settled('brute-force', 0);
  const listed = await page
    .getByTestId('lesson-list')
    .locator('a[data-lesson]')
    .evaluateAll((as) => as.map((a) => a.dataset.lesson));
  const only = (process.env.BVHLAB_SHOT_LESSONS ?? '').split(',').filter(Boolean);
  const lessons = only.length ? listed.filter((id) => only.includes(id)) : listed;
  for (const id of lessons) {
    await page.goto(`${base}?lesson=${id}&step=0`);
    await settled(id, 0);
    const count = await page.getByTestId('lesson-steps').locator('li').count();
    const n = Math.min(PICKS[id] ?? Math.floor(count / 2), count - 1);
    await page.goto(`${base}?lesson=${id}&step=${n}`);
    await settled(id, n);
    const choice = page.getByTestId('lesson-choice-0');
    if (await choice.isVisible()) await choice.click();
    const toggle = page.getByTestId('lesson-toggle-noClosestHitPruning');
    if (await toggle.isVisible()) {
      await toggle.check();
      await page.waitForFunction(
        () => document.querySelector('[data-testid="ray-agreement"]')?.textContent?.startsWith('Recorded with'),
        null,
        { timeout: 60_000 },
      );
    }
    // Let the last state change reach the view and the labels (the view draws on demand).
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    const path = join(outDir, `${id}.png`);
    await page.screenshot({ path });
    shots.push(path);
  }
  if (errors.length) console.warn(`console errors while shooting:\n${errors.join('\n')}`);
} finally {
  await browser?.close();
  server.kill();
}
console.log(`wrote ${shots.length} screenshots:\n${shots.join('\n')}`);
