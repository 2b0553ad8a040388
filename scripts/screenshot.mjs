// Takes README/docs screenshots of the production build: node scripts/screenshot.mjs [url-query] [out.png]
// Needs `npx vite build` first; starts `vite preview` on 127.0.0.1:4174 and stops it afterwards.
import { spawn } from 'node:child_process';
import { chromium } from '@playwright/test';
import { resolveChromium } from '../tests/e2e/browser-path.mjs';

const query = process.argv[2] ?? '';
const out = process.argv[3] ?? 'docs/images/bunny.png';
const server = spawn('node_modules/.bin/vite', ['preview', '--host', '127.0.0.1', '--port', '4174', '--strictPort'], {
  stdio: 'ignore',
});
try {
  await new Promise((r) => setTimeout(r, 1500));
  const browser = await chromium.launch({
    executablePath: resolveChromium(),
    args: ['--no-sandbox', '--disable-quic', '--no-first-run', '--disable-background-networking', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  const page = await browser.newPage({ viewport: { width: 1200, height: 720 }, deviceScaleFactor: 1 });
  await page.goto(`http://127.0.0.1:4174/${query}`);
  await page.waitForSelector('body[data-ready="true"]', { timeout: 60000 });
  await page.waitForTimeout(500);
  await page.screenshot({ path: out });
  await browser.close();
  console.log(`wrote ${out}`);
} finally {
  server.kill();
}
