/**
 * Seeded fuzzing of src/mesh: thousands of truncated and mutated files of every format must either
 * parse to a valid mesh or reject with a MeshFileError (never another exception, never a hang).
 */
import { mulberry32 } from '../../src/core/random';
import { gzipSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';
import { validateMesh } from '../../src/core/validate';
import { MeshFileError, parseMeshFile } from '../../src/mesh/index';
import {
  type Vec3,
  gltfTwoInstances,
  objText,
  plyAscii,
  plyBinary,
  stlAscii,
  stlBinary,
  triangulate,
} from './mesh-fixtures';

/** mulberry32 */
const rng = mulberry32;

/** A small wavy grid: (n+1)^2 vertices, n^2 quads. */
function grid(n: number): { vertices: Vec3[]; quads: number[][] } {
  const vertices: Vec3[] = [];
  for (let j = 0; j <= n; j++) for (let i = 0; i <= n; i++) vertices.push([i, j, Math.sin(i + 2 * j) / 3]);
  const quads: number[][] = [];
  for (let j = 0; j < n; j++) {
    for (let i = 0; i < n; i++) {
      const a = j * (n + 1) + i;
      quads.push([a, a + 1, a + n + 2, a + n + 1]);
    }
  }
  return { vertices, quads };
}

const { vertices, quads } = grid(4);
const triangles = triangulate(quads);
const BASES: [string, Uint8Array][] = [
  ['grid.ply', plyAscii(vertices, quads)],
  ['grid-le.ply', plyBinary(vertices, quads, true)],
  ['grid-be.ply', plyBinary(vertices, quads, false, 'double')],
  ['grid.obj', objText(vertices, quads, { objects: [6, 10] })],
  ['grid-ascii.stl', stlAscii(vertices, triangles)],
  ['grid-bin.stl', stlBinary(vertices, triangles)],
  ['grid.glb', gltfTwoInstances(vertices, triangles, [0, 0, 5], true)],
  ['grid.gltf', gltfTwoInstances(vertices, triangles, [0, 0, 5], false)],
  ['grid.ply.gz', gzipSync(plyAscii(vertices, quads))],
];
const TOKENS = [
  '-1',
  '0',
  '4294967295',
  '2147483648',
  'nan',
  'inf',
  '-inf',
  '1e39',
  '1e309',
  '3.5',
  'x',
  '',
  '\n',
  '255',
  '99999999',
  'end_header',
  'endsolid',
  'facet',
  'f',
  'v',
  '{',
  '"',
  '\0',
];

function mutate(base: Uint8Array, r: () => number): Uint8Array {
  const pick = (n: number) => Math.floor(r() * n);
  const bytes = base.slice();
  switch (pick(7)) {
    case 0: // truncate
      return bytes.subarray(0, pick(bytes.length));
    case 1: {
      // flip a few bytes
      const k = 1 + pick(8);
      for (let i = 0; i < k; i++) bytes[pick(bytes.length)] = pick(256);
      return bytes;
    }
    case 2: {
      // delete a range
      const a = pick(bytes.length);
      const b = Math.min(bytes.length, a + 1 + pick(64));
      return new Uint8Array([...bytes.subarray(0, a), ...bytes.subarray(b)]);
    }
    case 3: {
      // duplicate a range
      const a = pick(bytes.length);
      const b = Math.min(bytes.length, a + 1 + pick(128));
      return new Uint8Array([...bytes.subarray(0, b), ...bytes.subarray(a, b), ...bytes.subarray(b)]);
    }
    case 4: {
      // replace a whitespace-separated token with an interesting one
      const text = new TextDecoder('latin1').decode(bytes);
      const re = /[^\s]+/g;
      const tokens: [number, number][] = [];
      for (let m = re.exec(text); m && tokens.length < 5000; m = re.exec(text))
        tokens.push([m.index, m.index + m[0].length]);
      if (tokens.length === 0) return bytes;
      const [a, b] = tokens[pick(tokens.length)];
      const t = new TextEncoder().encode(TOKENS[pick(TOKENS.length)]);
      return new Uint8Array([...bytes.subarray(0, a), ...t, ...bytes.subarray(b)]);
    }
    case 5: {
      // overwrite a 32-bit little-endian word (binary counts, lengths, indices)
      if (bytes.length < 4) return bytes;
      const at = pick(bytes.length - 3);
      const values = [
        0,
        1,
        0xffffffff,
        0x7fffffff,
        pick(1 << 30),
        bytes.length,
        0x7fc00000 /* NaN */,
        0x7f800000 /* inf */,
      ];
      new DataView(bytes.buffer).setUint32(at, values[pick(values.length)] >>> 0, true);
      return bytes;
    }
    default: {
      // random bytes appended or the whole file replaced by noise
      const noise = new Uint8Array(1 + pick(200)).map(() => pick(256));
      return r() < 0.5 ? new Uint8Array([...bytes, ...noise]) : noise;
    }
  }
}

/** 400 per format in CI; set FUZZ_CASES for a longer local run. */
const CASES_PER_FORMAT = Number(process.env.FUZZ_CASES ?? 400);
const CASE_TIME_CAP_MS = 5000;

describe('mesh parsing fuzz', () => {
  for (const [name, base] of BASES) {
    it(`${name}: ${CASES_PER_FORMAT} mutated files give a valid mesh or a MeshFileError`, async () => {
      const r = rng(0x5eed + name.length * 7919 + base.length);
      let parsed = 0;
      let rejected = 0;
      let slowest = 0;
      for (let c = 0; c < CASES_PER_FORMAT; c++) {
        const bytes = mutate(base, r);
        const t0 = performance.now();
        try {
          const mesh = await parseMeshFile(name, bytes);
          expect(() => validateMesh(mesh)).not.toThrow();
          const tris = mesh.indices ? mesh.indices.length / 3 : mesh.positions.length / 9;
          expect(tris).toBeGreaterThan(0);
          parsed++;
        } catch (e) {
          if (!(e instanceof MeshFileError)) {
            throw new Error(`case ${c} of ${name} threw ${String(e)} (${(e as Error)?.stack?.split('\n')[1]?.trim()})`);
          }
          expect(e.message.startsWith(name)).toBe(true);
          rejected++;
        }
        slowest = Math.max(slowest, performance.now() - t0);
      }
      expect(parsed + rejected).toBe(CASES_PER_FORMAT);
      // Both outcomes occur: the mutations are neither all harmless nor all fatal.
      expect(rejected).toBeGreaterThan(CASES_PER_FORMAT / 10);
      expect(slowest).toBeLessThan(CASE_TIME_CAP_MS);
    });
  }
});
