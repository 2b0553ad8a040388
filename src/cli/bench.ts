/**
 * `bvhlab bench MESH...`: our four build strategies against three-mesh-bvh (SAH and CENTER), measured
 * side by side in one run: the cold build time (the first build in a fresh process, what a user waits for: median
 * of --cold processes per builder, run interleaved, the headline), the warm build time (median of --repeat builds
 * in this process after warm-up builds), SAH cost (our formula for both),
 * closest-hit Mrays/s on camera rays and on seeded incoherent rays, the ours/theirs ratios, and a
 * correctness check: how many of our hits disagree with three-mesh-bvh's (t within 1e-4 relative),
 * so a fast but wrong result shows as wrong.
 */
import { spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import type { BufferGeometry } from 'three';
import type { MeshBVH } from 'three-mesh-bvh';
import type { BuildOptions, Mesh, Strategy } from '../core/types';
import { parseArgs } from './args';
import { BENCH_USAGE } from './usage';
import { CORE_FLAG, type Output, STRATEGIES, engineFrom, median, timeMs } from './common';
import type { Engine, EngineTree } from './engine';
import { UsageError } from './errors';
import { loadMeshArg, triangleCount } from './load';
import { cameraRays, incoherentRays, meshBounds } from './rays';
import { type ThreeStrategy, buildThreeBvh, meshGeometry, threeSahCost, traceThree } from './three-bvh';

const DEFAULT_RAYS = 200_000;
const DEFAULT_REPEAT = 3;
const DEFAULT_COLD = 3;
const DEFAULT_LEAF = 4;
const T_TOLERANCE = 1e-4;
const THREE_STRATEGIES: readonly ThreeStrategy[] = ['SAH', 'CENTER'];

export interface BuilderResult {
  builder: string;
  /** The strategy the engine reports it really used (ours only). */
  builtStrategy?: string;
  /** Warm: median of the in-process builds (after warm-up builds). */
  buildMs: number;
  /** Cold: median of one build per fresh process (absent with --cold 0). */
  coldBuildMs?: number;
  /** The cold builds themselves, in round order. */
  coldBuilds?: number[];
  sahCost: number;
  cameraMrays: number;
  incoherentMrays: number;
  cameraHits: number;
  incoherentHits: number;
  /** Rays whose hit (or miss) differs from three-mesh-bvh SAH's: t differs by more than 1e-4 relative. */
  disagreements: { camera: number; incoherent: number };
}

export interface Ratio {
  ours: Strategy;
  theirs: ThreeStrategy;
  /** ours / theirs warm build time (below 1: we build faster). */
  buildTime: number;
  /** ours / theirs cold build time (first build in a fresh process each). */
  coldBuildTime?: number;
  /** ours / theirs Mrays/s (above 1: we trace faster). */
  cameraMrays: number;
  incoherentMrays: number;
}

export interface MeshBench {
  mesh: string;
  triangles: number;
  ours: BuilderResult[];
  threeMeshBvh: BuilderResult[];
  ratios: Ratio[];
}

interface RaySet {
  rays: Float64Array;
  count: number;
}

/** Number of rays whose results differ: hit vs miss, or t off by more than T_TOLERANCE relative. */
export function countDisagreements(a: Float64Array, b: Float64Array): number {
  let n = 0;
  for (let i = 0; i < a.length; i++) {
    const x = a[i];
    const y = b[i];
    if (x === y) continue;
    if (x === Infinity || y === Infinity || Math.abs(x - y) > T_TOLERANCE * Math.max(Math.abs(x), Math.abs(y))) n++;
  }
  return n;
}

/** The first `maxTriangles` triangles of a mesh (for warm-up builds). */
function prefixMesh(mesh: Mesh, maxTriangles: number): Mesh {
  if (triangleCount(mesh) <= maxTriangles) return mesh;
  if (mesh.indices) return { positions: mesh.positions, indices: mesh.indices.subarray(0, 3 * maxTriangles) };
  return { positions: mesh.positions.subarray(0, 9 * maxTriangles), indices: null };
}

const mrays = (count: number, ms: number) => (ms > 0 ? count / (ms * 1000) : Infinity);

/** One tree builder in the comparison: build (timed), then trace; the last built tree is kept. */
interface Contender {
  label: string;
  builtStrategy?: () => string;
  warmUp(prefix: Mesh, rays: Float64Array): void;
  /** Builds a new tree (replacing the previous one); returns the build time in ms (preparation excluded). */
  build(): number;
  sahCost(): number;
  /** Makes the current tree ready for queries (untimed; see Engine.prepare). */
  prepare(): void;
  /** Closest hits of `rays` into outT (Infinity on a miss); returns the hit count. */
  trace(rays: Float64Array, outT: Float64Array): number;
  dispose(): void;
}

function oursContender(engine: Engine, mesh: Mesh, strategy: Strategy, leaf: number): Contender {
  const options: BuildOptions = { strategy, maxLeafSize: leaf };
  const traceOptions = { triangle: 'watertight' as const, counters: null };
  let tree: EngineTree | null = null;
  let outPrim = new Int32Array(0);
  const current = () => tree as EngineTree;
  const trace = (t: EngineTree, rays: Float64Array, outT: Float64Array) => {
    if (outPrim.length < outT.length) outPrim = new Int32Array(outT.length);
    return engine.traceClosest(t, rays, outT, outPrim, traceOptions);
  };
  return {
    label: `ours ${strategy}`,
    builtStrategy: () => current().strategy,
    warmUp(prefix, rays) {
      const t = engine.build(prefix, options);
      trace(t, rays, new Float64Array(rays.length / 6));
      engine.dispose(t);
    },
    build() {
      if (tree) engine.dispose(tree);
      tree = null;
      return timeMs(() => (tree = engine.build(mesh, options)));
    },
    sahCost: () => engine.metrics(current()).sahCost,
    prepare: () => engine.prepare(current()),
    trace: (rays, outT) => trace(current(), rays, outT),
    dispose() {
      if (tree) engine.dispose(tree);
      tree = null;
    },
  };
}

function threeContender(mesh: Mesh, strategy: ThreeStrategy, leaf: number): Contender {
  let bvh: MeshBVH | null = null;
  const tris = triangleCount(mesh);
  const current = () => bvh as MeshBVH;
  return {
    label: `three-mesh-bvh ${strategy}`,
    warmUp(prefix, rays) {
      traceThree(buildThreeBvh(meshGeometry(prefix), strategy, leaf), rays, new Float64Array(rays.length / 6));
    },
    build() {
      bvh = null;
      // A fresh geometry each time (outside the timing): MeshBVH reorders the index it is given.
      const geometry: BufferGeometry = meshGeometry(mesh);
      return timeMs(() => (bvh = buildThreeBvh(geometry, strategy, leaf)));
    },
    sahCost: () => threeSahCost(current(), tris),
    prepare: () => {},
    trace: (rays, outT) => traceThree(current(), rays, outT),
    dispose() {
      bvh = null;
    },
  };
}

/**
 * One build per fresh process for every builder, `rounds` times, interleaved (round k starts k builders later, so a
 * slow phase of the shared machine hits all alike): `bvhlab stats MESH --json` for ours (the engine loads, and the
 * WASM one warms up, while the mesh is read, as in the page), `stats --three` for three-mesh-bvh.
 */
function coldBuilds(arg: string, core: string, leaf: number, rounds: number, log: (s: string) => void): number[][] {
  const bin = fileURLToPath(new URL('../../bin/bvhlab.mjs', import.meta.url));
  const jobs: string[][] = [
    ...STRATEGIES.map((s) => ['--core', core, '--strategy', s]),
    ...THREE_STRATEGIES.map((s) => ['--three', s]),
  ];
  const times: number[][] = jobs.map(() => []);
  for (let k = 0; k < rounds; k++) {
    log(`bench: ${arg}: cold builds (a fresh process each), round ${k + 1}/${rounds}`);
    for (let j = 0; j < jobs.length; j++) {
      const i = (j + k) % jobs.length;
      const run = spawnSync(process.execPath, [bin, 'stats', arg, ...jobs[i], '--leaf', String(leaf), '--json'], {
        encoding: 'utf8',
        maxBuffer: 1 << 20,
      });
      if (run.status !== 0) throw new Error(`cold build ${jobs[i].join(' ')} failed: ${run.stderr.trim()}`);
      times[i].push((JSON.parse(run.stdout) as { buildMs: number }).buildMs);
    }
  }
  return times;
}

async function benchMesh(
  name: string,
  mesh: Mesh,
  engine: Engine,
  opts: { rays: number; repeat: number; leaf: number; seed: number; cold: number },
  log: (s: string) => void,
): Promise<MeshBench> {
  const cold = opts.cold > 0 ? coldBuilds(name, engine.name, opts.leaf, opts.cold, log) : null;
  const tris = triangleCount(mesh);
  const box = meshBounds(mesh);
  const sets: Record<'camera' | 'incoherent', RaySet> = {
    camera: { rays: cameraRays(box, opts.rays), count: opts.rays },
    incoherent: { rays: incoherentRays(box, opts.rays, opts.seed), count: opts.rays },
  };
  const warmCount = Math.min(opts.rays, 2000);
  const traceRepeat = Math.min(opts.repeat, 3);
  const contenders: Contender[] = [
    ...STRATEGIES.map((s) => oursContender(engine, mesh, s, opts.leaf)),
    ...THREE_STRATEGIES.map((s) => threeContender(mesh, s, opts.leaf)),
  ];
  const n = contenders.length;

  // Untimed warm-up on a small prefix, so the first contender measured does not also pay for JIT
  // compilation of shared code.
  const warmMesh = prefixMesh(mesh, 20_000);
  for (const c of contenders) c.warmUp(warmMesh, sets.incoherent.rays.subarray(0, warmCount * 6));

  // Round-robin, starting one contender later each round: on a shared, noisy machine a slow phase
  // then hits every contender alike instead of whichever happened to run during it.
  const buildTimes: number[][] = contenders.map(() => []);
  for (let k = 0; k < opts.repeat; k++) {
    log(`bench: ${name}: builds, round ${k + 1}/${opts.repeat}`);
    for (let j = 0; j < n; j++) {
      const i = (j + k) % n;
      buildTimes[i].push(contenders[i].build());
    }
  }
  const outT = contenders.map(() => ({ camera: new Float64Array(opts.rays), incoherent: new Float64Array(opts.rays) }));
  const traceTimes = contenders.map(() => ({ camera: [] as number[], incoherent: [] as number[] }));
  const hits = contenders.map(() => ({ camera: 0, incoherent: 0 }));
  for (const kind of ['camera', 'incoherent'] as const) {
    for (const c of contenders) c.trace(sets[kind].rays.subarray(0, warmCount * 6), outT[0][kind]);
    for (let k = 0; k < traceRepeat; k++) {
      log(`bench: ${name}: ${kind} rays, round ${k + 1}/${traceRepeat}`);
      for (let j = 0; j < n; j++) {
        const i = (j + k) % n;
        let h = 0;
        // Untimed: the WASM engine holds one tree in its memory at a time, so each contender's tree is made
        // resident (uploaded, traversal entries laid out) before its timed trace.
        contenders[i].prepare();
        traceTimes[i][kind].push(timeMs(() => (h = contenders[i].trace(sets[kind].rays, outT[i][kind]))));
        hits[i][kind] = h;
      }
    }
  }

  // three-mesh-bvh SAH's hits are the reference for the disagreement counts.
  const ref = outT[STRATEGIES.length];
  const results: BuilderResult[] = contenders.map((c, i) => ({
    builder: c.label,
    ...(c.builtStrategy ? { builtStrategy: c.builtStrategy() } : {}),
    buildMs: median(buildTimes[i]),
    ...(cold ? { coldBuildMs: median(cold[i]), coldBuilds: cold[i] } : {}),
    sahCost: c.sahCost(),
    cameraMrays: mrays(opts.rays, median(traceTimes[i].camera)),
    incoherentMrays: mrays(opts.rays, median(traceTimes[i].incoherent)),
    cameraHits: hits[i].camera,
    incoherentHits: hits[i].incoherent,
    disagreements: {
      camera: countDisagreements(outT[i].camera, ref.camera),
      incoherent: countDisagreements(outT[i].incoherent, ref.incoherent),
    },
  }));
  for (const c of contenders) c.dispose();
  const ours = results.slice(0, STRATEGIES.length);
  const theirs = results.slice(STRATEGIES.length);

  const ratios: Ratio[] = [];
  ours.forEach((o, i) => {
    THREE_STRATEGIES.forEach((s, j) => {
      const t = theirs[j];
      ratios.push({
        ours: STRATEGIES[i],
        theirs: s,
        buildTime: o.buildMs / t.buildMs,
        ...(o.coldBuildMs !== undefined && t.coldBuildMs ? { coldBuildTime: o.coldBuildMs / t.coldBuildMs } : {}),
        cameraMrays: o.cameraMrays / t.cameraMrays,
        incoherentMrays: o.incoherentMrays / t.incoherentMrays,
      });
    });
  });
  return { mesh: name, triangles: tris, ours, threeMeshBvh: theirs, ratios };
}

function pad(s: string, n: number, left = false): string {
  return left ? s.padStart(n) : s.padEnd(n);
}

function formatTable(
  b: MeshBench,
  opts: { rays: number; repeat: number; leaf: number; cold: number },
  core: string,
): string[] {
  const lines: string[] = [];
  const coldNote = opts.cold > 0 ? `cold = median of ${opts.cold} fresh processes; ` : '';
  lines.push(
    `${b.mesh}: ${b.triangles.toLocaleString('en-US')} triangles; ${opts.rays.toLocaleString('en-US')} camera + ${opts.rays.toLocaleString('en-US')} incoherent rays; leaf size ${opts.leaf}; ${coldNote}warm = median of ${opts.repeat} in-process builds; ${core} core`,
  );
  lines.push(
    pad('builder', 24) +
      pad('cold ms', 10, true) +
      pad('warm ms', 10, true) +
      pad('SAH cost', 10, true) +
      pad('camera Mray/s', 15, true) +
      pad('incoh. Mray/s', 15, true) +
      pad('hits cam/inc', 17, true) +
      pad('disagree cam/inc', 18, true),
  );
  for (const r of [...b.ours, ...b.threeMeshBvh]) {
    const name =
      r.builtStrategy && r.builder !== `ours ${r.builtStrategy}` ? `${r.builder} (=${r.builtStrategy})` : r.builder;
    lines.push(
      pad(name, 24) +
        pad(r.coldBuildMs !== undefined ? r.coldBuildMs.toFixed(1) : '–', 10, true) +
        pad(r.buildMs.toFixed(1), 10, true) +
        pad(r.sahCost.toFixed(2), 10, true) +
        pad(r.cameraMrays.toFixed(3), 15, true) +
        pad(r.incoherentMrays.toFixed(3), 15, true) +
        pad(`${r.cameraHits}/${r.incoherentHits}`, 17, true) +
        pad(
          r.builder === 'three-mesh-bvh SAH'
            ? '(reference)'
            : `${r.disagreements.camera}/${r.disagreements.incoherent}`,
          18,
          true,
        ),
    );
  }
  lines.push(
    'ours / three-mesh-bvh   cold build (<1 faster)   warm build (<1 faster)   camera Mray/s (>1 faster)   incoherent Mray/s (>1 faster)',
  );
  lines.push(
    pad('', 24) +
      pad('vs SAH   vs CENTER', 24, true) +
      pad('vs SAH   vs CENTER', 24, true) +
      pad('vs SAH   vs CENTER', 28, true) +
      pad('vs SAH   vs CENTER', 32, true),
  );
  for (const s of STRATEGIES) {
    const [a, c] = THREE_STRATEGIES.map((t) => b.ratios.find((r) => r.ours === s && r.theirs === t)!);
    const pair = (x: number, y: number) => `${x.toFixed(2).padStart(6)}   ${y.toFixed(2).padStart(9)}`;
    const coldPair =
      a.coldBuildTime !== undefined && c.coldBuildTime !== undefined ? pair(a.coldBuildTime, c.coldBuildTime) : '–';
    lines.push(
      pad(s, 24) +
        pad(coldPair, 24, true) +
        pad(pair(a.buildTime, c.buildTime), 24, true) +
        pad(pair(a.cameraMrays, c.cameraMrays), 28, true) +
        pad(pair(a.incoherentMrays, c.incoherentMrays), 32, true),
    );
  }
  return lines;
}

export async function benchCommand(argv: string[], io: Output): Promise<void> {
  const { positionals, flags } = parseArgs(argv, {
    ...CORE_FLAG,
    json: { type: 'boolean' },
    rays: { type: 'int', min: 1, max: 50_000_000 },
    repeat: { type: 'int', min: 1, max: 1000 },
    cold: { type: 'int', min: 0, max: 100 },
    leaf: { type: 'int', min: 1, max: 255 },
    seed: { type: 'int', min: 0, max: 0xffffffff },
  });
  if (positionals.length === 0) throw new UsageError(`bench needs at least one MESH (usage: ${BENCH_USAGE})`);
  const opts = {
    rays: (flags.rays as number | undefined) ?? DEFAULT_RAYS,
    repeat: (flags.repeat as number | undefined) ?? DEFAULT_REPEAT,
    cold: (flags.cold as number | undefined) ?? DEFAULT_COLD,
    leaf: (flags.leaf as number | undefined) ?? DEFAULT_LEAF,
    seed: (flags.seed as number | undefined) ?? 1,
  };
  const engine = await engineFrom(flags);
  const results: MeshBench[] = [];
  for (const arg of positionals) {
    io.err(`bench: loading ${arg}`);
    const mesh = await loadMeshArg(arg);
    const b = await benchMesh(arg, mesh, engine, opts, (s) => io.err(s));
    results.push(b);
    if (!flags.json) {
      io.out(formatTable(b, opts, engine.name).join('\n'));
      io.out('');
    }
  }
  if (flags.json) {
    io.out(
      JSON.stringify({
        core: engine.name,
        rays: opts.rays,
        repeat: opts.repeat,
        cold: opts.cold,
        leafSize: opts.leaf,
        seed: opts.seed,
        meshes: results,
      }),
    );
  }
}
