// Vitest globalSetup hook: builds src/wasm/build/bvh.wasm once before any test file runs when it is missing or
// stale (a fresh clone where `npm ci` did not run "prepare"). Use with `test: { globalSetup: ['src/wasm/vitest-global-setup.mjs'] }`.
import { ensureWasmBuilt } from './ensure-built.mjs';

export default async function setup() {
  await ensureWasmBuilt();
}
