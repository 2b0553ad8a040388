/**
 * What recording costs when it is OFF. The builders carry `if (rec !== null) ...` hooks (one null check per node
 * or per bin sweep); this benchmark builds a copy of src/core with every recorder hook removed from the builders
 * (text transformation into a temporary directory: the statements guarded by `rec !== null` are deleted, remaining
 * `rec !== null` tests become `false`) and times buildBVH with recorder: null against that stripped copy, side by
 * side, interleaved, same mesh, same options. Reports the median ratio per strategy and mesh.
 *
 * The fast traversal (src/core/query/traverse.ts) contains no recording code at all (the instrumented traversal is
 * a separate function in src/core/record/), so its overhead is zero by construction; the benchmark also reports
 * what recording a ray costs when it is ON, for information.
 *
 *   npx tsx bench/record-overhead.ts [--runs 9] [--meshes bunny,dragon-203k,dragon-871k]
 */
import { cpSync, mkdirSync, readFileSync, readdirSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { buildBVH, closestHit, type Ray } from '../src/core';
import type { BuildOptions, BVH, Mesh, Strategy } from '../src/core/types';
import { recordTraversal } from '../src/core/record/traverse';
import { loadBuiltinMesh } from '../src/mesh/node';
import { EventWriter } from '../src/worker/event-codec';

const args = process.argv.slice(2);
const arg = (name: string, def: string) => {
  const i = args.indexOf(`--${name}`);
  return i >= 0 ? args[i + 1] : def;
};
const RUNS = Number(arg('runs', '9'));
const MESHES = arg('meshes', 'bunny,dragon-203k,dragon-871k').split(',');
const STRATEGIES: Strategy[] = ['median', 'sah-binned', 'sah-sweep', 'lbvh'];

/** Removes `if (rec !== null) <statement or block>` from a source text; counts the removals. */
export function stripRecorder(src: string): { out: string; removed: number } {
  const head = /if \(rec !== null\)\s*/g;
  let out = '';
  let at = 0;
  let removed = 0;
  for (let m = head.exec(src); m; m = head.exec(src)) {
    let i = m.index + m[0].length;
    if (src[i] === '{') {
      let depth = 0;
      for (; i < src.length; i++) {
        if (src[i] === '{') depth++;
        else if (src[i] === '}' && --depth === 0) break;
      }
      i++;
    } else {
      let depth = 0;
      for (; i < src.length; i++) {
        const c = src[i];
        if (c === '(' || c === '[' || c === '{') depth++;
        else if (c === ')' || c === ']' || c === '}') depth--;
        else if (c === ';' && depth === 0) break;
      }
      i++;
    }
    out += src.slice(at, m.index) + '/* recorder hook removed */';
    at = i;
    head.lastIndex = i;
    removed++;
  }
  out += src.slice(at);
  out = out.replace(/rec !== null/g, 'false').replace(/const rec = opts\.recorder;/g, 'const rec = null;');
  return { out, removed };
}

async function strippedBuild(): Promise<{ build: (mesh: Mesh, o: BuildOptions) => BVH; removed: number }> {
  const dir = join(tmpdir(), `bvhlab-stripped-${process.pid}`);
  rmSync(dir, { recursive: true, force: true });
  mkdirSync(dir, { recursive: true });
  cpSync(resolve('src/core'), join(dir, 'core'), { recursive: true });
  let removed = 0;
  for (const f of readdirSync(join(dir, 'core/build'))) {
    const p = join(dir, 'core/build', f);
    const r = stripRecorder(readFileSync(p, 'utf8'));
    removed += r.removed;
    writeFileSync(p, r.out);
  }
  const mod = (await import(pathToFileURL(join(dir, 'core/build/index.ts')).href)) as { buildBVH: typeof buildBVH };
  return { build: mod.buildBVH, removed };
}

const median = (a: number[]) => {
  const s = [...a].sort((x, y) => x - y);
  return s.length % 2 ? s[(s.length - 1) / 2] : 0.5 * (s[s.length / 2 - 1] + s[s.length / 2]);
};

/**
 * CPU time of this process in ms (user + system), not wall time: the machine is shared by several engineers, and
 * CPU time is far less disturbed by other processes taking the cores than the wall clock is.
 */
function time(f: () => void): number {
  const t0 = process.cpuUsage();
  f();
  const d = process.cpuUsage(t0);
  return (d.user + d.system) / 1000;
}

async function main() {
  const stripped = await strippedBuild();
  console.log(`recorder hooks removed from the stripped builders: ${stripped.removed}`);
  console.log(`runs per cell: ${RUNS} (interleaved, order alternating); ratio = with hooks (recorder null) / stripped`);
  console.log('mesh          strategy     hooks ms   stripped ms   median ratio   (min..max ratio)');
  const all: number[] = [];
  for (const id of MESHES) {
    const mesh = await loadBuiltinMesh(id);
    for (const strategy of STRATEGIES) {
      const o: BuildOptions = { strategy, maxLeafSize: 4 };
      // Same trees, or the comparison is meaningless.
      const a = buildBVH(mesh, o);
      const b = stripped.build(mesh, o);
      if (Buffer.compare(Buffer.from(a.buffer), Buffer.from(b.buffer)) !== 0)
        throw new Error(`${id} ${strategy}: trees differ`);
      const ta: number[] = [];
      const tb: number[] = [];
      const ratios: number[] = [];
      // Small meshes: more runs (and the first ones warm the JIT up, untimed).
      const runs = mesh.positions.length < 3e5 ? RUNS * 5 : RUNS;
      for (let w = 0; w < (runs > RUNS ? 5 : 1); w++) {
        buildBVH(mesh, o);
        stripped.build(mesh, o);
      }
      for (let r = 0; r < runs; r++) {
        let x: number, y: number;
        if (r % 2 === 0) {
          x = time(() => buildBVH(mesh, o));
          y = time(() => stripped.build(mesh, o));
        } else {
          y = time(() => stripped.build(mesh, o));
          x = time(() => buildBVH(mesh, o));
        }
        ta.push(x);
        tb.push(y);
        ratios.push(x / y);
      }
      const mr = median(ratios);
      all.push(mr);
      console.log(
        `${id.padEnd(13)} ${strategy.padEnd(11)} ${median(ta).toFixed(1).padStart(9)} ${median(tb).toFixed(1).padStart(13)} ` +
          `${mr.toFixed(4).padStart(14)}   (${Math.min(...ratios).toFixed(3)}..${Math.max(...ratios).toFixed(3)})`,
      );
    }
  }
  console.log(`median of all cells: ${median(all).toFixed(4)} (goal: within 1.03)`);

  // Recording ON, for information: a ray recorded vs the fast path, on the bunny.
  const mesh = await loadBuiltinMesh('bunny');
  const bvh = buildBVH(mesh, { strategy: 'sah-binned' });
  const rays: Ray[] = [];
  for (let i = 0; i < 2000; i++) {
    const a = (i * 2.399963) % (2 * Math.PI);
    rays.push({
      ox: Math.cos(a),
      oy: 0.11 + 0.05 * Math.sin(i),
      oz: Math.sin(a),
      dx: -Math.cos(a) - 0.02,
      dy: 0,
      dz: -Math.sin(a),
      tMin: 0,
      tMax: Infinity,
    });
  }
  const hit = { t: 0, prim: 0, u: 0, v: 0 };
  let events = 0;
  const w = new EventWriter((b) => (events += b.count));
  const fast: number[] = [];
  const rec: number[] = [];
  for (let r = 0; r < 5; r++) {
    rays.forEach((ray) => closestHit(bvh, mesh, ray, hit));
    for (const ray of rays) recordTraversal(bvh, mesh, ray, hit, w);
    w.flush();
  }
  events = 0;
  for (let r = 0; r < RUNS; r++) {
    fast.push(time(() => rays.forEach((ray) => closestHit(bvh, mesh, ray, hit))));
    rec.push(
      time(() => {
        for (const ray of rays) recordTraversal(bvh, mesh, ray, hit, w);
        w.flush();
      }),
    );
  }
  console.log(
    `recording ON (information): 2000 bunny rays fast ${median(fast).toFixed(2)} ms, recorded ${median(rec).toFixed(2)} ms ` +
      `(${(events / RUNS / 2000).toFixed(0)} events per ray, ${(((events / RUNS / median(rec)) * 1000) / 1e6).toFixed(1)} M events/s encoded)`,
  );
}

void main();
