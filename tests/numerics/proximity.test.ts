/**
 * Hard cases of the proximity queries (collision, culling, nearest point), each with its answer worked out by hand:
 * touching at a vertex, sharing an edge, coplanar overlap, a degenerate triangle, near-parallel triangles one ulp
 * apart, and the same configurations at huge and tiny scales and far from the origin. Scaling by a power of two is
 * exact in binary floating point, so a scaled case must give exactly the unscaled answer (pairs, triangle, distance
 * times the scale): a tolerance anywhere in the arithmetic would break that.
 */
import { describe, expect, it } from 'vitest';
import {
  buildBVH,
  collide,
  frustumCull,
  nearestPoint,
  trianglesIntersect,
  trianglesWithin,
  type Mesh,
  type NearestHit,
} from '../../src/core/index';
import { trianglesIntersectSAT } from '../oracles/exact-geometry';

const ULP1 = 2 ** -52;
const SCALES = [1, 2 ** 100, 2 ** -100, 2 ** 60, 2 ** -60];

const scaleTri = (t: number[], s: number, off = 0): number[] => t.map((x) => x * s + off);

/** [name, T1, T2, expected] */
const TRI_CASES: [string, number[], number[], boolean][] = [
  ['touching at a vertex (vertex on vertex)', [0, 0, 0, 1, 0, 0, 0, 1, 0], [0, 0, 0, -1, 0, 0, 0, 0, 1], true],
  ['touching at a vertex (vertex on the other face)', [0, 0, 0, 4, 0, 0, 0, 4, 0], [1, 1, 0, 1, 1, 3, 2, 1, 3], true],
  ['vertex one ulp above the other face', [0, 0, 0, 4, 0, 0, 0, 4, 0], [1, 1, ULP1, 1, 1, 3, 2, 1, 3], false],
  ['sharing an edge (hinge)', [0, 0, 0, 1, 0, 0, 0, 1, 0], [0, 0, 0, 1, 0, 0, 0, 0, 1], true],
  ['sharing an edge, coplanar (neighbours in a mesh)', [0, 0, 0, 1, 0, 0, 0, 1, 0], [1, 0, 0, 0, 1, 0, 1, 1, 0], true],
  ['coplanar overlapping', [0, 0, 0, 4, 0, 0, 0, 4, 0], [1, 1, 0, 5, 1, 0, 1, 5, 0], true],
  ['coplanar, one inside the other', [0, 0, 0, 8, 0, 0, 0, 8, 0], [1, 1, 0, 2, 1, 0, 1, 2, 0], true],
  ['coplanar, disjoint by a sliver', [0, 0, 0, 1, 0, 0, 0, 1, 0], [0.5 + ULP1, 0.5 + ULP1, 0, 2, 1, 0, 1, 2, 0], false],
  ['coplanar, touching edge to edge', [0, 0, 0, 1, 0, 0, 0, 1, 0], [0.5, 0.5, 0, 2, 1, 0, 1, 2, 0], true],
  ['degenerate (point) on the face', [0, 0, 0, 4, 0, 0, 0, 4, 0], [1, 1, 0, 1, 1, 0, 1, 1, 0], true],
  ['degenerate (point) just off the face', [0, 0, 0, 4, 0, 0, 0, 4, 0], [1, 1, ULP1, 1, 1, ULP1, 1, 1, ULP1], false],
  ['degenerate (segment) piercing the face', [0, 0, 0, 4, 0, 0, 0, 4, 0], [1, 1, -1, 1, 1, 1, 1, 1, 0], true],
  [
    'degenerate (segment, repeated vertex) in the plane, crossing an edge',
    [0, 0, 0, 4, 0, 0, 0, 4, 0],
    [-1, 1, 0, 1, 1, 0, -1, 1, 0],
    true,
  ],
  ['both degenerate: crossing segments', [-1, 0, 0, 1, 0, 0, 0, 0, 0], [0, -1, 0, 0, 1, 0, 0, 1, 0], true],
  [
    'both degenerate: skew segments one ulp apart',
    [-1, 0, 0, 1, 0, 0, 0, 0, 0],
    [0, -1, ULP1, 0, 1, ULP1, 0, 1, ULP1],
    false,
  ],
  [
    'both degenerate: collinear segments touching at an end',
    [0, 0, 0, 1, 1, 1, 2, 2, 2],
    [2, 2, 2, 3, 3, 3, 4, 4, 4],
    true,
  ],
  ['both degenerate: collinear segments with a gap', [0, 0, 0, 1, 1, 1, 2, 2, 2], [3, 3, 3, 4, 4, 4, 5, 5, 5], false],
  [
    'near-parallel, separated by 2^-40 at the closest end',
    [0, 0, 0, 1, 0, 0, 0, 1, 0],
    [0, 0, 2 ** -40, 1, 0, 2 ** -30, 0, 1, 2 ** -30],
    false,
  ],
  [
    'near-parallel, crossing by 2^-40',
    [0, 0, 0, 1, 0, 0, 0, 1, 0],
    [0, 0, -(2 ** -40), 1, 0, 2 ** -30, 0, 1, 2 ** -30],
    true,
  ],
  [
    'crossing through each other (general position)',
    [0, 0, 0, 2, 0, 0, 0, 2, 0],
    [0.5, 0.5, -1, 0.5, 0.5, 1, 1.5, 0.5, 0],
    true,
  ],
];

describe('triangle-triangle hard cases (hand answers; the SAT oracle agrees; symmetric; every scale)', () => {
  for (const [name, a, b, want] of TRI_CASES) {
    it(name, () => {
      expect(trianglesIntersectSAT(a, b)).toBe(want);
      for (const s of SCALES) {
        const sa = scaleTri(a, s);
        const sb = scaleTri(b, s);
        expect(trianglesIntersect(sa, 0, sb, 0)).toBe(want);
        expect(trianglesIntersect(sb, 0, sa, 0)).toBe(want);
      }
    });
  }
  it('far from the origin (offset 2^20, a grid the doubles still resolve exactly)', () => {
    for (const [, a, b, want] of TRI_CASES) {
      if (a.concat(b).some((x) => x + 2 ** 20 - 2 ** 20 !== x)) continue; // the offset would round this case
      expect(trianglesIntersect(scaleTri(a, 1, 2 ** 20), 0, scaleTri(b, 1, 2 ** 20), 0)).toBe(want);
    }
  });
});

function mesh(coords: number[], scale = 1): Mesh {
  return { positions: new Float32Array(coords.map((x) => x * scale)), indices: null };
}

/** A unit cube's 12 triangles at an offset. */
function cube(ox: number, oy: number, oz: number): number[] {
  const v = (i: number): number[] => [ox + (i & 1), oy + ((i >> 1) & 1), oz + ((i >> 2) & 1)];
  const faces = [
    [0, 1, 3, 2],
    [4, 6, 7, 5],
    [0, 4, 5, 1],
    [2, 3, 7, 6],
    [0, 2, 6, 4],
    [1, 5, 7, 3],
  ];
  return faces.flatMap(([a, b, c, d]) => [...v(a), ...v(b), ...v(c), ...v(a), ...v(c), ...v(d)]);
}

describe('collision hard cases', () => {
  it('two cubes sharing a face: exactly the triangles on or touching the shared face', () => {
    const a = mesh(cube(0, 0, 0));
    const b = mesh(cube(1, 0, 0));
    // By hand: A's face x = 1 (triangles 10, 11) is B's face x = 1 (triangles 8, 9), coplanar and overlapping; every
    // A triangle with a vertex or edge on x = 1 touches B's faces that reach x = 1, and vice versa. The oracle here
    // is the all-pairs SAT test on the same numbers.
    const want: string[] = [];
    for (let i = 0; i < 12; i++)
      for (let j = 0; j < 12; j++) {
        const ta = Array.from(a.positions.subarray(9 * i, 9 * i + 9));
        const tb = Array.from(b.positions.subarray(9 * j, 9 * j + 9));
        if (trianglesIntersectSAT(ta, tb)) want.push(`${i},${j}`);
      }
    expect(want).toContain('10,8');
    expect(want).toContain('11,9');
    expect(want).not.toContain('8,10'); // A's face x = 0 never reaches B
    for (const s of SCALES) {
      const sa = mesh(cube(0, 0, 0), s);
      const sb = mesh(cube(1, 0, 0), s);
      const got = collide(buildBVH(sa, { maxLeafSize: 1 }), sa, buildBVH(sb), sb, null);
      const pairs: string[] = [];
      for (let k = 0; k < got.length; k += 2) pairs.push(`${got[k]},${got[k + 1]}`);
      expect(pairs).toEqual(want);
    }
  });

  it('the cube moved away by one ulp of 1 along x meets nothing; moved back by a transform it meets again', () => {
    const a = mesh(cube(0, 0, 0));
    const b = mesh(cube(0, 0, 0));
    const away = [1, 0, 0, 1 + ULP1 * 2, 0, 1, 0, 0, 0, 0, 1, 0];
    const touch = [1, 0, 0, 1, 0, 1, 0, 0, 0, 0, 1, 0];
    const ba = buildBVH(a);
    const bb = buildBVH(b);
    expect(collide(ba, a, bb, b, away).length).toBe(0);
    expect(collide(ba, a, bb, b, touch).length).toBeGreaterThan(0);
  });
});

describe('culling hard cases', () => {
  const m = mesh([...[0, 0, 0, 1, 0, 0, 0, 1, 0], ...[2, 0, 0, 3, 0, 0, 2, 1, 0], ...[5, 5, 5, 6, 5, 5, 5, 6, 5]]);
  it('a box touching the plane from outside at one face is kept (x <= 2 keeps the triangle at x in [2, 3])', () => {
    expect([...frustumCull(buildBVH(m, { maxLeafSize: 1 }), m, [-1, 0, 0, 2])]).toEqual([0, 1]);
  });
  it('one ulp further it is culled', () => {
    expect([...frustumCull(buildBVH(m, { maxLeafSize: 1 }), m, [-1, 0, 0, 2 - 2 * ULP1])]).toEqual([0]);
  });
  it('huge and tiny scales give the same set', () => {
    for (const s of SCALES) {
      const sm = mesh([...m.positions], s);
      // plane x <= 2s: coefficients scale with the point, d with s.
      expect([...frustumCull(buildBVH(sm), sm, [-1, 0, 0, 2 * s])]).toEqual([0, 1]);
      expect([...frustumCull(buildBVH(sm), sm, [-1, 0, 0, 2 * s * (1 - ULP1)])]).toEqual([0]);
    }
  });
});

describe('nearest-point hard cases', () => {
  const newHit = (): NearestHit => ({ prim: -1, distance: 0, x: 0, y: 0, z: 0 });
  // Two triangles sharing the edge (1,0,0)-(0,1,0), a degenerate one far away, a duplicate of triangle 0.
  const coords = [
    ...[0, 0, 0, 1, 0, 0, 0, 1, 0],
    ...[1, 0, 0, 1, 1, 0, 0, 1, 0],
    ...[9, 9, 9, 9, 9, 9, 10, 9, 9],
    ...[0, 0, 0, 1, 0, 0, 0, 1, 0],
  ];
  for (const s of SCALES) {
    it(`point on the shared edge: distance 0, lowest index wins the tie (scale ${s})`, () => {
      const m = mesh(coords, s);
      const h = newHit();
      nearestPoint(buildBVH(m, { maxLeafSize: 1 }), m, 0.5 * s, 0.5 * s, 0, h);
      expect(h).toEqual({ prim: 0, distance: 0, x: 0.5 * s, y: 0.5 * s, z: 0 });
    });
    it(`point above the middle of triangle 1: distance exactly 3 (scale ${s})`, () => {
      const m = mesh(coords, s);
      const h = newHit();
      nearestPoint(buildBVH(m, { maxLeafSize: 1 }), m, 0.75 * s, 0.75 * s, 3 * s, h);
      expect(h).toEqual({ prim: 1, distance: 3 * s, x: 0.75 * s, y: 0.75 * s, z: 0 });
    });
    it(`the degenerate triangle is its segment: nearest at its end, 3-4-5 (scale ${s})`, () => {
      const m = mesh(coords, s);
      const h = newHit();
      nearestPoint(buildBVH(m, { maxLeafSize: 1 }), m, 13 * s, 9 * s, 13 * s, h);
      expect(h).toEqual({ prim: 2, distance: 5 * s, x: 10 * s, y: 9 * s, z: 9 * s });
    });
    it(`range exactly reaching a triangle includes it (scale ${s})`, () => {
      const m = mesh(coords, s);
      const bvh = buildBVH(m);
      // Distance from (0.75, 0.75, 3) to triangle 0 is to its edge point (0.5, 0.5, 0): sqrt(0.125 + 9).
      expect([...trianglesWithin(bvh, m, 0.75 * s, 0.75 * s, 3 * s, 3 * s)]).toEqual([1]);
      expect([...trianglesWithin(bvh, m, 13 * s, 9 * s, 13 * s, 5 * s)]).toEqual([2]);
      expect([...trianglesWithin(bvh, m, 13 * s, 9 * s, 13 * s, 5 * s * (1 - ULP1))]).toEqual([]);
    });
  }
});
