/**
 * In-process tests of the CLI's building blocks: the flag parser, RAYS.json checking, the benchmark
 * ray sets, the hit comparison, the three-mesh-bvh node buffer conversion used for its SAH cost, and the triangle
 * count known before a mesh is read.
 */
import { describe, expect, it } from 'vitest';
import { NODE_WORDS, isLeaf, primCount, firstPrim, rightChild } from '../../src/core/index';
import { parseArgs } from '../../src/cli/args';
import { countDisagreements } from '../../src/cli/bench';
import { CliError, UsageError } from '../../src/cli/errors';
import { cameraRays, incoherentRays, meshBounds, packRaysJson } from '../../src/cli/rays';
import { buildThreeBvh, meshGeometry, threeSahCost, toOurFormat } from '../../src/cli/three-bvh';
import { loadBuiltinMesh } from '../../src/mesh/node';
import { expectedTriangles } from '../../src/cli/stats';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { stlAscii, stlBinary, type Vec3 } from './mesh-fixtures';

describe('parseArgs', () => {
  const specs = {
    json: { type: 'boolean' as const },
    strategy: { type: 'string' as const, choices: ['a', 'b'] },
    leaf: { type: 'int' as const, min: 1, max: 8 },
  };
  it('reads flags in both spellings and keeps positionals', () => {
    expect(parseArgs(['m.ply', '--json', '--strategy', 'b', '--leaf=3'], specs)).toEqual({
      positionals: ['m.ply'],
      flags: { json: true, strategy: 'b', leaf: 3 },
    });
  });
  it('rejects unknown, repeated, missing and out-of-range values with a UsageError naming the flag', () => {
    const bad: [string[], RegExp][] = [
      [['--nope'], /unknown option --nope/],
      [['-x'], /unknown option -x/],
      [['--json', '--json'], /--json given twice/],
      [['--strategy'], /--strategy needs a value/],
      [['--strategy', 'c'], /--strategy must be one of a, b/],
      [['--leaf', '9'], /--leaf must be an integer from 1 to 8/],
      [['--leaf', '2.5'], /--leaf must be an integer/],
      [['--json=1'], /--json takes no value/],
    ];
    for (const [argv, message] of bad) {
      expect(() => parseArgs(argv, specs)).toThrow(UsageError);
      expect(() => parseArgs(argv, specs)).toThrow(message);
    }
  });
});

describe('RAYS.json', () => {
  it('packs valid rays and names the first bad one', () => {
    expect(Array.from(packRaysJson('r.json', [[1, 2, 3, 0, 0, -2]]))).toEqual([1, 2, 3, 0, 0, -2]);
    // Doubles stay doubles: an origin that is no f32 value, and finite components beyond the f32 range, are kept.
    const far = [150000.01, -250000.02, 1e39, 1e-50, 0, -1e300];
    const packed = packRaysJson('r.json', [far]);
    expect(packed).toBeInstanceOf(Float64Array);
    expect(Array.from(packed)).toEqual(far);
    expect(Math.fround(150000.01)).not.toBe(150000.01);
    const cases: [unknown, RegExp][] = [
      [{ rays: [] }, /expected a JSON array/],
      [
        [
          [0, 0, 0, 1, 0, 0],
          [0, 0, 0, 1, 0],
        ],
        /ray 1 must be an array of 6 numbers/,
      ],
      [[[0, 0, 0, 1, 0, null]], /ray 0 component 5 is not a finite/],
      [[[0, 0, 0, 1, 0, 1e999]], /ray 0 component 5 is not a finite number: null/],
      [
        [
          [0, 0, 0, 1, 0, 0],
          [0, 0, 0, 1, 'x', 0],
        ],
        /ray 1 component 4 is not a finite number: "x"/,
      ],
      [
        [
          [0, 0, 0, 1, 0, 0],
          [0, 0, 0, 1, 0, 0],
          [5, 5, 5, 0, 0, 0],
        ],
        /ray 2 has a zero direction/,
      ],
    ];
    for (const [doc, message] of cases) {
      expect(() => packRaysJson('r.json', doc)).toThrow(CliError);
      expect(() => packRaysJson('r.json', doc)).toThrow(message);
    }
  });
});

describe('benchmark rays', () => {
  const box = { min: [-1, 0, 2] as [number, number, number], max: [3, 1, 4] as [number, number, number] };
  const centre = [1, 0.5, 3];
  const diag = Math.hypot(4, 1, 2);

  it('camera rays share one eye outside the box, have unit directions, and the central ray aims at the centre', () => {
    const n = 101 * 101;
    const rays = cameraRays(box, n);
    const eye = Array.from(rays.subarray(0, 3));
    expect(Math.hypot(eye[0] - centre[0], eye[1] - centre[1], eye[2] - centre[2])).toBeGreaterThan(diag / 2);
    let otherEye = 0;
    let nonUnit = 0;
    for (let i = 0; i < n; i++) {
      if (rays[6 * i] !== eye[0] || rays[6 * i + 1] !== eye[1] || rays[6 * i + 2] !== eye[2]) otherEye++;
      if (Math.abs(Math.hypot(rays[6 * i + 3], rays[6 * i + 4], rays[6 * i + 5]) - 1) > 1e-6) nonUnit++;
    }
    expect({ otherEye, nonUnit }).toEqual({ otherEye: 0, nonUnit: 0 });
    const mid = (n - 1) / 2;
    const d = [centre[0] - eye[0], centre[1] - eye[1], centre[2] - eye[2]];
    const len = Math.hypot(d[0], d[1], d[2]);
    for (let a = 0; a < 3; a++) expect(rays[6 * mid + 3 + a]).toBeCloseTo(d[a] / len, 5);
  });

  it('incoherent rays start on the sphere of radius = diagonal and pass through the box; seeded', () => {
    const n = 2000;
    const rays = incoherentRays(box, n, 7);
    expect(incoherentRays(box, n, 7)).toEqual(rays);
    expect(incoherentRays(box, n, 8)).not.toEqual(rays);
    for (let i = 0; i < n; i++) {
      const o = Array.from(rays.subarray(6 * i, 6 * i + 3));
      const d = Array.from(rays.subarray(6 * i + 3, 6 * i + 6));
      expect(Math.hypot(o[0] - centre[0], o[1] - centre[1], o[2] - centre[2])).toBeCloseTo(diag, 4);
      expect(Math.hypot(d[0], d[1], d[2])).toBeCloseTo(1, 5);
      // Slab test: the ray enters the (slightly padded) box at some t > 0.
      let t0 = 0;
      let t1 = Infinity;
      for (let a = 0; a < 3; a++) {
        const lo = (box.min[a] - 1e-4 - o[a]) / d[a];
        const hi = (box.max[a] + 1e-4 - o[a]) / d[a];
        t0 = Math.max(t0, Math.min(lo, hi));
        t1 = Math.min(t1, Math.max(lo, hi));
      }
      expect(t0).toBeLessThanOrEqual(t1);
    }
  });

  it('countDisagreements: hit vs miss and t beyond 1e-4 relative count, equal and close t do not', () => {
    const a = new Float64Array([1, Infinity, 2, 10, 5, Infinity]);
    const b = new Float64Array([1, Infinity, Infinity, 10.0005, 5.01, 3]);
    expect(countDisagreements(a, b)).toBe(3);
  });
});

describe('three-mesh-bvh conversion', () => {
  it('its node buffer becomes a valid tree in our format, and our SAH formula applies to it', async () => {
    const mesh = await loadBuiltinMesh('bunny');
    const tris = mesh.indices!.length / 3;
    for (const strategy of ['SAH', 'CENTER'] as const) {
      const geometry = meshGeometry(mesh);
      const bvh = buildThreeBvh(geometry, strategy, 4);
      const ours = toOurFormat(bvh, tris);
      // Walk from the root: every triangle is reached exactly once and lies inside its leaf's box.
      const index = geometry.index!.array;
      const pos = geometry.attributes.position.array;
      const seen = new Uint8Array(tris);
      const stack = [0];
      let visited = 0;
      let outside = 0;
      while (stack.length) {
        const node = stack.pop()!;
        visited++;
        const o = node * NODE_WORDS;
        if (isLeaf(ours.u32, node)) {
          for (let k = firstPrim(ours.u32, node); k < firstPrim(ours.u32, node) + primCount(ours.u32, node); k++) {
            seen[k]++;
            for (let c = 0; c < 3; c++) {
              const v = index[3 * k + c];
              for (let a = 0; a < 3; a++) {
                if (!(pos[3 * v + a] >= ours.f32[o + a] && pos[3 * v + a] <= ours.f32[o + 3 + a])) outside++;
              }
            }
          }
        } else {
          const right = rightChild(ours.u32, node);
          expect(right).toBeGreaterThan(node + 1);
          expect(right).toBeLessThan(ours.nodeCount);
          stack.push(node + 1, right);
        }
      }
      expect(outside).toBe(0);
      expect(visited).toBe(ours.nodeCount);
      expect(Array.from(seen).every((s) => s === 1)).toBe(true);
      // The SAH cost from three-mesh-bvh's own traversal of its tree (its public traverse(): each node's bounds and,
      // for a leaf, its triangle count), not through our conversion: half areas, inner nodes at cost 1, leaves
      // at count, over the root's half area.
      let inner = 0;
      let leaf = 0;
      let root = -1;
      const half = (b: ArrayLike<number>) =>
        (b[3] - b[0]) * (b[4] - b[1]) + (b[4] - b[1]) * (b[5] - b[2]) + (b[5] - b[2]) * (b[3] - b[0]);
      bvh.traverse((_depth: number, isLeafNode: boolean, box: ArrayLike<number>, _offset: number, count: number) => {
        if (root < 0) root = half(box);
        if (isLeafNode) leaf += half(box) * count;
        else inner += half(box);
        return false;
      });
      // The sums run in another order (depth first vs node array): f64 rounding of about 4,000 positive terms
      // stays under n * 2^-53 = 5e-13 relative, hence 1e-12.
      const cost = threeSahCost(bvh, tris);
      expect(Math.abs(cost - (inner + leaf) / root)).toBeLessThanOrEqual(1e-12 * cost);
      const weighted = threeSahCost(bvh, tris, 2, 3);
      expect(Math.abs(weighted - (2 * inner + 3 * leaf) / root)).toBeLessThanOrEqual(1e-12 * weighted);
      // A sane tree over 3674 triangles with small leaves costs far less than brute force (= 3674).
      expect(cost).toBeGreaterThan(1);
      expect(cost).toBeLessThan(100);
    }
  });

  it('meshBounds covers only referenced vertices', () => {
    const m = {
      positions: new Float32Array([0, 0, 0, 1, 2, 3, 4, 5, 6, 100, 100, 100]),
      indices: new Uint32Array([0, 1, 2]),
    };
    expect(meshBounds(m)).toEqual({ min: [0, 0, 0], max: [4, 5, 6] });
  });
});

describe('expectedTriangles (the count the WASM warm-up grows memory for before the mesh is read)', () => {
  it('knows builtin ids and binary STL files (from their size); 0 for anything else', () => {
    const dir = mkdtempSync(join(tmpdir(), 'bvhlab-expect-'));
    try {
      const verts: Vec3[] = [
        [0, 0, 0],
        [1, 0, 0],
        [0, 1, 0],
        [0, 0, 1],
      ];
      const tris = [
        [0, 1, 2],
        [0, 1, 3],
        [0, 2, 3],
      ];
      writeFileSync(join(dir, 'b.stl'), stlBinary(verts, tris));
      writeFileSync(join(dir, 'a.stl'), stlAscii(verts, tris));
      writeFileSync(join(dir, 'm.obj'), 'v 0 0 0\n');
      expect(expectedTriangles('dragon-871k')).toBe(871_414);
      expect(expectedTriangles('bunny')).toBe(3674);
      expect(expectedTriangles(join(dir, 'b.stl'))).toBe(3);
      expect(expectedTriangles(join(dir, 'a.stl'))).toBe(0);
      expect(expectedTriangles(join(dir, 'm.obj'))).toBe(0);
      expect(expectedTriangles(join(dir, 'missing.stl'))).toBe(0);
    } finally {
      rmSync(dir, { recursive: true, force: true });
    }
  });
});
