/**
 * Checks the float64 reference (src/core/testing) itself, on hand-computed cases, before the suite
 * trusts it as the oracle for the core: a wrong oracle would make every other numerics test meaningless.
 */
import { describe, expect, it } from 'vitest';
import {
  BORDER,
  closeHoles,
  DEGENERATE,
  HIT,
  MISS,
  classifyCoords,
  edgeAndVertexRays,
  icosphere,
  isClosedOriented,
  judgeClosestHit,
  meshFrom,
  referenceClosestHit,
  tessellatedCube,
  torus,
  type RefRay,
} from '../../src/core/testing';

const ray = (
  ox: number,
  oy: number,
  oz: number,
  dx: number,
  dy: number,
  dz: number,
  tMin = 0,
  tMax = Infinity,
): RefRay => ({
  ox,
  oy,
  oz,
  dx,
  dy,
  dz,
  tMin,
  tMax,
});
// Unit right triangle in the plane z = 2.
const tri = [0, 0, 2, 1, 0, 2, 0, 1, 2] as const;
const classify = (r: RefRay, t: readonly number[] = tri) =>
  classifyCoords(t[0], t[1], t[2], t[3], t[4], t[5], t[6], t[7], t[8], r);

describe('reference/classifyCoords', () => {
  it('reference/interior hit gives the exact t', () => {
    const c = classify(ray(0.25, 0.25, 0, 0, 0, 1));
    expect(c.status).toBe(HIT);
    expect(c.t).toBe(2);
  });
  it('reference/hit from behind (either winding) is a hit', () => {
    const c = classify(ray(0.25, 0.25, 5, 0, 0, -1));
    expect(c.status).toBe(HIT);
    expect(c.t).toBe(3);
  });
  it('reference/outside the edges is a miss', () => {
    expect(classify(ray(0.75, 0.75, 0, 0, 0, 1)).status).toBe(MISS);
    expect(classify(ray(-0.1, 0.5, 0, 0, 0, 1)).status).toBe(MISS);
  });
  it('reference/exactly on an edge or a vertex is border', () => {
    expect(classify(ray(0.5, 0.5, 0, 0, 0, 1)).status).toBe(BORDER);
    expect(classify(ray(0, 0.5, 0, 0, 0, 1)).status).toBe(BORDER);
    expect(classify(ray(1, 0, 0, 0, 0, 1)).status).toBe(BORDER);
  });
  it('reference/t beyond tMax or before tMin is a miss, at the limit is border', () => {
    expect(classify(ray(0.25, 0.25, 0, 0, 0, 1, 0, 1.5)).status).toBe(MISS);
    expect(classify(ray(0.25, 0.25, 0, 0, 0, 1, 2.5, 9)).status).toBe(MISS);
    expect(classify(ray(0.25, 0.25, 0, 0, 0, 1, 0, 2)).status).toBe(BORDER);
  });
  it('reference/ray parallel to the plane is border (t meaningless), zero-area is degenerate', () => {
    expect(classify(ray(0.25, 0.25, 2, 1, 0, 0)).status).toBe(BORDER);
    expect(classify(ray(0.25, 0.25, 0, 0, 0, 1), [0, 0, 2, 1, 1, 2, 2, 2, 2]).status).toBe(DEGENERATE);
    expect(classify(ray(0.25, 0.25, 0, 0, 0, 1), [0, 0, 2, 0, 0, 2, 1, 0, 2]).status).toBe(DEGENERATE);
  });
  it('reference/scale invariance: same verdicts at 1e-30 and 1e30', () => {
    for (const s of [1e-30, 1e30]) {
      const t = tri.map((x) => Math.fround(x * s));
      const c = classifyCoords(
        t[0],
        t[1],
        t[2],
        t[3],
        t[4],
        t[5],
        t[6],
        t[7],
        t[8],
        ray(0.25 * s, 0.25 * s, 0, 0, 0, 1),
      );
      expect(c.status).toBe(HIT);
      expect(Math.abs(c.t - 2 * s) / (2 * s)).toBeLessThan(1e-6);
    }
  });
});

describe('reference/closest hit and judge', () => {
  const mesh = meshFrom([0, 0, 2, 1, 0, 2, 0, 1, 2, 0, 0, 3, 1, 0, 3, 0, 1, 3], [0, 1, 2, 3, 4, 5]);
  const r = ray(0.25, 0.25, 0, 0, 0, 1);
  it('reference/nearest of two stacked triangles', () => {
    const ref = referenceClosestHit(mesh, r);
    expect(ref.prim).toBe(0);
    expect(ref.t).toBe(2);
  });
  it('reference/judge accepts the right answer and names each wrong one', () => {
    expect(judgeClosestHit(mesh, r, { hit: true, t: 2, prim: 0 })).toBeNull();
    expect(judgeClosestHit(mesh, r, { hit: true, t: 3, prim: 1 })).toMatch(/closer/);
    expect(judgeClosestHit(mesh, r, { hit: true, t: 2.01, prim: 0 })).toMatch(/float64 t/);
    expect(judgeClosestHit(mesh, r, { hit: false, t: Infinity, prim: -1 })).toMatch(/missed/);
    expect(judgeClosestHit(mesh, ray(5, 5, 0, 0, 0, 1), { hit: true, t: 2, prim: 0 })).toMatch(/definitely misses/);
    expect(judgeClosestHit(mesh, ray(5, 5, 0, 0, 0, 1), { hit: false, t: Infinity, prim: -1 })).toBeNull();
  });
});

describe('reference/closed mesh generators', () => {
  it('reference/closeHoles closes a cube with two faces removed, and keeps a closed mesh as is', () => {
    const cube = tessellatedCube(2);
    // Drop the -x and +x faces (emitted first, 8 triangles each): two opposite holes of 8 boundary edges.
    const open = meshFrom(cube.positions, cube.indices!.slice(2 * 8 * 3));
    expect(isClosedOriented(open)).toBe(false);
    const closed = closeHoles(open);
    expect(isClosedOriented(closed)).toBe(true);
    expect(closed.indices!.length / 3 - open.indices!.length / 3).toBe(2 * 8); // two loops of 8 boundary edges
    expect(closeHoles(cube).indices).toEqual(cube.indices);
  });
  for (const [name, mesh] of [
    ['tessellated cube 4', tessellatedCube(4)],
    ['icosphere 2', icosphere(2)],
    ['torus 12x8', torus(12, 8)],
  ] as const) {
    it(`reference/${name} is closed and consistently oriented`, () => {
      expect(isClosedOriented(mesh)).toBe(true);
    });
  }
  it('reference/every edge and vertex ray from the cube centre hits (reference says hit or border at t=1)', () => {
    const mesh = tessellatedCube(4);
    for (const r of edgeAndVertexRays(mesh, [0.125, -0.25, 0.375])) {
      const ref = referenceClosestHit(mesh, r);
      // On an edge the two triangles are border, never a definite miss of the whole surface:
      // either a definite hit elsewhere is closer, or at least one triangle is border near t = 1.
      expect(ref.prim >= 0 || ref.borderCount > 0).toBe(true);
    }
  });
});
