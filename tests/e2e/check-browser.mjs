// Fails fast, with instructions, when no Chromium can be found for the e2e tests:
// CHROMIUM_PATH, else /usr/bin/chromium, else the browser Playwright downloaded itself.
import { existsSync } from 'node:fs';
import { chromium } from '@playwright/test';
import { resolveChromium } from './browser-path.mjs';

const path = resolveChromium() ?? chromium.executablePath();
if (!path || !existsSync(path)) {
  console.error(
    'No Chromium found for the e2e tests.\n' +
      '  Debian/Ubuntu: apt-get update && apt-get install -y chromium   (then it is found at /usr/bin/chromium)\n' +
      '  or set CHROMIUM_PATH=/path/to/chromium, or run: npx playwright install chromium',
  );
  process.exit(1);
}
console.log(`e2e browser: ${path}`);
