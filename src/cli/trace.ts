/** `bvhlab trace MESH --rays RAYS.json`: closest (or any) hits of the given rays. */
import { readFile } from 'node:fs/promises';
import type { TriangleTest } from '../core/types';
import { parseArgs } from './args';
import { BUILD_FLAGS, CORE_FLAG, type Output, buildOptionsFrom, engineFrom, timeMs } from './common';
import type { EngineCounters } from './engine';
import { CliError, UsageError } from './errors';
import { instanceTrace, isInstanceSceneArg } from './instances';
import { loadMeshArg } from './load';
import { packRaysJson } from './rays';

const MAX_TEXT_LINES = 50;

async function readRays(path: string): Promise<Float64Array> {
  let text: string;
  try {
    text = await readFile(path, 'utf8');
  } catch (e) {
    const code = (e as NodeJS.ErrnoException).code;
    throw new CliError(
      `${path}: ${code === 'ENOENT' ? 'no such file' : `cannot read the file (${code ?? String(e)})`}`,
    );
  }
  let doc: unknown;
  try {
    doc = JSON.parse(text);
  } catch (e) {
    throw new CliError(`${path}: invalid JSON (${(e as Error).message.replace(/\s+/g, ' ')})`);
  }
  return packRaysJson(path, doc);
}

export async function traceCommand(argv: string[], io: Output): Promise<void> {
  const { positionals, flags } = parseArgs(argv, {
    ...CORE_FLAG,
    ...BUILD_FLAGS,
    rays: { type: 'string' },
    any: { type: 'boolean' },
    triangle: { type: 'string', choices: ['watertight', 'moller'] },
    json: { type: 'boolean' },
  });
  if (positionals.length !== 1) throw new UsageError(`trace takes one MESH argument (see bvhlab --help)`);
  if (flags.rays === undefined) throw new UsageError(`trace needs --rays RAYS.json (see bvhlab --help)`);
  if (isInstanceSceneArg(positionals[0])) {
    const rays = await readRays(flags.rays as string);
    const triangle = (flags.triangle as TriangleTest | undefined) ?? 'watertight';
    const core = (flags.core as 'ts' | 'wasm' | undefined) ?? 'ts';
    const opts = { any: flags.any === true, json: flags.json === true, triangle };
    return instanceTrace(positionals[0], rays, buildOptionsFrom(flags), core, opts, io);
  }
  const engine = await engineFrom(flags);
  const rays = await readRays(flags.rays as string);
  const mesh = await loadMeshArg(positionals[0]);
  const tree = engine.build(mesh, buildOptionsFrom(flags));
  const n = rays.length / 6;
  const counters: EngineCounters = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
  const options = {
    triangle: ((flags.triangle as TriangleTest | undefined) ?? 'watertight') as TriangleTest,
    counters,
  };
  let hits: (boolean | null | { t: number; prim: number })[];
  let hitCount = 0;
  let ms: number;
  if (flags.any) {
    const outHit = new Uint8Array(n);
    ms = timeMs(() => {
      hitCount = engine.traceAny(tree, rays, outHit, options);
    });
    hits = Array.from(outHit, (h) => h === 1);
  } else {
    // f64: the JSON prints t as the double the core computed.
    const outT = new Float64Array(n);
    const outPrim = new Int32Array(n);
    ms = timeMs(() => {
      hitCount = engine.traceClosest(tree, rays, outT, outPrim, options);
    });
    hits = Array.from(outPrim, (prim, i) => (prim < 0 ? null : { t: outT[i], prim }));
  }
  engine.dispose(tree);
  const stats = { rays: n, hits: hitCount, ms, boxTests: counters.boxTests, triangleTests: counters.triangleTests };
  if (flags.json) {
    io.out(JSON.stringify({ hits, stats }));
    return;
  }
  hits.slice(0, MAX_TEXT_LINES).forEach((h, i) => {
    if (h === null || h === false) io.out(`ray ${i}: miss`);
    else if (h === true) io.out(`ray ${i}: hit`);
    else io.out(`ray ${i}: t ${h.t} triangle ${h.prim}`);
  });
  if (n > MAX_TEXT_LINES) io.out(`... ${n - MAX_TEXT_LINES} more rays (use --json for all)`);
  io.out(
    `${n} rays, ${hitCount} hits, ${ms.toFixed(2)} ms, ${counters.boxTests} box tests, ${counters.triangleTests} triangle tests (${engine.name} core, ${tree.strategy}, ${options.triangle})`,
  );
}
