/**
 * The proximity commands of the `bvhlab` CLI (collide, nearest, cull, range), run as subprocesses on small PLY meshes:
 * --json output shapes, answers equal to the core's brute-force references computed here on the same f32 vertices
 * (in file order), and one-line errors that name the file and the bad entry.
 */
import { spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import {
  bruteForceCollide,
  bruteForceCull,
  bruteForceNearest,
  bruteForceWithin,
  type Mesh,
  type NearestHit,
} from '../../src/core/index';
import { mulberry32 } from '../../src/core/random';
import { type Vec3, plyAscii } from './mesh-fixtures';

const ROOT = join(import.meta.dirname, '..', '..');
const BIN = join(ROOT, 'bin', 'bvhlab.mjs');

function bvhlab(...args: string[]): { code: number | null; stdout: string; stderr: string } {
  const r = spawnSync(process.execPath, [BIN, ...args], { cwd: ROOT, encoding: 'utf8', timeout: 120_000 });
  return { code: r.status, stdout: r.stdout, stderr: r.stderr };
}

/** Scattered triangles on a half-integer grid (many touching and coplanar pairs), as PLY and as a core Mesh. */
function scene(seed: number, n: number): { vertices: Vec3[]; faces: number[][]; mesh: Mesh } {
  const r = mulberry32(seed);
  const vertices: Vec3[] = [];
  const faces: number[][] = [];
  for (let i = 0; i < n; i++) {
    const c = [Math.floor(r() * 8) - 4, Math.floor(r() * 8) - 4, Math.floor(r() * 8) - 4];
    for (let k = 0; k < 3; k++) vertices.push([c[0] + Math.floor(r() * 6) / 2, c[1] + Math.floor(r() * 6) / 2, c[2]]);
    faces.push([3 * i, 3 * i + 1, 3 * i + 2]);
  }
  const mesh: Mesh = { positions: new Float32Array(vertices.flat()), indices: new Uint32Array(faces.flat()) };
  return { vertices, faces, mesh };
}

const A = scene(7, 60);
const B = scene(8, 50);
const T = [
  [0, -1, 0, 0.5],
  [1, 0, 0, 0],
  [0, 0, 1, 0.25],
];
const POINTS = [
  [0, 0, 0],
  [0.5, 0.5, 2],
  [100, -3, 7],
  [1.25, -2, 0.5],
];
const PLANES = [
  [1, 0, 0, 2],
  [-1, 0, 0, 2],
  [0, 1, 0, 3],
  [0, -1, 0, 1],
  [0, 0, 1, 1],
  [0.5, 0.25, -1, 2],
];

let dir = '';
const path = (name: string): string => join(dir, name);

beforeAll(() => {
  dir = mkdtempSync(join(tmpdir(), 'bvhlab-prox-'));
  writeFileSync(path('a.ply'), plyAscii(A.vertices, A.faces));
  writeFileSync(path('b.ply'), plyAscii(B.vertices, B.faces));
  writeFileSync(path('t.json'), JSON.stringify(T));
  writeFileSync(path('p.json'), JSON.stringify(POINTS));
  writeFileSync(path('f.json'), JSON.stringify(PLANES));
  writeFileSync(
    path('bad-t.json'),
    JSON.stringify([
      [1, 0, 0, 0],
      [0, 1, 0, 0],
      [0, 0, 1],
    ]),
  );
  writeFileSync(
    path('bad-p.json'),
    JSON.stringify([
      [0, 0, 0],
      [1, null, 2],
    ]),
  );
  writeFileSync(path('bad-f.json'), JSON.stringify([...PLANES.slice(0, 5), [0, 0, 'up', 1]]));
});
afterAll(() => rmSync(dir, { recursive: true, force: true }));

const pairsOf = (flat: Uint32Array): number[][] => {
  const out: number[][] = [];
  for (let k = 0; k < flat.length; k += 2) out.push([flat[k], flat[k + 1]]);
  return out;
};

describe('bvhlab collide / nearest / cull', { timeout: 240_000 }, () => {
  it('collide --json: every intersecting pair, A first, sorted, equal to the all-pairs test', () => {
    const plain = bvhlab('collide', path('a.ply'), path('b.ply'), '--json', '--leaf', '2');
    expect(plain.code).toBe(0);
    const got = JSON.parse(plain.stdout);
    const want = pairsOf(bruteForceCollide(A.mesh, B.mesh, null));
    expect(want.length).toBeGreaterThan(3);
    expect(got.pairs).toEqual(want);
    expect(got.stats.bruteForcePairTests).toBe(60 * 50);
    const moved = JSON.parse(
      bvhlab('collide', path('a.ply'), path('b.ply'), '--transform', path('t.json'), '--json').stdout,
    );
    const wantMoved = pairsOf(bruteForceCollide(A.mesh, B.mesh, T.flat()));
    expect(wantMoved).not.toEqual(want);
    expect(moved.pairs).toEqual(wantMoved);
  });

  it('nearest --json: distance, triangle and point of each query equal brute force', () => {
    const run = bvhlab('nearest', path('a.ply'), '--points', path('p.json'), '--json');
    expect(run.code).toBe(0);
    const got = JSON.parse(run.stdout);
    const h: NearestHit = { prim: -1, distance: 0, x: 0, y: 0, z: 0 };
    expect(got.results).toEqual(
      POINTS.map(([x, y, z]) => {
        bruteForceNearest(A.mesh, x, y, z, h);
        return { distance: h.distance, prim: h.prim, point: [h.x, h.y, h.z] };
      }),
    );
  });

  it('cull --json: the per-triangle reference set, sorted, and a strict subset here', () => {
    const run = bvhlab('cull', path('a.ply'), '--frustum', path('f.json'), '--json');
    expect(run.code).toBe(0);
    const got = JSON.parse(run.stdout);
    const want = Array.from(bruteForceCull(A.mesh, PLANES.flat()));
    expect(got.visible).toEqual(want);
    expect(want.length).toBeGreaterThan(0);
    expect(want.length).toBeLessThan(60);
  });

  it('range --json: every triangle within the radius of each point, equal to the per-triangle reference', () => {
    // Radius 0 keeps only triangles through the point; the sets are closed (a triangle at exactly r is in).
    for (const r of ['0', '1', '2.5']) {
      const run = bvhlab('range', path('a.ply'), '--points', path('p.json'), '--radius', r, '--json');
      expect(run.code).toBe(0);
      const got = JSON.parse(run.stdout);
      const want = POINTS.map(([x, y, z]) => ({ triangles: Array.from(bruteForceWithin(A.mesh, x, y, z, Number(r))) }));
      expect(got.results).toEqual(want);
      if (r === '2.5') expect(want.some((w) => w.triangles.length > 0)).toBe(true);
      expect(got.stats.triangleTests).toBeLessThan(POINTS.length * 60);
    }
    expect(bvhlab('range', path('a.ply'), '--points', path('p.json')).code).toBe(2);
    const bad = bvhlab('range', path('a.ply'), '--points', path('p.json'), '--radius', 'far');
    expect(bad.code).toBe(2);
    expect(bad.stderr).toMatch(/--radius "far" is not a finite number >= 0/);
  });

  it('--core wasm gives the same pairs, nearest answers and range sets as the TS core (and brute force)', () => {
    const ts = JSON.parse(
      bvhlab('collide', path('a.ply'), path('b.ply'), '--transform', path('t.json'), '--json').stdout,
    );
    const w = JSON.parse(
      bvhlab('collide', path('a.ply'), path('b.ply'), '--transform', path('t.json'), '--json', '--core', 'wasm').stdout,
    );
    expect(w.pairs).toEqual(ts.pairs);
    expect(w.stats.boxPairTests).toBe(ts.stats.boxPairTests);
    const nt = JSON.parse(bvhlab('nearest', path('a.ply'), '--points', path('p.json'), '--json').stdout);
    const nw = JSON.parse(
      bvhlab('nearest', path('a.ply'), '--points', path('p.json'), '--json', '--core', 'wasm').stdout,
    );
    expect(nw.results).toEqual(nt.results);
    const rw = JSON.parse(
      bvhlab('range', path('a.ply'), '--points', path('p.json'), '--radius', '2.5', '--json', '--core', 'wasm').stdout,
    );
    expect(rw.results).toEqual(
      POINTS.map(([x, y, z]) => ({ triangles: Array.from(bruteForceWithin(A.mesh, x, y, z, 2.5)) })),
    );
  });

  it('bad inputs: one line naming the file and the entry, exit 1; missing flags exit 2', () => {
    const t = bvhlab('collide', path('a.ply'), path('b.ply'), '--transform', path('bad-t.json'));
    expect(t.code).toBe(1);
    expect(t.stderr.trim()).toMatch(/bad-t\.json: row 2 must be an array of 4 numbers/);
    const p = bvhlab('nearest', path('a.ply'), '--points', path('bad-p.json'));
    expect(p.code).toBe(1);
    expect(p.stderr.trim()).toMatch(/bad-p\.json: point 1 y is not a finite number: null/);
    const f = bvhlab('cull', path('a.ply'), '--frustum', path('bad-f.json'));
    expect(f.code).toBe(1);
    expect(f.stderr.trim()).toMatch(/bad-f\.json: plane 5 c is not a finite number: "up"/);
    expect(bvhlab('cull', path('a.ply')).code).toBe(2);
    expect(bvhlab('collide', path('a.ply')).code).toBe(2);
    const missing = bvhlab('nearest', path('a.ply'), '--points', path('nope.json'));
    expect(missing.stderr.trim()).toMatch(/nope\.json: no such file/);
  });
});
