// The comparison mode measured in the page: headless Chromium (software WebGL) against a production build, the
// way a user runs it. A benchmark, not a test: it prints figures, it asserts nothing.
//   node scripts/compare-bench.mjs [--scenes bunny,dragon-203k] [--preset default] [--port 4280] [--no-build]
//                                  [--shots DIR] [--json DIR]
// For each scene: a fresh browser opens ?scene=<id>&mode=compare, waits for Ready, presses Measure and waits for
// the end. Prints the wall time from the click to the last row (the page's clock), the elapsed time the worker
// reports, the time each configuration took (from the rows' arrival), and the load average before and after
// (the machine may be shared). --shots saves both charts (compare-<scene>-pareto.png, compare-<scene>-total.png),
// --json the JSON export (compare-<scene>.json).
import { copyFileSync, mkdirSync } from 'node:fs';
import { loadavg } from 'node:os';
import { join } from 'node:path';
import { chromium } from '@playwright/test';
import { buildAndServe, LAUNCH, LONGTASK_SCRIPT } from './page-server.mjs';

const argv = process.argv.slice(2);
const opt = (name, def) => {
  const i = argv.indexOf(`--${name}`);
  return i >= 0 ? argv[i + 1] : def;
};
const SCENES = opt('scenes', 'bunny,dragon-203k').split(',');
const PRESET = opt('preset', 'default');
const PORT = Number(opt('port', '4280'));
const SHOTS = opt('shots', null);
const JSON_DIR = opt('json', null);
const { base: BASE, server } = buildAndServe({
  port: PORT,
  prefix: 'bvhlab-comparebench-',
  build: !argv.includes('--no-build'),
});

const load = () =>
  loadavg()
    .map((x) => x.toFixed(2))
    .join(', ');

try {
  await new Promise((r) => setTimeout(r, 2000));
  for (const scene of SCENES) {
    const browser = await chromium.launch(LAUNCH);
    const page = await browser.newPage({ viewport: { width: 1280, height: 900 }, reducedMotion: 'reduce' });
    page.setDefaultTimeout(600_000);
    // Main-thread tasks over 50 ms (start, duration), to see what the page does while the worker measures.
    await page.addInitScript(LONGTASK_SCRIPT);
    await page.goto(`${BASE}/?scene=${scene}&mode=compare`);
    await page.waitForSelector(`body[data-scene="${scene}"][data-ready="true"]`, { state: 'attached' });
    await page.selectOption('[data-testid="compare-preset"]', PRESET);
    const loadBefore = load();
    // Row arrival times in the page's clock, from the click.
    await page.evaluate(() => {
      const body = document.querySelector('[data-testid="compare-table"] tbody');
      window.__rowTimes = [];
      new MutationObserver(() => {
        for (const tr of body.querySelectorAll('tr')) {
          if (!tr.dataset.seen) {
            tr.dataset.seen = '1';
            window.__rowTimes.push([tr.dataset.id, performance.now()]);
          }
        }
      }).observe(body, { childList: true });
      document.querySelector('[data-testid="compare-run"]').addEventListener('click', () => {
        window.__clickAt = performance.now();
        window.__framesAt = window.__bvhlab.renderCount();
      });
    });
    await page.click('[data-testid="compare-run"]');
    await page.waitForSelector('[data-testid="compare"][data-state="done"]', { state: 'attached', timeout: 900_000 });
    const r = await page.evaluate(() => ({
      click: window.__clickAt,
      rows: window.__rowTimes,
      frames: window.__bvhlab.renderCount() - window.__framesAt,
      longTasks: window.__longTasks.filter(([t]) => t >= window.__clickAt).map(([, d]) => d),
      longTaskStarts: window.__longTasks
        .filter(([t]) => t >= window.__clickAt)
        .map(([t, d]) => `${((t - window.__clickAt) / 1000).toFixed(1)}s:${d.toFixed(0)}`),
    }));
    const status = await page.getByTestId('compare-status').textContent();
    const last = r.rows.at(-1)[1];
    console.log(
      `\n${scene} (${PRESET} preset): ${((last - r.click) / 1000).toFixed(1)} s from the click to the last row`,
    );
    console.log(`  load average before: ${loadBefore}; after: ${load()}; 3D frames drawn meanwhile: ${r.frames}`);
    const lt = r.longTasks;
    console.log(
      `  main-thread tasks over 50 ms meanwhile: ${lt.length}` +
        (lt.length
          ? ` (longest ${Math.max(...lt).toFixed(0)} ms, ${lt.reduce((a, b) => a + b, 0).toFixed(0)} ms in all)`
          : ''),
    );
    if (argv.includes('--tasks'))
      console.log(`  long tasks (start after the click: ms): ${r.longTaskStarts.join(' ')}`);
    console.log(`  ${status}`);
    let prev = r.click;
    for (const [id, t] of r.rows) {
      console.log(`  ${((t - prev) / 1000).toFixed(2).padStart(7)} s  ${id}`);
      prev = t;
    }
    if (JSON_DIR) {
      mkdirSync(JSON_DIR, { recursive: true });
      const dl = page.waitForEvent('download');
      await page.click('[data-testid="compare-export-json"]');
      copyFileSync(await (await dl).path(), join(JSON_DIR, `compare-${scene}.json`));
    }
    if (SHOTS) {
      mkdirSync(SHOTS, { recursive: true });
      await page.waitForSelector(`[data-testid="compare"][data-charted="${r.rows.length}"]`, { state: 'attached' });
      for (const [name, id] of [
        ['pareto', 'compare-pareto'],
        ['total', 'compare-total'],
      ]) {
        const fig = page.getByTestId(id);
        await fig.scrollIntoViewIfNeeded();
        await fig.screenshot({ path: join(SHOTS, `compare-${scene}-${name}.png`) });
      }
    }
    await browser.close();
  }
} finally {
  server.kill();
}
