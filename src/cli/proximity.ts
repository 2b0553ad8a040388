/**
 * `bvhlab collide A B`, `bvhlab nearest MESH --points P.json`, `bvhlab cull MESH --frustum F.json`,
 * `bvhlab range MESH --points P.json --radius R`: the proximity
 * queries of the core (src/core/query/collide.ts, nearest.ts, cull.ts) from the command line, with --json output
 * for checking against other tools. Answers are in input triangle order (file order).
 */
import { buildBVH } from '../core/build/index';
import { collide } from '../core/query/collide';
import { frustumCull } from '../core/query/cull';
import { nearestPoint, trianglesWithin, type NearestHit } from '../core/query/nearest';
import type { Mesh } from '../core/types';
import { parseArgs, type FlagSpecs } from './args';
import { BUILD_FLAGS, CORE_FLAG, type Output, buildOptionsFrom, timeMs } from './common';
import { CliError, UsageError } from './errors';
import { parsePlanes, parsePoints, parseTransform, readJsonFile } from './json-input';
import { loadMeshArg, triangleCount } from './load';

const MAX_TEXT_LINES = 50;

/** The WASM proximity kernels (src/wasm/proximity.ts), loaded only for --core wasm. */
async function wasmProximity() {
  const { WasmProximity } = await import('../wasm/proximity');
  return WasmProximity.create();
}

function rethrowRange(e: unknown): never {
  if (e instanceof RangeError) throw new CliError(e.message);
  throw e;
}

export async function collideCommand(argv: string[], io: Output): Promise<void> {
  const { positionals, flags } = parseArgs(argv, {
    ...BUILD_FLAGS,
    ...CORE_FLAG,
    transform: { type: 'string' },
    first: { type: 'boolean' },
    json: { type: 'boolean' },
  });
  if (positionals.length !== 2) throw new UsageError('collide takes two mesh arguments A B (see bvhlab --help)');
  const path = flags.transform as string | undefined;
  const transform = path === undefined ? null : parseTransform(path, await readJsonFile(path));
  const a = await loadMeshArg(positionals[0]);
  const b = await loadMeshArg(positionals[1]);
  const options = buildOptionsFrom(flags);
  const bvhA = buildBVH(a, options);
  const bvhB = buildBVH(b, options);
  const counters = { boxPairTests: 0, trianglePairTests: 0 };
  let flat: Uint32Array = new Uint32Array(0);
  let ms = 0;
  const wasm = flags.core === 'wasm' ? await wasmProximity() : null;
  try {
    const opts = { counters, first: flags.first === true };
    ms = timeMs(() => {
      flat = wasm ? wasm.collide(bvhA, a, bvhB, b, transform, opts) : collide(bvhA, a, bvhB, b, transform, opts);
    });
  } catch (e) {
    rethrowRange(e);
  }
  const pairs: [number, number][] = [];
  for (let k = 0; k < flat.length; k += 2) pairs.push([flat[k], flat[k + 1]]);
  const stats = {
    trianglesA: triangleCount(a),
    trianglesB: triangleCount(b),
    boxPairTests: counters.boxPairTests,
    trianglePairTests: counters.trianglePairTests,
    bruteForcePairTests: triangleCount(a) * triangleCount(b),
    ms,
  };
  if (flags.json) {
    io.out(JSON.stringify({ pairs, stats }));
    return;
  }
  for (const [i, j] of pairs.slice(0, MAX_TEXT_LINES)) io.out(`A triangle ${i} meets B triangle ${j}`);
  if (pairs.length > MAX_TEXT_LINES) io.out(`... ${pairs.length - MAX_TEXT_LINES} more pairs (use --json for all)`);
  io.out(
    `${pairs.length} intersecting pairs, ${ms.toFixed(2)} ms, ${stats.boxPairTests} box pair tests, ${stats.trianglePairTests} triangle pair tests (brute force: ${stats.bruteForcePairTests})`,
  );
}

async function treeFor(argv: string[], extra: FlagSpecs) {
  const { positionals, flags } = parseArgs(argv, { ...BUILD_FLAGS, ...extra, json: { type: 'boolean' } });
  if (positionals.length !== 1) throw new UsageError('takes one MESH argument (see bvhlab --help)');
  return { positionals, flags };
}

export async function nearestCommand(argv: string[], io: Output): Promise<void> {
  const { positionals, flags } = await treeFor(argv, { points: { type: 'string' }, ...CORE_FLAG });
  if (flags.points === undefined) throw new UsageError('nearest needs --points P.json (see bvhlab --help)');
  const path = flags.points as string;
  const points = parsePoints(path, await readJsonFile(path));
  const mesh: Mesh = await loadMeshArg(positionals[0]);
  const bvh = buildBVH(mesh, buildOptionsFrom(flags));
  const n = points.length / 3;
  const counters = { boxTests: 0, triangleTests: 0 };
  const results: { distance: number | null; prim: number; point: [number, number, number] | null }[] = [];
  const hit: NearestHit = { prim: -1, distance: Infinity, x: 0, y: 0, z: 0 };
  const answers = new Float64Array(5 * n);
  const wasm = flags.core === 'wasm' ? await wasmProximity() : null;
  const ms = timeMs(() => {
    if (wasm) wasm.nearest(bvh, mesh, points, answers, { counters });
    else {
      for (let i = 0; i < n; i++) {
        nearestPoint(bvh, mesh, points[3 * i], points[3 * i + 1], points[3 * i + 2], hit, { counters });
        answers.set([hit.prim, hit.distance, hit.x, hit.y, hit.z], 5 * i);
      }
    }
  });
  for (let i = 0; i < n; i++) {
    const prim = answers[5 * i];
    results.push(
      prim < 0
        ? { distance: null, prim: -1, point: null }
        : { distance: answers[5 * i + 1], prim, point: [answers[5 * i + 2], answers[5 * i + 3], answers[5 * i + 4]] },
    );
  }
  const stats = { points: n, triangles: triangleCount(mesh), ...counters, ms };
  if (flags.json) {
    io.out(JSON.stringify({ results, stats }));
    return;
  }
  results.slice(0, MAX_TEXT_LINES).forEach((r, i) => {
    if (r.point === null) io.out(`point ${i}: no triangles`);
    else io.out(`point ${i}: distance ${r.distance} to triangle ${r.prim} at (${r.point.join(', ')})`);
  });
  if (n > MAX_TEXT_LINES) io.out(`... ${n - MAX_TEXT_LINES} more points (use --json for all)`);
  io.out(
    `${n} points, ${ms.toFixed(2)} ms, ${counters.boxTests} box tests, ${counters.triangleTests} triangle tests (brute force: ${n * stats.triangles})`,
  );
}

export async function cullCommand(argv: string[], io: Output): Promise<void> {
  const { positionals, flags } = await treeFor(argv, { frustum: { type: 'string' } });
  if (flags.frustum === undefined) throw new UsageError('cull needs --frustum F.json (see bvhlab --help)');
  const path = flags.frustum as string;
  const planes = parsePlanes(path, await readJsonFile(path));
  const mesh = await loadMeshArg(positionals[0]);
  const bvh = buildBVH(mesh, buildOptionsFrom(flags));
  const counters = { nodesClassified: 0, trianglesTested: 0, trianglesAccepted: 0 };
  let visible: Uint32Array = new Uint32Array(0);
  const ms = timeMs(() => {
    visible = frustumCull(bvh, mesh, planes, { counters });
  });
  const stats = { triangles: triangleCount(mesh), visible: visible.length, ...counters, ms };
  if (flags.json) {
    io.out(JSON.stringify({ visible: Array.from(visible), stats }));
    return;
  }
  io.out(
    `${visible.length} of ${stats.triangles} triangles may be visible, ${ms.toFixed(2)} ms, ${counters.nodesClassified} node boxes classified, ${counters.trianglesTested} triangle boxes tested, ${counters.trianglesAccepted} accepted with their subtree`,
  );
}

/** A --radius value: a finite number >= 0 (the flag parser knows integers only). */
function parseRadius(text: string | undefined): number {
  if (text === undefined) throw new UsageError('range needs --radius R, a distance >= 0 (see bvhlab --help)');
  const r = Number(text);
  if (text.trim() === '' || !Number.isFinite(r) || r < 0) {
    throw new UsageError(`--radius "${text}" is not a finite number >= 0`);
  }
  return r;
}

export async function rangeCommand(argv: string[], io: Output): Promise<void> {
  const { positionals, flags } = await treeFor(argv, {
    points: { type: 'string' },
    radius: { type: 'string' },
    ...CORE_FLAG,
  });
  if (flags.points === undefined) throw new UsageError('range needs --points P.json (see bvhlab --help)');
  const radius = parseRadius(flags.radius as string | undefined);
  const path = flags.points as string;
  const points = parsePoints(path, await readJsonFile(path));
  const mesh: Mesh = await loadMeshArg(positionals[0]);
  const bvh = buildBVH(mesh, buildOptionsFrom(flags));
  const n = points.length / 3;
  const counters = { boxTests: 0, triangleTests: 0 };
  const results: { triangles: number[] }[] = [];
  const wasm = flags.core === 'wasm' ? await wasmProximity() : null;
  const within = wasm ? wasm.range.bind(wasm) : trianglesWithin;
  const ms = timeMs(() => {
    for (let i = 0; i < n; i++) {
      const found = within(bvh, mesh, points[3 * i], points[3 * i + 1], points[3 * i + 2], radius, { counters });
      results.push({ triangles: Array.from(found) });
    }
  });
  const stats = { points: n, radius, triangles: triangleCount(mesh), ...counters, ms };
  if (flags.json) {
    io.out(JSON.stringify({ results, stats }));
    return;
  }
  results.slice(0, MAX_TEXT_LINES).forEach((r, i) => {
    const shown = r.triangles.slice(0, 20).join(', ');
    const more = r.triangles.length > 20 ? `, ... (${r.triangles.length - 20} more)` : '';
    io.out(
      `point ${i}: ${r.triangles.length} triangles within ${radius}${r.triangles.length ? `: ${shown}${more}` : ''}`,
    );
  });
  if (n > MAX_TEXT_LINES) io.out(`... ${n - MAX_TEXT_LINES} more points (use --json for all)`);
  io.out(
    `${n} points, ${ms.toFixed(2)} ms, ${counters.boxTests} box tests, ${counters.triangleTests} triangle tests (brute force: ${n * stats.triangles})`,
  );
}
