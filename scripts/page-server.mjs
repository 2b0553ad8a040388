// What the page scripts share (page-bench.mjs, compare-bench.mjs): a production build in a temporary folder served
// by `vite preview`, the launch options of headless Chromium with software WebGL (SwiftShader), and a recorder of
// long main-thread tasks.
import { spawn, spawnSync } from 'node:child_process';
import { mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { resolveChromium } from '../tests/e2e/browser-path.mjs';

/**
 * Builds the app into a temporary folder (or serves `dist` as it is when `build` is false; `minify` false keeps
 * function names for profiles) and serves it on
 * 127.0.0.1:`port`. Exits the process when the build fails. Returns the base URL and the server (kill it when done).
 */
export function buildAndServe({ port, prefix = 'bvhlab-page-', build = true, minify = true }) {
  let dist = 'dist';
  if (build) {
    dist = mkdtempSync(join(tmpdir(), prefix));
    const built = spawnSync(
      'node_modules/.bin/vite',
      [
        'build',
        '--outDir',
        dist,
        '--emptyOutDir',
        '--bypass-lock',
        '--logLevel',
        'warn',
        ...(minify ? [] : ['--minify', 'false']),
      ],
      { stdio: 'inherit' },
    );
    if (built.status !== 0) process.exit(built.status ?? 1);
  }
  const server = spawn(
    'node_modules/.bin/vite',
    ['preview', '--host', '127.0.0.1', '--port', String(port), '--strictPort', '--outDir', dist, '--bypass-lock'],
    { stdio: 'ignore' },
  );
  return { base: `http://127.0.0.1:${port}`, server };
}

export const LAUNCH = {
  executablePath: resolveChromium(),
  args: [
    '--no-sandbox',
    '--disable-quic',
    '--no-first-run',
    '--disable-background-networking',
    '--use-angle=swiftshader',
    '--enable-unsafe-swiftshader',
  ],
};

/** Records every long task (start and duration, ms after navigation start) into window.__longTasks. */
export const LONGTASK_SCRIPT = `
  window.__longTasks = [];
  try {
    new PerformanceObserver((list) => {
      for (const e of list.getEntries()) window.__longTasks.push([e.startTime, e.duration]);
    }).observe({ type: 'longtask', buffered: true });
  } catch {}
`;
