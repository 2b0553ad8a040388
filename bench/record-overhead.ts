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
 *   npx tsx bench/record-overhead.ts [--runs 9] [--meshes bunny,dragon-203k,dragon-871k] [--strategies median,...]
 *                                    [--procs 4] [--control] (A/A: neither copy stripped: shows the harness's bias)
 */
import { spawnSync } from 'node:child_process';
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
const STRATEGIES = arg('strategies', 'median,sah-binned,sah-sweep,lbvh').split(',') as Strategy[];
/** A/A control: both copies keep their hooks, so the ratio shows the harness's own bias (should be ~1). */
const CONTROL = args.includes('--control');
/** Processes per variant (each runs --runs timed builds). */
const PROCS = Number(arg('procs', '4'));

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

type Build = (mesh: Mesh, o: BuildOptions) => BVH;

/** Two copies of src/core in a temp dir: 'hooks' unchanged, 'stripped' with the builders' recorder hooks removed. */
function prepareCopies(): { root: string; removed: number } {
  const root = join(tmpdir(), `bvhlab-overhead-${process.pid}`);
  rmSync(root, { recursive: true, force: true });
  let removed = 0;
  for (const [name, strip] of [
    ['hooks', false],
    ['stripped', !CONTROL],
  ] as const) {
    const dir = join(root, name);
    mkdirSync(dir, { recursive: true });
    cpSync(resolve('src/core'), join(dir, 'core'), { recursive: true });
    if (!strip) continue;
    for (const f of readdirSync(join(dir, 'core/build'))) {
      const p = join(dir, 'core/build', f);
      const r = stripRecorder(readFileSync(p, 'utf8'));
      removed += r.removed;
      writeFileSync(p, r.out);
    }
  }
  return { root, removed };
}

/** The comparison only means something if both copies build the same tree (checked in the parent, untimed). */
async function sameTrees(root: string, mesh: Mesh, o: BuildOptions): Promise<boolean> {
  const load = async (v: string) =>
    ((await import(pathToFileURL(join(root, v, 'core/build/index.ts')).href)) as { buildBVH: Build }).buildBVH;
  const a = (await load('hooks'))(mesh, o);
  const b = (await load('stripped'))(mesh, o);
  return (
    Buffer.compare(Buffer.from(a.buffer), Buffer.from(b.buffer)) === 0 &&
    Buffer.compare(Buffer.from(a.primIndices.buffer), Buffer.from(b.primIndices.buffer)) === 0
  );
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

/** Child mode: times `runs` builds of one copy on one mesh, prints the CPU ms per build as JSON. */
async function child(copyDir: string, meshFile: string, strategy: Strategy, runs: number): Promise<void> {
  const mod = (await import(pathToFileURL(join(copyDir, 'core/build/index.ts')).href)) as { buildBVH: Build };
  const raw = readFileSync(meshFile);
  const head = new Uint32Array(raw.buffer, raw.byteOffset, 2);
  const nPos = head[0];
  const nIdx = head[1];
  const positions = new Float32Array(raw.buffer.slice(raw.byteOffset + 8, raw.byteOffset + 8 + 4 * nPos));
  const indices = new Uint32Array(
    raw.buffer.slice(raw.byteOffset + 8 + 4 * nPos, raw.byteOffset + 8 + 4 * (nPos + nIdx)),
  );
  const mesh: Mesh = { positions, indices };
  const o: BuildOptions = { strategy, maxLeafSize: 4 };
  for (let w = 0; w < 2; w++) mod.buildBVH(mesh, o); // JIT warm-up
  const t: number[] = [];
  for (let r = 0; r < runs; r++) t.push(time(() => mod.buildBVH(mesh, o)));
  process.stdout.write(JSON.stringify(t) + '\n');
}

async function main() {
  if (args[0] === '--child') return child(args[1], args[2], args[3] as Strategy, Number(args[4]));
  const { root, removed } = prepareCopies();
  console.log(
    `recorder hooks removed from the stripped builders: ${removed}${CONTROL ? ' (CONTROL run: nothing removed)' : ''}`,
  );
  console.log(
    `each variant runs in its own process (no shared JIT state), ${PROCS} processes per variant alternating, ` +
      `${RUNS} timed builds each after 2 warm-ups; CPU time; ratio = median(hooks) / median(stripped)`,
  );
  console.log('mesh          strategy     hooks ms   stripped ms   ratio    (per-process median ratios)');
  const all: number[] = [];
  for (const id of MESHES) {
    const mesh = await loadBuiltinMesh(id);
    const meshFile = join(root, `${id}.bin`);
    const idx = mesh.indices ?? new Uint32Array(0);
    const headBuf = Buffer.from(new Uint32Array([mesh.positions.length, idx.length]).buffer);
    writeFileSync(
      meshFile,
      Buffer.concat([
        headBuf,
        Buffer.from(mesh.positions.buffer, mesh.positions.byteOffset, mesh.positions.byteLength),
        Buffer.from(idx.buffer, idx.byteOffset, idx.byteLength),
      ]),
    );
    for (const strategy of STRATEGIES) {
      const o: BuildOptions = { strategy, maxLeafSize: 4 };
      if (!(await sameTrees(root, mesh, o)))
        throw new Error(`${id} ${strategy}: the stripped copy builds a different tree`);
      const th: number[] = [];
      const ts: number[] = [];
      const pairs: number[] = [];
      for (let p = 0; p < PROCS; p++) {
        const order = p % 2 === 0 ? ['hooks', 'stripped'] : ['stripped', 'hooks'];
        const got: Record<string, number[]> = {};
        for (const v of order) {
          const r = spawnSync(
            process.execPath,
            [...process.execArgv, process.argv[1], '--child', join(root, v), meshFile, strategy, String(RUNS)],
            {
              encoding: 'utf8',
              maxBuffer: 1 << 20,
            },
          );
          if (r.status !== 0) throw new Error(`child failed: ${r.stderr}`);
          got[v] = JSON.parse(r.stdout.trim().split('\n').pop()!) as number[];
        }
        th.push(...got.hooks);
        ts.push(...got.stripped);
        pairs.push(median(got.hooks) / median(got.stripped));
      }
      const ratio = median(th) / median(ts);
      all.push(ratio);
      console.log(
        `${id.padEnd(13)} ${strategy.padEnd(11)} ${median(th).toFixed(1).padStart(9)} ${median(ts).toFixed(1).padStart(13)} ` +
          `${ratio.toFixed(4).padStart(7)}    (${pairs.map((x) => x.toFixed(3)).join(' ')})`,
      );
    }
  }
  console.log(`median over cells: ${median(all).toFixed(4)} (goal: within 1.03)`);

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
