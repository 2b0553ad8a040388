// Builds src/wasm/build/bvh.wasm from the AssemblyScript sources in src/wasm/assembly/ when it is
// missing or older than any source. Used by `npm run build:wasm` (and so by `npm ci` via "prepare"),
// and callable from tests (vitest globalSetup) so a fresh clone never lacks the .wasm:
//   import { ensureWasmBuilt } from '../../src/wasm/ensure-built.mjs'; await ensureWasmBuilt();
// CLI: node src/wasm/ensure-built.mjs [--force]
import { readdirSync, statSync, existsSync, mkdirSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { dirname, join } from 'node:path';

const here = dirname(fileURLToPath(import.meta.url));
export const WASM_SOURCE_DIR = join(here, 'assembly');
export const WASM_OUTPUT = join(here, 'build', 'bvh.wasm');
const ENTRY = join(WASM_SOURCE_DIR, 'index.ts');

// -O3, SIMD on, the stub runtime (the glue manages linear memory itself), no abort import, and memory
// imported from the glue so it can cap the maximum (tests use that to check the out-of-memory error).
const ASC_FLAGS = ['-O3', '--runtime', 'stub', '--noAssert', '--enable', 'simd', '--use', 'abort=', '--importMemory'];

function newestSourceMtime() {
  let newest = 0;
  for (const name of readdirSync(WASM_SOURCE_DIR)) {
    if (name.endsWith('.ts')) newest = Math.max(newest, statSync(join(WASM_SOURCE_DIR, name)).mtimeMs);
  }
  return newest;
}

/** True when bvh.wasm exists and is newer than every AssemblyScript source. */
export function wasmIsFresh() {
  return existsSync(WASM_OUTPUT) && statSync(WASM_OUTPUT).mtimeMs >= newestSourceMtime();
}

/** Compile the WASM core unless it is fresh (or `force`). Resolves to the output path; rejects with asc's errors. */
export async function ensureWasmBuilt({ force = false, quiet = true } = {}) {
  if (!force && wasmIsFresh()) return WASM_OUTPUT;
  mkdirSync(dirname(WASM_OUTPUT), { recursive: true });
  const { default: asc } = await import('assemblyscript/asc');
  let errText = '';
  const { error } = await asc.main([ENTRY, ...ASC_FLAGS, '-o', WASM_OUTPUT], {
    stdout: { write: (s) => (quiet ? true : process.stdout.write(s)) },
    stderr: { write: (s) => ((errText += s), true) },
  });
  if (error) throw new Error(`AssemblyScript build of ${ENTRY} failed: ${error.message}\n${errText}`);
  return WASM_OUTPUT;
}

if (process.argv[1] && fileURLToPath(import.meta.url) === process.argv[1]) {
  const force = process.argv.includes('--force');
  const t0 = Date.now();
  const wasFresh = !force && wasmIsFresh();
  ensureWasmBuilt({ force, quiet: false }).then(
    (out) => console.log(`wasm: ${out} (${wasFresh ? 'up to date' : `built in ${Date.now() - t0} ms`})`),
    (e) => {
      console.error(e.message);
      process.exit(1);
    },
  );
}
