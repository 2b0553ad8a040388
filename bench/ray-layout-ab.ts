/**
 * Before/after benchmark of a change to the batch ray layout (issue #15: 6 f32 -> 6 f64 per ray, f32 -> f64 t), both
 * versions in ONE process, alternating: the batch traces of this checkout (TS core traceClosestBatch, WASM core
 * traceClosest) against those of an older checkout's src/ tree, each fed its own layout (the old one the same rays
 * rounded to f32). Same tree for all four (built once by this checkout's TS core: the node format did not change).
 * Times are CPU time of this process; every round runs the four in a rotating order; medians and spread over rounds.
 *
 *   git archive <old-rev> src | tar -x -C /tmp/old && ln -s $PWD/node_modules /tmp/old/node_modules
 *   (cd /tmp/old && node src/wasm/ensure-built.mjs)         # the old bvh.wasm, built from the old sources
 *   npx tsx bench/ray-layout-ab.ts --old /tmp/old [--meshes bunny,dragon-871k] [--rays N] [--runs R]
 *
 * Meshes: names of bench/meshes.ts (bunny, dragon-48k, dragon-871k, ...). Ray sets as bench/wasm-bench.ts: a pinhole
 * camera on +z and incoherent rays (origins on a sphere of one diagonal, aimed into the box).
 */
import { resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { buildBVH, traceClosestBatch } from '../src/core/index';
import type { BVH, Mesh } from '../src/core/types';
import { createWasmCore, type WasmCore } from '../src/wasm/wasm-core';
import { loadNamed } from './meshes';

const args = process.argv.slice(2);
const opt = (name: string, dflt: string): string => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : dflt;
};
const OLD = opt('--old', '');
if (OLD === '') throw new Error('--old DIR (an extracted src/ tree of the revision to compare with) is required');
const RAYS = Number(opt('--rays', '131072'));
const RUNS = Number(opt('--runs', '9'));
const MESHES = opt('--meshes', 'bunny,dragon-871k').split(',');

type OldBatch = (bvh: BVH, mesh: Mesh, rays: Float32Array, outT: Float32Array, outPrim: Int32Array) => number;
interface OldWasm {
  traceClosest(bvh: BVH, mesh: Mesh, rays: Float32Array, outT: Float32Array, outPrim: Int32Array): number;
}
const oldCore = (await import(pathToFileURL(resolve(OLD, 'src/core/index.ts')).href)) as {
  traceClosestBatch: OldBatch;
};
const oldWasmMod = (await import(pathToFileURL(resolve(OLD, 'src/wasm/wasm-core.ts')).href)) as {
  createWasmCore: () => Promise<OldWasm>;
};
const oldWasm = await oldWasmMod.createWasmCore();
const newWasm: WasmCore = await createWasmCore();

const cpuMs = (): number => {
  const u = process.cpuUsage();
  return (u.user + u.system) / 1000;
};
const timeIt = (fn: () => void): number => {
  const t = cpuMs();
  fn();
  return cpuMs() - t;
};
const median = (xs: number[]): number => {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : 0.5 * (s[m - 1] + s[m]);
};
const quartiles = (xs: number[]): [number, number] => {
  const s = [...xs].sort((a, b) => a - b);
  return [s[Math.floor((s.length - 1) / 4)], s[Math.ceil((3 * (s.length - 1)) / 4)]];
};

function boundsOf(mesh: Mesh): { lo: number[]; hi: number[]; ctr: number[]; diag: number } {
  const p = mesh.positions;
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < p.length; i += 3) {
    for (let k = 0; k < 3; k++) {
      lo[k] = Math.min(lo[k], p[i + k]);
      hi[k] = Math.max(hi[k], p[i + k]);
    }
  }
  const ctr = [0, 1, 2].map((k) => 0.5 * (lo[k] + hi[k]));
  return { lo, hi, ctr, diag: Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) };
}

function cameraRays(mesh: Mesh, n: number): Float64Array {
  const { ctr, diag } = boundsOf(mesh);
  const rays = new Float64Array(6 * n);
  const side = Math.round(Math.sqrt(n));
  for (let i = 0; i < n; i++) {
    const px = ((i % side) + 0.5) / side - 0.5;
    const py = (Math.floor(i / side) + 0.5) / side - 0.5;
    const l = Math.hypot(px * 0.73, py * 0.73, 1);
    rays.set([ctr[0], ctr[1], ctr[2] + 1.2 * diag, (px * 0.73) / l, (py * 0.73) / l, -1 / l], 6 * i);
  }
  return rays;
}

function incoherentRays(mesh: Mesh, n: number, seed = 12345): Float64Array {
  const { lo, hi, ctr, diag } = boundsOf(mesh);
  let s = seed;
  const rnd = (): number => (s = (Math.imul(s, 1664525) + 1013904223) >>> 0) / 4294967296;
  const rays = new Float64Array(6 * n);
  for (let i = 0; i < n; i++) {
    const z = 2 * rnd() - 1,
      phi = 2 * Math.PI * rnd(),
      r = Math.sqrt(1 - z * z);
    const o = [ctr[0] + diag * r * Math.cos(phi), ctr[1] + diag * r * Math.sin(phi), ctr[2] + diag * z];
    const d = [0, 1, 2].map((k) => lo[k] + rnd() * (hi[k] - lo[k]) - o[k]);
    const l = Math.hypot(d[0], d[1], d[2]);
    rays.set([o[0], o[1], o[2], d[0] / l, d[1] / l, d[2] / l], 6 * i);
  }
  return rays;
}

const fmt = (x: number, d = 1): string => x.toFixed(d);
console.log(`ray layout A/B: new = this checkout (f64 rays and t), old = ${OLD} (f32); ${RUNS} rounds, CPU ms`);
console.log(
  '| mesh | rays | core | old ms (median, IQR) | new ms (median, IQR) | new/old per round: median (min-max) |',
);
console.log('|---|---|---|---|---|---|');
for (const name of MESHES) {
  const loaded = loadNamed(name);
  if (!('mesh' in loaded)) {
    console.log(`| ${name} | skipped: ${loaded.skipped} |`);
    continue;
  }
  const mesh = loaded.mesh;
  const bvh = buildBVH(mesh, { strategy: 'sah-binned' });
  for (const [kind, rays64] of [
    ['camera', cameraRays(mesh, RAYS)],
    ['incoherent', incoherentRays(mesh, RAYS)],
  ] as const) {
    const rays32 = Float32Array.from(rays64);
    const n = RAYS;
    const o32 = new Float32Array(n);
    const o64 = new Float64Array(n);
    const p = new Int32Array(n);
    const variants: [string, () => void][] = [
      ['ts old', () => oldCore.traceClosestBatch(bvh, mesh, rays32, o32, p)],
      ['ts new', () => traceClosestBatch(bvh, mesh, rays64, o64, p)],
      ['wasm old', () => oldWasm.traceClosest(bvh, mesh, rays32, o32, p)],
      ['wasm new', () => newWasm.traceClosest(bvh, mesh, rays64, o64, p)],
    ];
    // Warm-up: JIT, the TS child-pair entries, each WASM core's resident scene and traversal entries.
    for (const [, f] of variants) f();
    const times = variants.map(() => [] as number[]);
    for (let r = 0; r < RUNS; r++) {
      for (let j = 0; j < variants.length; j++) {
        const i = (j + r) % variants.length;
        times[i].push(timeIt(variants[i][1]));
      }
    }
    for (const [core, a, b] of [
      ['TS', 0, 1],
      ['WASM', 2, 3],
    ] as const) {
      const ratios = times[b].map((t, r) => t / times[a][r]);
      const [aq1, aq3] = quartiles(times[a]);
      const [bq1, bq3] = quartiles(times[b]);
      console.log(
        `| ${name} | ${kind} ${n} | ${core} | ${fmt(median(times[a]))} (${fmt(aq1)}-${fmt(aq3)}) | ${fmt(median(times[b]))} (${fmt(bq1)}-${fmt(bq3)}) | ${fmt(median(ratios), 3)} (${fmt(Math.min(...ratios), 3)}-${fmt(Math.max(...ratios), 3)}) |`,
      );
    }
  }
}
