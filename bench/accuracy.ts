/**
 * What accuracy costs in time: each quality knob of the core against its time, on real meshes, measured by the
 * core's one measuring implementation (src/core/measure, through measureInNode of src/cli/compare.ts: the same code
 * as the page's comparison mode and `bvhlab compare`).
 *
 *   npx tsx [--expose-gc] bench/accuracy.ts [--out FILE.json] [--meshes bunny,dragon-48k,sponza] [--rays N]
 *                             [--leak-rays N] [--repeats R] [--core ts|wasm] [--quick]
 *
 * Knobs: triangle test (watertight vs Moller-Trumbore: Mrays/s, leaks per million rays aimed exactly at shared
 * edges/vertices, false hits per million rays aimed just across an edge), strategy (median, LBVH, binned SAH
 * at 4/8/16/32/64 bins, full sweep), leaf size 1/2/4/8/16, engine (TS vs WASM: the same tree, answers compared bit
 * for bit), refit vs rebuild after a seeded deformation; and the conservative slab test (the core has no unsafe
 * variant to compare with; the output says so). Each time is a median of repeats with its min and max; builds also
 * report the cold figure (first build in a fresh engine). Prints a table per mesh and writes JSON (default
 * bench-results/accuracy.json).
 */
import { mkdirSync, writeFileSync } from 'node:fs';
import { dirname } from 'node:path';
import { cpus } from 'node:os';
import { comparisonTable, measureInNode } from '../src/cli/compare';
import { PRESETS, type EngineName, type MeasureOptions, type Preset } from '../src/core/measure/index';
import { KNOWN_MESHES, loadNamed } from './meshes';

interface Args {
  out: string;
  meshes: string[];
  preset: Preset;
  engine: EngineName;
  overrides: Partial<MeasureOptions>;
}

function parseArgs(argv: string[]): Args {
  const a: Args = {
    out: 'bench-results/accuracy.json',
    meshes: ['bunny', 'dragon-48k', 'sponza'],
    preset: 'default',
    engine: 'ts',
    overrides: { incoherentRays: 50_000, leakRays: 100_000 },
  };
  for (let i = 0; i < argv.length; i++) {
    const k = argv[i];
    const v = (): string => {
      const x = argv[++i];
      if (x === undefined) throw new Error(`${k} needs a value`);
      return x;
    };
    const positive = (name: string, x: number): number => {
      if (!(Number.isInteger(x) && x > 0)) throw new Error(`${name} must be a positive integer`);
      return x;
    };
    if (k === '--out') a.out = v();
    else if (k === '--meshes') a.meshes = v().split(',');
    else if (k === '--rays') a.overrides.incoherentRays = positive(k, Number(v()));
    else if (k === '--leak-rays') a.overrides.leakRays = positive(k, Number(v()));
    else if (k === '--repeats') {
      const r = positive(k, Number(v()));
      a.overrides.repeats = r;
      a.overrides.traceRepeats = r;
    } else if (k === '--core') {
      const c = v();
      if (c !== 'ts' && c !== 'wasm') throw new Error('--core must be ts or wasm');
      a.engine = c;
    } else if (k === '--quick') {
      a.preset = 'quick';
      a.overrides = {};
    } else if (k === '--help') {
      console.log(`usage: npx tsx bench/accuracy.ts [--out FILE.json] [--meshes ${KNOWN_MESHES.join(',')}|path.ply]`);
      console.log('       [--rays N] [--leak-rays N] [--repeats R] [--core ts|wasm] [--quick]');
      process.exit(0);
    } else throw new Error(`unknown argument ${k} (try --help)`);
  }
  return a;
}

const SLAB_NOTE =
  'The core keeps only the conservative slab test (Ize 2013: far distance scaled by 1 + 2 gamma(3), NaN-safe); ' +
  'it has no unsafe variant, so "conservative vs unsafe" cannot be measured. Its cost is one multiply per box test.';

async function main(): Promise<void> {
  const args = parseArgs(process.argv.slice(2));
  const results: unknown[] = [];
  const skipped: { name: string; reason: string }[] = [];
  for (const name of args.meshes) {
    const loaded = loadNamed(name);
    if (!('mesh' in loaded)) {
      console.log(`\n## ${name}: skipped (${loaded.skipped})`);
      skipped.push({ name, reason: loaded.skipped });
      continue;
    }
    // A benchmark takes its time: no time budget, every configuration makes the preset's maximum of repeats.
    const overrides = { ...args.overrides, budgetMs: undefined, budgetMsPerTriangle: undefined };
    const r = await measureInNode(loaded.mesh, { engine: args.engine, preset: args.preset, overrides });
    console.log(
      `\n## ${name}: ${r.triangles} triangles, ${r.rayCounts.incoherent} incoherent + ${r.rayCounts.camera} camera rays, ` +
        `${r.rayCounts.leak} edge/vertex + ${r.rayCounts.miss} across-edge rays, ${r.options.repeats} warm builds and ${r.options.traceRepeats} trace passes (no time budget), ` +
        `engine ${r.engine} (${(r.elapsedMs / 1000).toFixed(1)} s)\n`,
    );
    console.log(comparisonTable(r));
    results.push({ mesh: name, ...r, slabTest: { unsafeVariantAvailable: false, note: SLAB_NOTE } });
  }
  console.log(`\nslab test: ${SLAB_NOTE}`);
  const out = {
    generated: new Date().toISOString(),
    command: `npx tsx bench/accuracy.ts ${process.argv.slice(2).join(' ')}`.trim(),
    node: process.version,
    cpu: cpus()[0]?.model ?? 'unknown',
    cpuCount: cpus().length,
    preset: args.preset,
    presetDefaults: PRESETS[args.preset],
    rays:
      'incoherent rays: random origins on a sphere of one scene diagonal, 80% aimed at random triangle points; camera ' +
      'rays: the default view of src/core/measure/rays.ts; leak rays: aimed exactly (f64) at interior ' +
      "edges/vertices from 5% of the diagonal away, crossing the surface there; across-edge rays: aimed in a triangle's plane 1e-4 of " +
      'an edge length beyond one of its edges (must not report that triangle)',
    meshes: results,
    skipped,
  };
  mkdirSync(dirname(args.out), { recursive: true });
  writeFileSync(args.out, JSON.stringify(out, null, 1));
  console.log(`wrote ${args.out}`);
}

void main();
