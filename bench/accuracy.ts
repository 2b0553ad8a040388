/**
 * What accuracy costs in time: each accuracy knob of the core against its time, on real meshes.
 *
 *   npx tsx [--expose-gc] bench/accuracy.ts [--out FILE.json] [--meshes bunny,dragon-203k,sponza] [--rays N]
 *                             [--leak-rays N] [--repeats R] [--quick]
 *
 * Knobs: triangle test (watertight vs Moller-Trumbore: rays/s and leaks per million edge/vertex rays),
 * builder (median, LBVH, binned SAH at 4/8/16/32/64 bins, full sweep SAH: build ms, SAH cost, rays/s, box and
 * triangle tests per ray), leaf size 1/2/4/8/16 (same figures), and the conservative slab test (the core has no
 * unsafe variant to compare with; the output says so). Every time is the median of `repeats` runs measured
 * side by side in one process (the machine is shared: compare ratios, not absolute figures across runs).
 * With --expose-gc (as `npm run bench:accuracy` does) garbage is collected between build and trace phases.
 * Prints a table and writes JSON (default bench-results/accuracy.json) for the app to plot build vs trace time.
 */
import { mkdirSync, writeFileSync } from 'node:fs';
import { dirname } from 'node:path';
import { cpus } from 'node:os';
import { buildBVH, closestHit, computeMetrics, sahCost, traceClosestBatch } from '../src/core/index';
import { randomRays, surfaceAimedRays, type AimedRay } from '../src/core/testing';
import type { BuildOptions, BVH, Mesh, TriangleTest } from '../src/core/types';
import { KNOWN_MESHES, loadNamed } from './meshes';

interface Args {
  out: string;
  meshes: string[];
  rays: number;
  leakRays: number;
  repeats: number;
}

function parseArgs(argv: string[]): Args {
  const a: Args = {
    out: 'bench-results/accuracy.json',
    meshes: ['bunny', 'dragon-48k', 'sponza'],
    rays: 50_000,
    leakRays: 100_000,
    repeats: 5,
  };
  for (let i = 0; i < argv.length; i++) {
    const k = argv[i];
    const v = (): string => {
      const x = argv[++i];
      if (x === undefined) throw new Error(`${k} needs a value`);
      return x;
    };
    if (k === '--out') a.out = v();
    else if (k === '--meshes') a.meshes = v().split(',');
    else if (k === '--rays') a.rays = Number(v());
    else if (k === '--leak-rays') a.leakRays = Number(v());
    else if (k === '--repeats') a.repeats = Number(v());
    else if (k === '--quick') Object.assign(a, { rays: 5000, leakRays: 10000, repeats: 3 });
    else if (k === '--help') {
      console.log(`usage: npx tsx bench/accuracy.ts [--out FILE.json] [--meshes ${KNOWN_MESHES.join(',')}|path.ply]`);
      console.log('       [--rays N] [--leak-rays N] [--repeats R] [--quick]');
      process.exit(0);
    } else throw new Error(`unknown argument ${k} (try --help)`);
  }
  if (!(a.rays > 0 && a.leakRays >= 0 && a.repeats >= 1))
    throw new Error('--rays, --leak-rays, --repeats must be positive');
  return a;
}

const median = (xs: number[]): number => {
  const s = xs.slice().sort((x, y) => x - y);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
};

/** One row of a knob table. */
interface Row {
  knob: string;
  value: string;
  options: BuildOptions;
  triangle: TriangleTest;
  buildMs: number;
  /** Fastest of the repeats: under heavy machine load the least disturbed figure (medians are the headline). */
  buildMsMin: number;
  sahCost: number;
  nodes: number;
  maxDepth: number;
  traceMs: number;
  traceMsMin: number;
  raysPerSec: number;
  boxTestsPerRay: number;
  triangleTestsPerRay: number;
  nodesVisitedPerRay: number;
  hitFraction: number;
  /** Edge/vertex rays that slipped through (miss, or hit beyond the target), per million; null when not measured. */
  leaksPerMillion: number | null;
  leakRays: number;
  note?: string;
}

interface Scene {
  name: string;
  mesh: Mesh;
  flat: Float32Array;
  leak: AimedRay[];
}

/** A configuration of one knob: its build options, triangle test and (once built) tree. */
interface Config {
  knob: string;
  value: string;
  options: BuildOptions;
  triangle: TriangleTest;
  withLeaks: boolean;
  /** Configurations sharing a tree name it here (the triangle-test knob builds once). */
  shareTreeWith?: number;
}

/**
 * Measure a group of configurations side by side: builds are timed round-robin (config 1, 2, ..., 1, 2, ...),
 * then traces likewise, so machine load drifts equally over every configuration; each figure is a median.
 */
function measureGroup(
  scene: Scene,
  configs: Config[],
  repeats: number,
  medianTree: BVH | null,
  traceRepeats = repeats,
): Row[] {
  const buildTimes: number[][] = configs.map(() => []);
  const trees: (BVH | null)[] = configs.map(() => null);
  for (let r = 0; r < repeats; r++)
    configs.forEach((c, i) => {
      if (c.shareTreeWith !== undefined) return;
      const t0 = performance.now();
      trees[i] = buildBVH(scene.mesh, c.options);
      buildTimes[i].push(performance.now() - t0);
    });
  configs.forEach((c, i) => {
    if (c.shareTreeWith !== undefined) {
      trees[i] = trees[c.shareTreeWith];
      buildTimes[i] = buildTimes[c.shareTreeWith];
    }
  });
  // Builds leave garbage (scratch arrays, earlier repeats' trees): collect it now when we may (--expose-gc),
  // so a collection does not land inside a timed trace.
  collectGarbage();
  const n = scene.flat.length / 6;
  const outT = new Float32Array(n);
  const outPrim = new Int32Array(n);
  // Counted pass first (it also warms the JIT for this tree); counters cost time, so they are not timed.
  const counted = configs.map((c, i) => {
    const counters = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
    const hits = traceClosestBatch(trees[i]!, scene.mesh, scene.flat, outT, outPrim, {
      triangle: c.triangle,
      counters,
    });
    return { counters, hits };
  });
  const traceTimes: number[][] = configs.map(() => []);
  for (let r = 0; r < traceRepeats; r++)
    configs.forEach((c, i) => {
      const t0 = performance.now();
      traceClosestBatch(trees[i]!, scene.mesh, scene.flat, outT, outPrim, { triangle: c.triangle });
      traceTimes[i].push(performance.now() - t0);
    });
  return configs.map((c, i) => {
    const bvh = trees[i]!;
    const traceMs = median(traceTimes[i]);
    const m = computeMetrics(bvh);
    let leaksPerMillion: number | null = null;
    if (c.withLeaks && scene.leak.length > 0) {
      const hit = { t: 0, prim: -1, u: 0, v: 0 };
      let leaks = 0;
      for (const r of scene.leak)
        if (!closestHit(bvh, scene.mesh, r, hit, { triangle: c.triangle }) || hit.t > 1 + 1e-9) leaks++;
      leaksPerMillion = (leaks / scene.leak.length) * 1e6;
    }
    const { counters, hits } = counted[i];
    const row: Row = {
      knob: c.knob,
      value: c.value,
      options: c.options,
      triangle: c.triangle,
      buildMs: median(buildTimes[i]),
      buildMsMin: Math.min(...buildTimes[i]),
      sahCost: sahCost(bvh),
      nodes: bvh.nodeCount,
      maxDepth: m.maxDepth,
      traceMs,
      traceMsMin: Math.min(...traceTimes[i]),
      raysPerSec: n / (traceMs / 1000),
      boxTestsPerRay: counters.boxTests / n,
      triangleTestsPerRay: counters.triangleTests / n,
      nodesVisitedPerRay: counters.nodesVisited / n,
      hitFraction: hits / n,
      leaksPerMillion,
      leakRays: c.withLeaks ? scene.leak.length : 0,
    };
    if (medianTree && c.options.strategy !== 'median' && sameTree(bvh, medianTree))
      row.note = `identical to the median tree: '${c.options.strategy}' is not implemented in the core yet (fell back)`;
    return row;
  });
}

const gc = (globalThis as { gc?: () => void }).gc;
function collectGarbage(): void {
  if (gc) gc();
}

/** Same primIndices and nodes as another tree: the requested strategy fell back to that builder. */
function sameTree(a: BVH, b: BVH): boolean {
  if (a.nodeCount !== b.nodeCount || a.primIndices.length !== b.primIndices.length) return false;
  for (let i = 0; i < a.primIndices.length; i++) if (a.primIndices[i] !== b.primIndices[i]) return false;
  const x = new Uint32Array(a.buffer),
    y = new Uint32Array(b.buffer);
  for (let i = 0; i < x.length; i++) if (x[i] !== y[i]) return false;
  return true;
}

function runScene(scene: Scene, args: Args): Row[] {
  const R = args.repeats;
  console.log(
    `\n## ${scene.name}: ${scene.mesh.indices ? scene.mesh.indices.length / 3 : scene.mesh.positions.length / 9} triangles, ` +
      `${scene.flat.length / 6} trace rays, ${scene.leak.length} edge/vertex rays, median of ${R}`,
  );
  printHeader();
  const rows: Row[] = [];
  const emit = (group: Row[]): void => {
    for (const r of group) {
      rows.push(r);
      printRow(r);
    }
  };
  const base: BuildOptions = { strategy: 'sah-binned', bins: 16, maxLeafSize: 4 };
  // 1. Triangle test, on one tree (default build).
  emit(
    measureGroup(
      scene,
      [
        { knob: 'triangle test', value: 'watertight', options: base, triangle: 'watertight', withLeaks: true },
        {
          knob: 'triangle test',
          value: 'moller',
          options: base,
          triangle: 'moller',
          withLeaks: true,
          shareTreeWith: 0,
        },
      ],
      R,
      null,
      // Traces are cheap next to builds and this ratio is the headline: three times the repeats.
      3 * R,
    ),
  );
  // 2. Builder (leaf size 4, watertight).
  const medianTree = buildBVH(scene.mesh, { strategy: 'median', maxLeafSize: 4 });
  const builders: [string, BuildOptions][] = [
    ['median', { strategy: 'median' }],
    ['lbvh', { strategy: 'lbvh' }],
    ...[4, 8, 16, 32, 64].map((bins): [string, BuildOptions] => [
      `sah-binned ${bins}`,
      { strategy: 'sah-binned', bins },
    ]),
    ['sah-sweep', { strategy: 'sah-sweep' }],
  ];
  emit(
    measureGroup(
      scene,
      builders.map(([value, o]) => ({
        knob: 'builder',
        value,
        options: { ...o, maxLeafSize: 4 },
        triangle: 'watertight' as const,
        withLeaks: false,
      })),
      R,
      medianTree,
    ),
  );
  // 3. Leaf size (binned SAH, 16 bins, watertight).
  emit(
    measureGroup(
      scene,
      [1, 2, 4, 8, 16].map((leaf) => ({
        knob: 'leaf size',
        value: String(leaf),
        options: { ...base, maxLeafSize: leaf },
        triangle: 'watertight' as const,
        withLeaks: false,
      })),
      R,
      null,
    ),
  );
  return rows;
}

function printHeader(): void {
  console.log(
    '| knob | value | build ms | (min) | SAH cost | nodes | depth | trace ms | (min) | Mrays/s | box/ray | tri/ray | hit % | leaks/M |\n' +
      '|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|',
  );
}

function printRow(r: Row): void {
  const f = (x: number, d = 1): string => x.toFixed(d);
  console.log(
    `| ${r.knob} | ${r.value} | ${f(r.buildMs)} | ${f(r.buildMsMin)} | ${f(r.sahCost, 2)} | ${r.nodes} | ${r.maxDepth} | ` +
      `${f(r.traceMs)} | ${f(r.traceMsMin)} | ` +
      `${f(r.raysPerSec / 1e6, 3)} | ${f(r.boxTestsPerRay)} | ${f(r.triangleTestsPerRay)} | ${f(100 * r.hitFraction)} | ` +
      `${r.leaksPerMillion === null ? '-' : f(r.leaksPerMillion, 0)} |${r.note ? ` ${r.note}` : ''}`,
  );
}

const SLAB_NOTE =
  'The core keeps only the conservative slab test (Ize 2013: far distance scaled by 1 + 2 gamma(3), NaN-safe); ' +
  'it has no unsafe variant, so "conservative vs unsafe" cannot be measured. Its cost is one multiply per box test.';

function main(): void {
  const args = parseArgs(process.argv.slice(2));
  const results: unknown[] = [];
  const skipped: { name: string; reason: string }[] = [];
  for (const name of args.meshes) {
    const t0 = performance.now();
    const loaded = loadNamed(name);
    if (!('mesh' in loaded)) {
      console.log(`\n## ${name}: skipped (${loaded.skipped})`);
      skipped.push({ name, reason: loaded.skipped });
      continue;
    }
    const { flat } = randomRays(loaded.mesh, args.rays, 7, 0.2);
    const leak = surfaceAimedRays(loaded.mesh, args.leakRays, 3, 0.05);
    console.log(`(loaded ${name} and made rays in ${(performance.now() - t0).toFixed(0)} ms)`);
    const scene: Scene = { name, mesh: loaded.mesh, flat, leak };
    const rows = runScene(scene, args);
    results.push({
      mesh: name,
      triangles: loaded.mesh.indices ? loaded.mesh.indices.length / 3 : loaded.mesh.positions.length / 9,
      traceRays: flat.length / 6,
      leakRays: leak.length,
      rows,
      slabTest: { unsafeVariantAvailable: false, note: SLAB_NOTE },
    });
  }
  console.log(`\nslab test: ${SLAB_NOTE}`);
  const out = {
    generated: new Date().toISOString(),
    command: `npx tsx bench/accuracy.ts ${process.argv.slice(2).join(' ')}`.trim(),
    node: process.version,
    cpu: cpus()[0]?.model ?? 'unknown',
    cpuCount: cpus().length,
    repeats: args.repeats,
    gcBetweenPhases: gc !== undefined,
    rays:
      'trace rays: random origins on a sphere of one scene diagonal, 80% aimed at random triangle points (f32, batch API); ' +
      'leak rays: aimed exactly (f64) at interior edges/vertices from 5% of the diagonal away, crossing the surface there',
    axes: { buildTime: 'buildMs', traceTime: 'traceMs' },
    meshes: results,
    skipped,
  };
  mkdirSync(dirname(args.out), { recursive: true });
  writeFileSync(args.out, JSON.stringify(out, null, 1));
  console.log(`wrote ${args.out}`);
}

main();
