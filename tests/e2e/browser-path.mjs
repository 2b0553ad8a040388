// Where the e2e tests find Chromium: CHROMIUM_PATH, else /usr/bin/chromium, else Playwright's own browser.
import { existsSync } from 'node:fs';

export function resolveChromium() {
  if (process.env.CHROMIUM_PATH) return process.env.CHROMIUM_PATH;
  if (existsSync('/usr/bin/chromium')) return '/usr/bin/chromium';
  return undefined; // let Playwright use its own download, if any
}
