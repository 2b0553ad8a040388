/**
 * `bvhlab trace` far from the origin (issue #15), run as a subprocess: a tessellated cube of side 2 placed 1.5e5
 * from the origin, a RAYS.json whose origins are 1.5e5 + 0.01 (doubles that are no f32 value), aimed at every
 * vertex and edge midpoint from inside, where the target sits at t = 1. `trace --json` must print, for both cores
 * and every builder, the triangle's t as a double within the far-origin bound of docs/numerics.md, judged by the
 * float64 reference (src/core/testing/reference.ts, independent of the cores). With f32 ray origins t was off by
 * about 1e-3.
 */
import { spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import {
  classifyTriangle,
  crossesAtTarget,
  edgeAndVertexRays,
  F64_TOLERANCE,
  HIT,
  BORDER,
  tessellatedCube,
  transformMesh,
} from '../../src/core/testing';
import { plyAscii, type Vec3 } from './mesh-fixtures';

const ROOT = join(import.meta.dirname, '..', '..');
const BIN = join(ROOT, 'bin', 'bvhlab.mjs');

const CENTRE: [number, number, number] = [150000, -250000, 100000];
// Side 2 (half side 1), grid steps of 0.5: exact in f32 at 1.5e5 and 2.5e5 (spacings 1/64 and 1/32).
const mesh = transformMesh(tessellatedCube(4), 1, ...CENTRE);
const ORIGIN: [number, number, number] = [150000.01, -250000.02, 100000.03];
const rays = edgeAndVertexRays(mesh, ORIGIN, [0.5]).filter((r) => crossesAtTarget(mesh, r));

let dir = '';
const path = (name: string) => join(dir, name);

beforeAll(() => {
  dir = mkdtempSync(join(tmpdir(), 'bvhlab-far-'));
  const p = mesh.positions;
  const vertices: Vec3[] = [];
  for (let i = 0; i < p.length; i += 3) vertices.push([p[i], p[i + 1], p[i + 2]]);
  const ix = mesh.indices as Uint32Array;
  const faces: number[][] = [];
  for (let f = 0; f < ix.length; f += 3) faces.push([ix[f], ix[f + 1], ix[f + 2]]);
  writeFileSync(path('cube.ply'), plyAscii(vertices, faces));
  writeFileSync(path('rays.json'), JSON.stringify(rays.map((r) => [r.ox, r.oy, r.oz, r.dx, r.dy, r.dz])));
});
afterAll(() => rmSync(dir, { recursive: true, force: true }));

describe('bvhlab trace far from the origin', { timeout: 240_000 }, () => {
  it('the scene: origins are no f32 value, the cube is exact in f32, most targets are crossings', () => {
    for (const x of ORIGIN) expect(Math.fround(x)).not.toBe(x);
    expect(rays.length).toBeGreaterThan(90);
  });

  for (const core of ['ts', 'wasm']) {
    it(`trace --json --core ${core}: t of every builder within the f64 bound of the reference`, () => {
      for (const strategy of ['median', 'sah-sweep', 'sah-binned', 'lbvh']) {
        const run = spawnSync(
          process.execPath,
          [
            BIN,
            'trace',
            path('cube.ply'),
            '--rays',
            path('rays.json'),
            '--json',
            '--core',
            core,
            '--strategy',
            strategy,
          ],
          { cwd: ROOT, encoding: 'utf8', timeout: 120_000 },
        );
        expect(run.status, run.stderr).toBe(0);
        const out = JSON.parse(run.stdout) as { hits: ({ t: number; prim: number } | null)[] };
        expect(out.hits).toHaveLength(rays.length);
        const wrong: string[] = [];
        let worst = 0;
        rays.forEach((r, i) => {
          const h = out.hits[i];
          if (h === null) return void wrong.push(`ray ${i} missed`);
          const v = classifyTriangle(mesh, h.prim, r, F64_TOLERANCE);
          if (v.status !== HIT && v.status !== BORDER) wrong.push(`ray ${i}: triangle ${h.prim} is not hit`);
          // The target is on the triangle: t = 1 up to the rounding of d = target - origin, which tErr covers.
          if (!(Math.abs(h.t - v.t) <= v.tErr && Math.abs(h.t - 1) <= v.tErr)) {
            wrong.push(`ray ${i}: t ${h.t}, reference ${v.t}, bound ${v.tErr}`);
          }
          worst = Math.max(worst, Math.abs(h.t - 1));
        });
        expect(wrong.slice(0, 5), `${strategy}: ${wrong.length} of ${rays.length}`).toEqual([]);
        // Far below what f32 origins gave (about 1e-3) and below f32 resolution of t itself.
        expect(worst, strategy).toBeLessThan(1e-10);
      }
    });
  }
});
