/**
 * Motion benchmarks (never timed tests): what a moving scene costs per frame, measured side by side in one process.
 *
 *   npx tsx bench/motion.ts [--frames N] [--instances N] [--only refit|drift|tlas]
 *
 * - refit: the full Stanford dragon (871,414 triangles) twisting and breathing (src/effects/motion/deform.ts); per
 *   frame the vertices move (not timed) and the tree is refitted, WASM and TS on identical trees in alternating
 *   order; a WASM rebuild for comparison. Goal: WASM refit <= 20 ms per frame.
 * - drift: dragon-48k split into parts that drift apart: the quality ratio (SAH cost / cost at the last build) of
 *   refit-only frames, and what a rebuild costs next to a refit.
 * - tlas: 10,000 rigid instances of a few small meshes tumbling (src/effects/instances/tumble.ts); per frame only the
 *   TLAS is rebuilt (transform checks and inverses, world boxes, binned SAH), WASM and TS; one flat BVH over every
 *   transformed triangle built once for comparison. Goal: WASM TLAS rebuild <= 2 ms. Side by side with the old path
 *   (the inverses in TS, then the WASM build), in alternating order, and checked to build the same scenes.
 * Times are CPU time of this process (process.cpuUsage: user + system), as in bench/wasm-bench.ts, because the machine
 * is shared and wall-clock time mostly measures the other processes; "cold" is the first call in this fresh process (it includes the one-time setup:
 * the WASM refit's leaf-order vertex indices, the JIT warming up); warm figures are the median of the remaining
 * frames with the 10th-90th percentile spread.
 */
import { buildBVH, refit } from '../src/core/index';
import {
  createInstanceScene,
  flattenInstances,
  instancedTriangleCount,
  setInstanceTransforms,
  type Blas,
  type TlasBuilder,
} from '../src/core/instances';
import { icosphere, torus } from '../src/core/testing/scenes';
import type { BVH, Mesh } from '../src/core/types';
import { driftApartAt, makeDriftApart, makeTwistBreathe, twistBreatheAt } from '../src/effects/motion/deform';
import { makeTumble, tumbleAt } from '../src/effects/instances/tumble';
import { createWasmInstances } from '../src/wasm/instances';
import { createWasmCore } from '../src/wasm/wasm-core';
import { loadNamed } from './meshes';

const args = process.argv.slice(2);
const opt = (name: string, dflt: string): string => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : dflt;
};
const FRAMES = Number(opt('--frames', '40'));
const INSTANCES = Number(opt('--instances', '10000'));
const only = opt('--only', 'all');

function quantile(xs: number[], q: number): number {
  const s = [...xs].sort((a, b) => a - b);
  const i = (s.length - 1) * q;
  const lo = Math.floor(i);
  const hi = Math.ceil(i);
  return s[lo] + (s[hi] - s[lo]) * (i - lo);
}
function summary(label: string, cold: number, warm: number[]): string {
  return `${label.padEnd(38)} cold ${cold.toFixed(2).padStart(8)} ms   warm median ${quantile(warm, 0.5).toFixed(2).padStart(7)} ms  (p10 ${quantile(warm, 0.1).toFixed(2)}, p90 ${quantile(warm, 0.9).toFixed(2)}, ${warm.length} frames)`;
}
/** CPU time (user + system) of this process for one call, in ms: work on the other core does not count. */
function time(run: () => void): number {
  const t0 = process.cpuUsage();
  run();
  const d = process.cpuUsage(t0);
  return (d.user + d.system) / 1000;
}
function named(name: string): Mesh {
  const m = loadNamed(name);
  if (!('mesh' in m)) throw new Error(`${name}: ${m.skipped}`);
  return m.mesh;
}
/** A second tree with the same nodes (so the TS refit and the WASM refit each work on their own copy). */
function cloneTree(bvh: BVH): BVH {
  const buffer = bvh.buffer.slice(0);
  return { ...bvh, buffer, f32: new Float32Array(buffer), u32: new Uint32Array(buffer), leafTriangles: undefined };
}

async function benchRefit(): Promise<void> {
  const rest = named('dragon-871k');
  const core = await createWasmCore();
  const positions = rest.positions.slice();
  const mesh: Mesh = { positions, indices: rest.indices };
  const wasmTree = core.build(mesh, { strategy: 'sah-binned' });
  const tsTree = cloneTree(wasmTree);
  const motion = makeTwistBreathe(rest.positions, 871);
  const wasmMs: number[] = [];
  const tsMs: number[] = [];
  let ratio = 1;
  for (let f = 1; f <= FRAMES; f++) {
    const bad = twistBreatheAt(motion, f / 30, positions);
    if (bad >= 0) throw new Error(`frame ${f}: vertex ${bad} is not finite`);
    const order = f % 2 === 0;
    if (order) tsMs.push(time(() => refit(tsTree, mesh)));
    wasmMs.push(time(() => (ratio = core.refit(wasmTree, mesh).qualityRatio)));
    if (!order) tsMs.push(time(() => refit(tsTree, mesh)));
  }
  const rebuild: number[] = [];
  for (let k = 0; k < 3; k++) rebuild.push(time(() => core.build(mesh, { strategy: 'sah-binned' })));
  console.log(`refit: dragon-871k (${wasmTree.triangleCount} triangles), twist + breathe, ${FRAMES} frames at 30 fps`);
  console.log(summary('  WASM refit per frame', wasmMs[0], wasmMs.slice(1)));
  console.log(summary('  TS refit per frame', tsMs[0], tsMs.slice(1)));
  console.log(
    `  WASM rebuild (sah-binned)              median ${quantile(rebuild, 0.5).toFixed(1)} ms of 3 (min ${Math.min(...rebuild).toFixed(1)}, max ${Math.max(...rebuild).toFixed(1)}); quality ratio after ${FRAMES} refits ${ratio.toFixed(3)}`,
  );
  console.log(
    `  warm ratio TS / WASM refit: ${(quantile(tsMs.slice(1), 0.5) / quantile(wasmMs.slice(1), 0.5)).toFixed(2)}x`,
  );
}

async function benchDrift(): Promise<void> {
  const base = named('dragon-48k');
  const core = await createWasmCore();
  const drift = makeDriftApart(base, 48);
  const positions = drift.rest.slice();
  const mesh: Mesh = { positions, indices: null };
  const tree = core.build(mesh, { strategy: 'sah-binned' });
  const ratios: string[] = [];
  const refitMs: number[] = [];
  for (let f = 1; f <= 30; f++) {
    driftApartAt(drift, f * 0.2, positions);
    let q = 1;
    refitMs.push(time(() => (q = core.refit(tree, mesh).qualityRatio)));
    if (f % 5 === 0) ratios.push(`t=${(f * 0.2).toFixed(1)}s ${q.toFixed(2)}`);
  }
  const rebuild: number[] = [];
  for (let k = 0; k < 5; k++) rebuild.push(time(() => core.build(mesh, { strategy: 'sah-binned' })));
  console.log(`drift: dragon-48k (${tree.triangleCount} triangles) in 24 parts drifting apart, refit only`);
  console.log(`  quality ratio (SAH / SAH at build): ${ratios.join(', ')}`);
  console.log(summary('  WASM refit per frame', refitMs[0], refitMs.slice(1)));
  console.log(
    `  WASM rebuild median ${quantile(rebuild, 0.5).toFixed(2)} ms (p10 ${quantile(rebuild, 0.1).toFixed(2)}, p90 ${quantile(rebuild, 0.9).toFixed(2)})`,
  );
}

async function benchTlas(): Promise<void> {
  const meshes = [icosphere(1), torus(12, 6), icosphere(0)];
  const blases: Blas[] = meshes.map((mesh) => ({ bvh: buildBVH(mesh), mesh }));
  const ids = Array.from({ length: INSTANCES }, (_, i) => i % meshes.length);
  const tumble = makeTumble(INSTANCES, 10, 60, 1);
  const xf = new Float64Array(12 * INSTANCES);
  tumbleAt(tumble, 0, xf);
  const wasm = await createWasmInstances();
  // The old path side by side: the transforms checked and inverted in TS (inverseTransforms), then the WASM build.
  const oldWasm = await createWasmInstances();
  const tsInverses: TlasBuilder = (scene) => oldWasm.buildTlas(scene);
  const tsScene = createInstanceScene(blases, ids, xf);
  // The WASM scenes are made with the TS builder so that their first WASM rebuilds below are the cold ones.
  const wasmScene = createInstanceScene(blases, ids, xf);
  const lbvh = { strategy: 'lbvh', maxLeafSize: 1 } as const;
  const lbvhScene = createInstanceScene(blases, ids, xf, lbvh);
  const oldScene = createInstanceScene(blases, ids, xf);
  const oldLbvhScene = createInstanceScene(blases, ids, xf, lbvh);
  const wasmMs: number[] = [];
  const tsMs: number[] = [];
  const lbvhMs: number[] = [];
  const oldMs: number[] = [];
  const oldLbvhMs: number[] = [];
  for (let f = 1; f <= FRAMES; f++) {
    tumbleAt(tumble, f / 30, xf);
    // Alternate which path goes first, so neither always runs on the other's warm caches.
    const order = f % 2 === 0;
    if (order) tsMs.push(time(() => setInstanceTransforms(tsScene, xf)));
    const fresh = () => {
      wasmMs.push(time(() => setInstanceTransforms(wasmScene, xf, wasm.builder)));
      lbvhMs.push(time(() => setInstanceTransforms(lbvhScene, xf, wasm.builder)));
    };
    const old = () => {
      oldMs.push(time(() => setInstanceTransforms(oldScene, xf, tsInverses)));
      oldLbvhMs.push(time(() => setInstanceTransforms(oldLbvhScene, xf, tsInverses)));
    };
    if (order) {
      fresh();
      old();
    } else {
      old();
      fresh();
    }
    if (!order) tsMs.push(time(() => setInstanceTransforms(tsScene, xf)));
  }
  for (const [a, b] of [
    [wasmScene, oldScene],
    [lbvhScene, oldLbvhScene],
  ]) {
    const same = a.tlas.nodeCount === b.tlas.nodeCount && a.inverses.every((x, i) => Object.is(x, b.inverses[i]));
    if (!same) throw new Error('the WASM inverses path and the TS inverses path built different scenes');
  }
  const flat = flattenInstances(wasmScene);
  const core = await createWasmCore();
  const flatMs = time(() => core.build(flat, { strategy: 'sah-binned' }));
  console.log(
    `tlas: ${INSTANCES} tumbling instances of ${meshes.length} meshes (${instancedTriangleCount(wasmScene)} triangles in all), TLAS rebuilt per frame`,
  );
  console.log(summary('  WASM TLAS rebuild per frame (binned SAH)', wasmMs[0], wasmMs.slice(1)));
  console.log(summary('  WASM TLAS rebuild per frame (LBVH)', lbvhMs[0], lbvhMs.slice(1)));
  console.log(summary('  old path, inverses in TS (binned SAH)', oldMs[0], oldMs.slice(1)));
  console.log(summary('  old path, inverses in TS (LBVH)', oldLbvhMs[0], oldLbvhMs.slice(1)));
  const ratio = (a: number[], b: number[]) => (quantile(a.slice(1), 0.5) / quantile(b.slice(1), 0.5)).toFixed(2);
  console.log(
    `  warm ratio old / new path: binned ${ratio(oldMs, wasmMs)}x, LBVH ${ratio(oldLbvhMs, lbvhMs)}x (per-frame pairs, alternating order)`,
  );
  console.log(summary('  TS TLAS rebuild per frame', tsMs[0], tsMs.slice(1)));
  console.log(
    `  TLAS SAH cost: binned ${wasmScene.tlas.buildSahCost?.toFixed(2)}, LBVH ${lbvhScene.tlas.buildSahCost?.toFixed(2)}`,
  );
  console.log(
    `  one flat BVH over all ${flat.positions.length / 9} world triangles (WASM, once): ${flatMs.toFixed(1)} ms`,
  );
  console.log(
    `  warm ratio TS / WASM TLAS: ${(quantile(tsMs.slice(1), 0.5) / quantile(wasmMs.slice(1), 0.5)).toFixed(2)}x; flat rebuild / WASM TLAS: ${(flatMs / quantile(wasmMs.slice(1), 0.5)).toFixed(0)}x`,
  );
}

if (only === 'all' || only === 'refit') await benchRefit();
if (only === 'all' || only === 'drift') await benchDrift();
if (only === 'all' || only === 'tlas') await benchTlas();
