/** `bvhlab stats MESH`: build one tree and print its metrics (and the build time alone). */
import { parseArgs } from './args';
import { STATS_USAGE } from './usage';
import { BUILD_FLAGS, CORE_FLAG, type Output, buildOptionsFrom, engineFrom, timeMs } from './common';
import { UsageError } from './errors';
import type { FlagValues } from './args';
import { closeSync, openSync, readSync, statSync } from 'node:fs';
import { BUILTIN_MESHES, isBuiltinMeshId } from '../mesh/node';
import { loadMeshArg, triangleCount } from './load';
import type { MeshBVH } from 'three-mesh-bvh';
import type { ThreeStrategy } from './three-bvh';
import type { EngineTree } from './engine';
import { instanceStats, isInstanceSceneArg } from './instances';

/**
 * `stats MESH --three SAH|CENTER`: one build by three-mesh-bvh instead (for the cold comparison of `bench`, which
 * runs each builder's first build in a fresh process), with its build time and its SAH cost in our formula.
 */
async function threeStats(arg: string, strategy: ThreeStrategy, flags: FlagValues, io: Output): Promise<void> {
  if (strategy !== 'SAH' && strategy !== 'CENTER') throw new UsageError(`--three takes SAH or CENTER, not ${strategy}`);
  // Loaded only here: three-mesh-bvh is a dev dependency, the other commands never need it.
  const { buildThreeBvh, meshGeometry, threeSahCost } = await import('./three-bvh');
  const mesh = await loadMeshArg(arg);
  const leaf = (flags.leaf as number | undefined) ?? 4;
  const geometry = meshGeometry(mesh);
  let bvh: MeshBVH | null = null;
  const buildMs = timeMs(() => (bvh = buildThreeBvh(geometry, strategy, leaf)));
  const triangles = triangleCount(mesh);
  const result = { builder: `three-mesh-bvh ${strategy}`, triangles, buildMs, sahCost: threeSahCost(bvh!, triangles) };
  io.out(flags.json ? JSON.stringify(result) : `three-mesh-bvh ${strategy}: buildMs ${buildMs.toFixed(1)}`);
}

/**
 * The triangle count of MESH when it is known before the file is read: a builtin id, or a binary STL (its size
 * says it); else 0. The WASM warm-up grows its memory for that many triangles while the mesh is read.
 */
export function expectedTriangles(arg: string): number {
  if (isBuiltinMeshId(arg)) return BUILTIN_MESHES[arg].triangles;
  if (!/\.stl$/i.test(arg)) return 0;
  try {
    const size = statSync(arg).size;
    const head = Buffer.alloc(84);
    const fd = openSync(arg, 'r');
    try {
      readSync(fd, head, 0, 84, 0);
    } finally {
      closeSync(fd);
    }
    const n = head.readUInt32LE(80);
    return size === 84 + 50 * n ? n : 0; // an ASCII STL (or a damaged one): unknown
  } catch {
    return 0;
  }
}

export async function statsCommand(argv: string[], io: Output): Promise<void> {
  const { positionals, flags } = parseArgs(argv, {
    ...CORE_FLAG,
    ...BUILD_FLAGS,
    json: { type: 'boolean' },
    three: { type: 'string', choices: ['SAH', 'CENTER'] },
  });
  if (positionals.length !== 1) throw new UsageError(`stats takes one MESH argument (usage: ${STATS_USAGE})`);
  if (isInstanceSceneArg(positionals[0])) {
    const core = (flags.core as 'ts' | 'wasm' | undefined) ?? 'ts';
    return instanceStats(positionals[0], buildOptionsFrom(flags), core, flags.json === true, io);
  }
  if (flags.three !== undefined) return threeStats(positionals[0], flags.three as ThreeStrategy, flags, io);
  // The engine loads (and the WASM one warms up: tier-up builds on a small mesh, and its memory grown to what a
  // build of this mesh needs when the count is known up front) while the mesh file is read.
  let warmUpMs = 0;
  let memoryMs = 0;
  let warmed = false;
  const expected = expectedTriangles(positionals[0]);
  const loading = engineFrom(flags).then((e) => {
    const w = (e as { warmUp?: (n: number) => { buildsMs: number; memoryMs: number } }).warmUp;
    if (typeof w === 'function') {
      const r = w.call(e, expected);
      warmUpMs = r.buildsMs;
      memoryMs = r.memoryMs;
      warmed = true;
    }
    return e;
  });
  const [engine, mesh] = await Promise.all([loading, loadMeshArg(positionals[0])]);
  const options = buildOptionsFrom(flags);
  let tree: EngineTree | null = null;
  const buildMs = timeMs(() => {
    tree = engine.build(mesh, options);
  });
  const built = tree as unknown as EngineTree;
  // The histogram is not part of the summary.
  const { leafSizeHistogram: _histogram, bytes, ...shape } = engine.metrics(built);
  const result = {
    ...shape,
    buildMs,
    bytes,
    // The WASM engine's warm-up before this first build, overlapped with reading the mesh (absent for TS): its
    // tier-up builds, and growing its memory (0 when the triangle count is not known before the mesh is read).
    ...(warmed ? { warmUpMs, memoryMs } : {}),
  };
  engine.dispose(built);
  if (flags.json) {
    io.out(JSON.stringify(result));
    return;
  }
  io.out(`mesh           ${positionals[0]}`);
  io.out(
    `strategy       ${built.strategy}${options.strategy && options.strategy !== built.strategy ? ` (asked for ${options.strategy})` : ''}`,
  );
  io.out(`core           ${engine.name}`);
  io.out(`triangles      ${result.triangles}`);
  io.out(`nodes          ${result.nodes}`);
  io.out(`leaves         ${result.leaves}`);
  io.out(`maxDepth       ${result.maxDepth}`);
  io.out(`meanLeafDepth  ${result.meanLeafDepth.toFixed(2)}`);
  io.out(`sahCost        ${result.sahCost.toFixed(3)}`);
  io.out(`buildMs        ${result.buildMs.toFixed(1)}`);
  io.out(`bytes          ${result.bytes}`);
}
