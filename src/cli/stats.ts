/** `bvhlab stats MESH`: build one tree and print its metrics (and the build time alone). */
import { parseArgs } from './args';
import { STATS_USAGE } from './usage';
import { BUILD_FLAGS, CORE_FLAG, type Output, buildOptionsFrom, engineFrom, timeMs } from './common';
import { UsageError } from './errors';
import { loadMeshArg } from './load';
import type { EngineTree } from './engine';
import { instanceStats, isInstanceSceneArg } from './instances';

export async function statsCommand(argv: string[], io: Output): Promise<void> {
  const { positionals, flags } = parseArgs(argv, { ...CORE_FLAG, ...BUILD_FLAGS, json: { type: 'boolean' } });
  if (positionals.length !== 1) throw new UsageError(`stats takes one MESH argument (usage: ${STATS_USAGE})`);
  if (isInstanceSceneArg(positionals[0])) {
    const core = (flags.core as 'ts' | 'wasm' | undefined) ?? 'ts';
    return instanceStats(positionals[0], buildOptionsFrom(flags), core, flags.json === true, io);
  }
  const engine = await engineFrom(flags);
  const mesh = await loadMeshArg(positionals[0]);
  const options = buildOptionsFrom(flags);
  let tree: EngineTree | null = null;
  const buildMs = timeMs(() => {
    tree = engine.build(mesh, options);
  });
  const built = tree as unknown as EngineTree;
  const m = engine.metrics(built);
  const result = {
    triangles: m.triangles,
    nodes: m.nodes,
    leaves: m.leaves,
    maxDepth: m.maxDepth,
    meanLeafDepth: m.meanLeafDepth,
    sahCost: m.sahCost,
    buildMs,
    bytes: m.bytes,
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
