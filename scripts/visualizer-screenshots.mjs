// Screenshots of each visualizer mode for docs/images/: node scripts/visualizer-screenshots.mjs [outDir]
// Builds the app into a temporary folder, serves it with `vite preview` on 127.0.0.1:4197 and drives Chromium
// (SwiftShader) at a fixed size, device scale 1 and the scene's default camera, with reduced motion so that
// every picture is a step we chose. Writes docs/images/visualizer-*.png and docs/images/bunny.png.
import { spawn, spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from '@playwright/test';
import { resolveChromium } from '../tests/e2e/browser-path.mjs';

const outDir = process.argv[2] ?? 'docs/images';
const dist = mkdtempSync(join(tmpdir(), 'bvhlab-shots-'));
const PORT = 4197;
const built = spawnSync(
  'node_modules/.bin/vite',
  ['build', '--outDir', dist, '--emptyOutDir', '--bypass-lock', '--logLevel', 'warn'],
  {
    stdio: 'inherit',
  },
);
if (built.status !== 0) process.exit(built.status ?? 1);
const server = spawn(
  'node_modules/.bin/vite',
  ['preview', '--host', '127.0.0.1', '--port', String(PORT), '--strictPort', '--outDir', dist, '--bypass-lock'],
  { stdio: 'ignore' },
);
const shots = [];
try {
  await new Promise((r) => setTimeout(r, 2000));
  const browser = await chromium.launch({
    executablePath: resolveChromium(),
    args: [
      '--no-sandbox',
      '--disable-quic',
      '--no-first-run',
      '--use-angle=swiftshader',
      '--enable-unsafe-swiftshader',
    ],
  });
  const page = await browser.newPage({
    viewport: { width: 1280, height: 800 },
    deviceScaleFactor: 1,
    reducedMotion: 'reduce',
  });
  const open = async () => {
    await page.goto(`http://127.0.0.1:${PORT}/`);
    await page.waitForSelector('body[data-ready="true"]', { timeout: 60000, state: 'attached' });
    await page.waitForTimeout(300);
  };
  const shoot = async (name) => {
    await page.waitForTimeout(300);
    const path = join(outDir, name);
    await page.screenshot({ path });
    shots.push(path);
  };
  const steps = async (n) => {
    await page.locator('body').click({ position: { x: 2, y: 2 } });
    for (let i = 0; i < n; i++) await page.keyboard.press('ArrowRight');
  };
  const cast = async () => {
    await page.getByTestId('ray-cast').click();
    await page.waitForFunction(() => window.__bvhlab?.app()?.recorded === true);
  };

  await open();
  await shoot('bunny.png');

  // A ray part way: a pruned subtree with its label, the stack beside the view.
  await cast();
  await steps(14);
  await shoot('visualizer-ray-step.png');
  await page.keyboard.press('End');
  await shoot('visualizer-ray-end.png');

  // Only the boxes the ray touched, leaves only off; hover a node in the tree.
  await page.getByTestId('boxes-touched-only').check();
  await page.locator('#tree-node-2').hover();
  await shoot('visualizer-touched-tree-hover.png');

  // The build, SAH binned, a few splits in: the candidate costs along each axis and the chosen plane.
  await open();
  await page.getByTestId('mode-build').check();
  await page.getByTestId('build-strategy').selectOption('sah-binned');
  await page.getByTestId('build-record').click();
  await page.waitForFunction(() => (window.__bvhlab?.app()?.length ?? 0) > 0, null, { timeout: 60000 });
  await steps(5);
  await shoot('visualizer-build-sah.png');

  await open();
  await page.getByTestId('mode-build').check();
  await page.getByTestId('build-strategy').selectOption('median');
  await page.getByTestId('build-record').click();
  await page.waitForFunction(() => (window.__bvhlab?.app()?.length ?? 0) > 0, null, { timeout: 60000 });
  await steps(3);
  await shoot('visualizer-build-median.png');

  // The per-pixel cost heatmap with its legend.
  await open();
  await page.getByTestId('mode-heatmap').check();
  await page.waitForSelector('body[data-heatmap="ready"]', { timeout: 60000, state: 'attached' }).catch(() => {});
  await shoot('visualizer-heatmap.png');
  await browser.close();
  for (const s of shots) console.log(`wrote ${s}`);
} finally {
  server.kill();
  rmSync(dist, { recursive: true, force: true });
}
