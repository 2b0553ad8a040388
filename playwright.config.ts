import { defineConfig } from '@playwright/test';
// @ts-expect-error plain .mjs helper shared with check-browser.mjs
import { resolveChromium } from './tests/e2e/browser-path.mjs';

const executablePath: string | undefined = resolveChromium();
/** BVHLAB_E2E_PORT lets several checkouts run their e2e suites side by side. */
const PORT = Number(process.env.BVHLAB_E2E_PORT ?? 4173);

export default defineConfig({
  testDir: 'tests/e2e',
  timeout: 90_000,
  expect: { timeout: 30_000 },
  fullyParallel: false,
  workers: 1,
  // No retries: a test that passes on its second try is a flaky test, and a retry would hide it.
  retries: 0,
  reporter: process.env.CI ? [['list']] : [['list']],
  use: {
    baseURL: `http://127.0.0.1:${PORT}/`,
    viewport: { width: 1100, height: 760 },
    deviceScaleFactor: 1,
    launchOptions: {
      executablePath,
      args: [
        '--no-sandbox',
        '--disable-quic',
        '--no-first-run',
        '--disable-background-networking',
        '--disable-component-update',
        '--disable-sync',
        '--use-angle=swiftshader',
        '--enable-unsafe-swiftshader',
      ],
    },
  },
  webServer: {
    command: `node_modules/.bin/vite preview --host 127.0.0.1 --port ${PORT} --strictPort`,
    url: `http://127.0.0.1:${PORT}/`,
    reuseExistingServer: !process.env.CI,
    timeout: 60_000,
  },
});
