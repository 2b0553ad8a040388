/**
 * The `bvhlab` CLI contract, run as a subprocess (node bin/bvhlab.mjs ...) on small generated meshes:
 * stats --json keys, trace --json shape checked against brute force (prim in file order), --any,
 * one-line errors with non-zero exit codes, and the bench --json shape.
 */
import { mulberry32 } from '../../src/core/random';
import { spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { type Vec3, boxQuads, objText, plyAscii, triangulate } from './mesh-fixtures';

const ROOT = join(import.meta.dirname, '..', '..');
const BIN = join(ROOT, 'bin', 'bvhlab.mjs');

interface Run {
  code: number | null;
  stdout: string;
  stderr: string;
}

function bvhlab(...args: string[]): Run {
  const r = spawnSync(process.execPath, [BIN, ...args], { cwd: ROOT, encoding: 'utf8', timeout: 120_000 });
  return { code: r.status, stdout: r.stdout, stderr: r.stderr };
}

/** mulberry32 */
const rng = mulberry32;

// A scene of scattered triangles (overlapping along many rays, so "closest" matters), then a box of quads.
const r = rng(2024);
const vertices: Vec3[] = [];
const faces: number[][] = [];
for (let i = 0; i < 30; i++) {
  const c = [r() * 8 - 4, r() * 8 - 4, r() * 8 - 4];
  for (let k = 0; k < 3; k++) vertices.push([c[0] + r() * 3 - 1.5, c[1] + r() * 3 - 1.5, c[2] + r() * 3 - 1.5]);
  faces.push([3 * i, 3 * i + 1, 3 * i + 2]);
}
const box = boxQuads([-5, -5, -5], [5, 5, 5]);
const base = vertices.length;
vertices.push(...box.vertices);
faces.push(...box.quads.map((q) => q.map((i) => i + base)));
const triangles = triangulate(faces);

/** Double-precision closest hit (Möller–Trumbore) over all triangles: [t, prim, second-best t]. */
function bruteForce(ray: number[]): { t: number; prim: number; second: number } {
  let best = Infinity;
  let prim = -1;
  let second = Infinity;
  triangles.forEach((tri, k) => {
    const [a, b, c] = tri.map((i) => vertices[i]);
    const e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    const e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    const d = ray.slice(3);
    const p = [d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]];
    const det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
    if (Math.abs(det) < 1e-12) return;
    const s = [ray[0] - a[0], ray[1] - a[1], ray[2] - a[2]];
    const u = (s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) / det;
    const q = [s[1] * e1[2] - s[2] * e1[1], s[2] * e1[0] - s[0] * e1[2], s[0] * e1[1] - s[1] * e1[0]];
    const v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
    const t = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det;
    if (u < 0 || v < 0 || u + v > 1 || t < 0) return;
    if (t < best) {
      second = best;
      best = t;
      prim = k;
    } else if (t < second) second = t;
  });
  return { t: best, prim, second };
}

// Rays from inside and outside the box towards points well inside random triangles (unnormalized
// directions of random length), plus rays from outside pointing away (misses).
const rays: number[][] = [];
for (let i = 0; i < 120; i++) {
  const tri = triangles[Math.floor(r() * triangles.length)].map((k) => vertices[k]);
  const u = 0.15 + 0.35 * r();
  const v = 0.15 + 0.35 * r();
  const target = [0, 1, 2].map((a) => tri[0][a] * (1 - u - v) + tri[1][a] * u + tri[2][a] * v);
  const origin = [r() * 16 - 8, r() * 16 - 8, r() * 16 - 8];
  const scale = 0.1 + 3 * r();
  rays.push([...origin, ...[0, 1, 2].map((a) => (target[a] - origin[a]) * scale)]);
}
for (let i = 0; i < 10; i++) rays.push([20 + i, 20, 20, 1, 0.5 + i / 10, 0.3]);

let dir = '';
const path = (name: string) => join(dir, name);

beforeAll(() => {
  dir = mkdtempSync(join(tmpdir(), 'bvhlab-cli-'));
  writeFileSync(path('scene.ply'), plyAscii(vertices, faces));
  writeFileSync(path('scene.obj'), objText(vertices, faces, { objects: [10, 26] }));
  writeFileSync(path('rays.json'), JSON.stringify(rays));
  writeFileSync(
    path('bad-rays.json'),
    JSON.stringify([
      [0, 0, 0, 1, 0, 0],
      [0, 0, 0, 1, 'x', 0],
    ]),
  );
  writeFileSync(path('broken.ply'), plyAscii(vertices, [[0, 1, 999]]));
});
afterAll(() => rmSync(dir, { recursive: true, force: true }));

function expectOneLineError(run: Run, code: number, message: RegExp): void {
  expect(run.code).toBe(code);
  expect(run.stdout).toBe('');
  const lines = run.stderr.trimEnd().split('\n');
  expect(lines).toHaveLength(1);
  expect(lines[0]).toMatch(message);
}

// Each subprocess starts tsx (about 1 s, much more on a loaded machine): allow generous time.
describe('bvhlab CLI', { timeout: 240_000 }, () => {
  it('--help prints the usage and exits 0', () => {
    const run = bvhlab('--help');
    expect(run.code).toBe(0);
    for (const cmd of ['stats', 'trace', 'bench']) expect(run.stdout).toContain(`bvhlab ${cmd} MESH`);
  });

  it('stats --json prints exactly the documented keys, for every strategy', () => {
    for (const strategy of ['median', 'sah-sweep', 'sah-binned', 'lbvh']) {
      const run = bvhlab('stats', path('scene.ply'), '--strategy', strategy, '--leaf', '2', '--json');
      expect(run.code).toBe(0);
      const stats = JSON.parse(run.stdout);
      expect(Object.keys(stats).sort()).toEqual(
        ['bytes', 'buildMs', 'leaves', 'maxDepth', 'meanLeafDepth', 'nodes', 'sahCost', 'triangles'].sort(),
      );
      expect(stats.triangles).toBe(triangles.length);
      for (const v of Object.values(stats)) expect(Number.isFinite(v)).toBe(true);
      expect(stats.nodes).toBeGreaterThanOrEqual(stats.leaves);
      expect(stats.leaves).toBeGreaterThanOrEqual(Math.ceil(triangles.length / 2));
      expect(stats.buildMs).toBeGreaterThanOrEqual(0);
    }
  });

  it('stats without --json prints readable lines; builtin ids work', () => {
    const run = bvhlab('stats', 'bunny');
    expect(run.code).toBe(0);
    expect(run.stdout).toMatch(/triangles\s+3674/);
    expect(run.stdout).toMatch(/sahCost\s+\d/);
  });

  it('trace --json: one entry per ray, null for misses, prim in file order and t as brute force finds them', () => {
    for (const file of ['scene.ply', 'scene.obj']) {
      for (const triangle of ['watertight', 'moller']) {
        const run = bvhlab('trace', path(file), '--rays', path('rays.json'), '--triangle', triangle, '--json');
        expect(run.code).toBe(0);
        const out = JSON.parse(run.stdout);
        expect(Object.keys(out).sort()).toEqual(['hits', 'stats']);
        expect(out.hits).toHaveLength(rays.length);
        let checked = 0;
        rays.forEach((ray, i) => {
          const ref = bruteForce(ray);
          const got = out.hits[i];
          if (ref.prim < 0) {
            expect(got).toBeNull();
            return;
          }
          // Skip near-ties, where float32 rounding may legitimately pick either triangle.
          if (ref.second - ref.t < 1e-4 * ref.t) return;
          expect(got).not.toBeNull();
          expect(Object.keys(got).sort()).toEqual(['prim', 't']);
          expect(got.prim).toBe(ref.prim);
          expect(Math.abs(got.t - ref.t)).toBeLessThanOrEqual(1e-4 * ref.t);
          checked++;
        });
        expect(checked).toBeGreaterThan(100);
        const hitCount = out.hits.filter((h: unknown) => h !== null).length;
        expect(out.stats.rays).toBe(rays.length);
        expect(out.stats.hits).toBe(hitCount);
        expect(out.stats.triangleTests).toBeGreaterThan(0);
        expect(out.stats.boxTests).toBeGreaterThan(0);
        expect(out.stats.ms).toBeGreaterThanOrEqual(0);
      }
    }
  });

  it('trace --any prints booleans that match brute force', () => {
    const run = bvhlab('trace', path('scene.ply'), '--rays', path('rays.json'), '--any', '--json');
    expect(run.code).toBe(0);
    const out = JSON.parse(run.stdout);
    expect(out.hits).toEqual(rays.map((ray) => bruteForce(ray).prim >= 0));
  });

  it('errors: one line on stderr, nothing on stdout, non-zero exit', () => {
    expectOneLineError(
      bvhlab('stats', path('scene.ply'), '--strategy', 'octree'),
      2,
      /--strategy must be one of median, sah-sweep, sah-binned, lbvh/,
    );
    expectOneLineError(bvhlab('stats', path('scene.ply'), '--colour'), 2, /unknown option --colour/);
    expectOneLineError(bvhlab('stats', path('scene.ply'), '--leaf', 'many'), 2, /--leaf must be an integer/);
    expectOneLineError(bvhlab('stats'), 2, /stats takes one MESH argument/);
    expectOneLineError(bvhlab('frobnicate'), 2, /unknown command "frobnicate"/);
    expectOneLineError(bvhlab('stats', path('missing.ply'), '--json'), 1, /missing\.ply: no such file/);
    expectOneLineError(bvhlab('stats', path('broken.ply')), 1, /broken\.ply line \d+: face 0 references vertex 999/);
    expectOneLineError(bvhlab('trace', path('scene.ply')), 2, /trace needs --rays/);
    expectOneLineError(
      bvhlab('trace', path('scene.ply'), '--rays', path('bad-rays.json')),
      1,
      /bad-rays\.json: ray 1 component 4 is not a finite/,
    );
    expectOneLineError(bvhlab('trace', path('scene.ply'), '--rays', path('scene.ply')), 1, /scene\.ply: invalid JSON/);
  });

  it('--core wasm: the WASM engine builds the same tree as the TS core (the mirror rules), reported the same', () => {
    const wasm = bvhlab('stats', path('scene.ply'), '--core', 'wasm', '--json');
    const ts = bvhlab('stats', path('scene.ply'), '--core', 'ts', '--json');
    expect(wasm.code, wasm.stderr).toBe(0);
    expect(ts.code, ts.stderr).toBe(0);
    const w = JSON.parse(wasm.stdout);
    const t = JSON.parse(ts.stdout);
    expect(w.triangles).toBe(triangles.length);
    for (const k of ['triangles', 'nodes', 'leaves', 'maxDepth', 'sahCost', 'strategy'])
      expect(w[k], k).toStrictEqual(t[k]);
  });

  it('bench --json: per strategy results, three-mesh-bvh baselines, ratios, and no disagreements', () => {
    const run = bvhlab('bench', path('scene.ply'), '--rays', '300', '--repeat', '1', '--cold', '1', '--json');
    expect(run.code).toBe(0);
    const out = JSON.parse(run.stdout);
    expect(out).toMatchObject({ core: 'ts', rays: 300, repeat: 1 });
    expect(out.meshes).toHaveLength(1);
    const m = out.meshes[0];
    expect(m.triangles).toBe(triangles.length);
    expect(m.ours.map((o: { builder: string }) => o.builder)).toEqual([
      'ours median',
      'ours sah-sweep',
      'ours sah-binned',
      'ours lbvh',
    ]);
    expect(m.threeMeshBvh.map((o: { builder: string }) => o.builder)).toEqual([
      'three-mesh-bvh SAH',
      'three-mesh-bvh CENTER',
    ]);
    for (const b of [...m.ours, ...m.threeMeshBvh]) {
      for (const key of ['buildMs', 'coldBuildMs', 'sahCost', 'cameraMrays', 'incoherentMrays'])
        expect(Number.isFinite(b[key])).toBe(true);
      // One cold build per builder: one fresh process each (--cold 1).
      expect(b.coldBuilds).toHaveLength(1);
      expect(b.sahCost).toBeGreaterThan(0);
      // Same rays, same triangles: the hit counts must match three-mesh-bvh's exactly.
      expect(b.cameraHits).toBe(m.threeMeshBvh[0].cameraHits);
      expect(b.incoherentHits).toBe(m.threeMeshBvh[0].incoherentHits);
      expect(b.disagreements).toEqual({ camera: 0, incoherent: 0 });
    }
    expect(m.threeMeshBvh[0].incoherentHits).toBeGreaterThan(0);
    expect(m.ratios).toHaveLength(8);
    for (const ratio of m.ratios) {
      for (const key of ['buildTime', 'coldBuildTime', 'cameraMrays', 'incoherentMrays'])
        expect(ratio[key]).toBeGreaterThan(0);
    }
    // The table (without --json) goes to stdout, progress to stderr.
    const table = bvhlab('bench', path('scene.obj'), '--rays', '100', '--repeat', '1', '--cold', '0');
    expect(table.code).toBe(0);
    expect(table.stdout).toMatch(/three-mesh-bvh SAH/);
    expect(table.stdout).toMatch(/ours \/ three-mesh-bvh/);
    expect(table.stderr).toMatch(/bench: loading/);
  });
});
