// OffscreenCanvas or not, decided by measurement (docs/performance.md): the same WebGL work (work.js: context,
// resize, six programs, an 871k-triangle mesh drawn three times) on the page's main thread or in a worker drawing
// to an OffscreenCanvas, in headless Chromium with software WebGL; prints the page's long tasks and its worst gap
// between 10 ms timer ticks for each. A benchmark, not a test.
//   node bench/offscreen/run.mjs [--port 4199] [main worker main worker]
import { spawn } from 'node:child_process';
import { chromium } from '@playwright/test';
import { LAUNCH } from '../../scripts/page-server.mjs';

const argv = process.argv.slice(2);
const pi = argv.indexOf('--port');
const port = pi >= 0 ? Number(argv.splice(pi, 2)[1]) : 4199;
const order = argv.length > 0 ? argv : ['main', 'worker', 'main', 'worker'];
// The dev server resolves the bare 'three' import of work.js for the page and the worker.
const server = spawn('node_modules/.bin/vite', ['--host', '127.0.0.1', '--port', String(port), '--strictPort'], {
  stdio: 'ignore',
});
try {
  await new Promise((r) => setTimeout(r, 4000));
  const browser = await chromium.launch(LAUNCH);
  for (const where of order) {
    const page = await browser.newPage();
    await page.goto(`http://127.0.0.1:${port}/bench/offscreen/offscreen.html?where=${where}`);
    await page.waitForFunction(() => window.__out, null, { timeout: 600_000 });
    console.log(JSON.stringify(await page.evaluate(() => window.__out)));
    await page.close();
  }
  await browser.close();
} finally {
  server.kill();
}
