/**
 * The CLI on scenes of instances (src/cli/instances.ts), run in-process through main(): `trace scene.json` answers
 * { t, prim, instance } per ray as brute force over the world-space triangles finds them (the f64 oracle of
 * instance-helpers.ts, on meshes parsed independently of the CLI), with both cores; `stats scene.json` reports the
 * TLAS and each BLAS; bad scene files get one-line errors naming the file and the instance.
 */
import { mkdirSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Mesh, Ray } from '../../src/core/index';
import { createInstanceScene, type InstanceScene } from '../../src/core/instances';
import { mulberry32 } from '../../src/core/random';
import { main } from '../../src/cli/main';
import { aimedRay, blasOf, makeTransform, oracleClosest, shapedSoup } from './instance-helpers';
import { plyAscii, type Vec3 } from './mesh-fixtures';

let dir = '';
const path = (name: string): string => join(dir, name);

async function run(...args: string[]): Promise<{ code: number; out: string; err: string }> {
  const out: string[] = [];
  const err: string[] = [];
  const code = await main(args, { out: (t) => out.push(t), err: (t) => err.push(t) });
  return { code, out: out.join('\n'), err: err.join('\n') };
}

function plyOf(mesh: Mesh): Uint8Array {
  const v: Vec3[] = [];
  for (let i = 0; i < mesh.positions.length; i += 3)
    v.push([mesh.positions[i], mesh.positions[i + 1], mesh.positions[i + 2]]);
  const f: number[][] = [];
  for (let t = 0; t < v.length / 3; t++) f.push([3 * t, 3 * t + 1, 3 * t + 2]);
  return plyAscii(v, f);
}

const rock = shapedSoup(14, 11);
const shard = shapedSoup(9, 12);
const transforms = [
  makeTransform([1, 0.2, 0.3, -0.1], [1, 1, 1], [0, 0, 0]),
  makeTransform([0.3, 1, 0, 0.4], [2, 0.5, 1.5], [6, 1, -2]),
  makeTransform([0.7, 0.1, -1, 0], [-1.2, 0.8, 1], [-5, 3, 1]), // mirrored, non-uniform
  makeTransform([0.1, 0.1, 0.9, 0.2], [0.7, -0.7, -0.7], [1, -6, 4]), // mirrored twice over
];
const meshOf = ['meshes/rock.ply', 'shard.ply', 'meshes/rock.ply', 'shard.ply'];
let oracleScene: InstanceScene;
const rays: number[][] = [];

beforeAll(() => {
  dir = mkdtempSync(join(tmpdir(), 'bvhlab-inst-'));
  mkdirSync(path('meshes'));
  writeFileSync(path('meshes/rock.ply'), plyOf(rock));
  writeFileSync(path('shard.ply'), plyOf(shard));
  const doc = { instances: meshOf.map((mesh, i) => ({ mesh, transform: transforms[i] })) };
  writeFileSync(path('scene.json'), JSON.stringify(doc));
  // The oracle's scene: the same meshes (the PLY text holds the f32 values exactly) and transforms.
  oracleScene = createInstanceScene([blasOf(rock), blasOf(shard)], [0, 1, 0, 1], transforms.flat());
  // Rays aimed at triangles of every instance, plus misses (f32-exact components; the CLI reads rays as doubles).
  for (let s = 1; rays.length < 40; s++) {
    const r = aimedRay(oracleScene, s * 31);
    const f = [r.ox, r.oy, r.oz, r.dx, r.dy, r.dz].map(Math.fround);
    rays.push(f);
  }
  const g = mulberry32(5);
  for (let i = 0; i < 10; i++) rays.push([40 + g(), 40, 40, 1, g(), g()].map(Math.fround));
  writeFileSync(path('rays.json'), JSON.stringify(rays));
  const bad = (name: string, d: unknown): void => writeFileSync(path(name), JSON.stringify(d));
  bad('singular.json', {
    instances: [doc.instances[0], { mesh: 'shard.ply', transform: [1, 0, 0, 0, 2, 0, 0, 0, 0, 0, 1, 0] }],
  });
  writeFileSync(
    path('infinite.json'),
    `{"instances":[{"mesh":"shard.ply","transform":[1,0,0,0,0,1,0,0,0,0,1,1e999]}]}`,
  );
  bad('short.json', { instances: [doc.instances[0], doc.instances[1], { mesh: 'shard.ply', transform: [1, 0, 0] }] });
  bad('missing.json', { instances: [doc.instances[0], { mesh: 'nope.ply', transform: transforms[0] }] });
  bad('shape.json', { meshes: [] });
  writeFileSync(path('broken.json'), '{"instances": [');
});
afterAll(() => rmSync(dir, { recursive: true, force: true }));

describe('bvhlab on scenes of instances', { timeout: 120_000 }, () => {
  for (const core of ['ts', 'wasm']) {
    it(`trace --core ${core}: { t, prim, instance } per ray as brute force over the world triangles`, async () => {
      const r = await run('trace', path('scene.json'), '--rays', path('rays.json'), '--json', '--core', core);
      expect(r.err).toBe('');
      expect(r.code).toBe(0);
      const doc = JSON.parse(r.out) as {
        hits: ({ t: number; prim: number; instance: number } | null)[];
        stats: Record<string, number>;
      };
      expect(doc.hits).toHaveLength(rays.length);
      let compared = 0;
      const seen = new Set<number>();
      doc.hits.forEach((h, i) => {
        const ray: Ray = {
          ox: rays[i][0],
          oy: rays[i][1],
          oz: rays[i][2],
          dx: rays[i][3],
          dy: rays[i][4],
          dz: rays[i][5],
          tMin: 0,
          tMax: Infinity,
        };
        const want = oracleClosest(oracleScene, ray);
        if (want.ambiguous) return;
        compared++;
        if (want.instance < 0) expect(h).toBeNull();
        else {
          expect(h).not.toBeNull();
          expect([h?.instance, h?.prim]).toEqual([want.instance, want.prim]);
          expect(Math.abs((h?.t ?? 0) - want.t)).toBeLessThanOrEqual(1e-9 * Math.max(1, want.t));
          seen.add(want.instance);
        }
      });
      expect(compared).toBeGreaterThan(45);
      expect(seen.size).toBe(4);
      expect(doc.stats.rays).toBe(rays.length);
      expect(doc.stats.instanceTests).toBeGreaterThan(0);
      const any = await run(
        'trace',
        path('scene.json'),
        '--rays',
        path('rays.json'),
        '--json',
        '--any',
        '--core',
        core,
      );
      const anyDoc = JSON.parse(any.out) as { hits: boolean[] };
      expect(anyDoc.hits).toEqual(doc.hits.map((h) => h !== null));
    });
  }

  it('stats --json reports the TLAS and each BLAS (one per distinct mesh), for both cores alike', async () => {
    const docs = [];
    for (const core of ['ts', 'wasm']) {
      const r = await run('stats', path('scene.json'), '--json', '--core', core, '--leaf', '2');
      expect(r.code).toBe(0);
      docs.push(JSON.parse(r.out));
    }
    const [ts, wasm] = docs;
    expect(ts.instances).toBe(4);
    expect(ts.triangles).toBe(2 * 14 + 2 * 9);
    expect(ts.tlas.instances).toBe(4);
    expect(ts.tlas.nodes).toBe(7); // one instance per TLAS leaf: 2n - 1 nodes
    expect(
      ts.blases.map((b: { mesh: string; instances: number; triangles: number }) => [b.mesh, b.instances, b.triangles]),
    ).toEqual([
      ['meshes/rock.ply', 2, 14],
      ['shard.ply', 2, 9],
    ]);
    for (const k of ['nodes', 'leaves', 'maxDepth', 'sahCost', 'bytes']) {
      expect(wasm.tlas[k]).toBe(ts.tlas[k]);
      expect(wasm.blases[0][k]).toBe(ts.blases[0][k]);
    }
    const text = await run('stats', path('scene.json'));
    expect(text.out).toMatch(/TLAS +sah-binned, 7 nodes/);
    expect(text.out).toMatch(/BLAS 1 +shard\.ply: 2 instances, 9 triangles/);
  });

  it('bad scene files: one-line errors naming the file and the instance', async () => {
    const cases: [string, RegExp][] = [
      ['singular.json', /singular\.json: instance 1: transform is singular/],
      ['infinite.json', /infinite\.json: instance 0: transform entry m23 is infinite/],
      ['short.json', /short\.json: instance 2: "transform" must be 12 numbers .*got 3 entries/],
      ['missing.json', /missing\.json: instance 1: .*nope\.ply: no such file/],
      ['shape.json', /shape\.json: expected \{ "instances"/],
      ['broken.json', /broken\.json: invalid JSON/],
      ['absent.json', /absent\.json: no such file/],
    ];
    for (const [file, message] of cases) {
      const r = await run('stats', path(file), '--json');
      expect(r.code).toBe(1);
      expect(r.out).toBe('');
      expect(r.err.split('\n')).toHaveLength(1);
      expect(r.err).toMatch(message);
    }
    const t = await run('trace', path('singular.json'), '--rays', path('rays.json'));
    expect(t.code).toBe(1);
    expect(t.err).toMatch(/instance 1: transform is singular/);
  });
});
