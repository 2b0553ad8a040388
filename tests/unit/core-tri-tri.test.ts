/**
 * The exact triangle-triangle test (src/core/query/tri-tri.ts) against an independent oracle: the separating-axis
 * formulation in BigInt arithmetic (tests/oracles/exact-geometry.ts), on small integer coordinates (many coplanar,
 * touching, collinear and repeated-vertex cases), on coplanar sets (z = 0), and on f32 doubles; and symmetric.
 * Also the exact predicates (exact.ts) against BigInt determinants, including near-degenerate inputs where the
 * floating-point filter must hand over to the exact path.
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { orient2d, orient3d, planeSign, trianglesIntersect } from '../../src/core/index';
import { exactPlaneSign, toIntegers, trianglesIntersectSAT } from '../oracles/exact-geometry';

const small = fc.integer({ min: -2, max: 2 });
const f32 = fc.double({ min: -4, max: 4, noNaN: true, noDefaultInfinity: true }).map((x) => Math.fround(x));
type Vec = [number, number, number];

/** Triangles from a vertex generator: general, with a repeated vertex, collinear (c = 2b - a), or a point. */
function triArb(v: fc.Arbitrary<Vec>): fc.Arbitrary<number[]> {
  return fc.oneof(
    { weight: 4, arbitrary: fc.tuple(v, v, v).map((t) => t.flat()) },
    { weight: 1, arbitrary: fc.tuple(v, v).map(([a, b]) => [...a, ...b, ...a]) },
    { weight: 1, arbitrary: fc.tuple(v, v).map(([a, b]) => [...a, ...b, ...b.map((x, i) => 2 * x - a[i])]) },
    { weight: 1, arbitrary: v.map((a) => [...a, ...a, ...a]) },
  );
}

function checkAgainstOracle(v: fc.Arbitrary<Vec>, runs: number): { hits: number; runs: number } {
  let hits = 0;
  const tri = triArb(v);
  fc.assert(
    fc.property(tri, tri, (a, b) => {
      const got = trianglesIntersect(a, 0, b, 0);
      expect(got).toBe(trianglesIntersectSAT(a, b));
      expect(trianglesIntersect(b, 0, a, 0)).toBe(got);
      if (got) hits++;
    }),
    { numRuns: runs, seed: 22 },
  );
  return { hits, runs };
}

describe('trianglesIntersect equals the separating-axis oracle and is symmetric', () => {
  // Each generator must produce both answers often, or the comparison proves little.
  const balanced = ({ hits, runs }: { hits: number; runs: number }): void => {
    expect(hits).toBeGreaterThan(runs * 0.1);
    expect(hits).toBeLessThan(runs * 0.9);
  };
  it('small integer coordinates (touching, shared edges, collinear, repeated vertices)', () => {
    balanced(checkAgainstOracle(fc.tuple(small, small, small), 6000));
  });
  it('coplanar triangles (all z = 0)', () => {
    balanced(checkAgainstOracle(fc.tuple(small, small, fc.constant(0)), 6000));
  });
  it('f32 coordinates', () => {
    const r = checkAgainstOracle(fc.tuple(f32, f32, f32), 3000);
    expect(r.hits).toBeGreaterThan(r.runs * 0.05);
  });
  it('triangles on a common plane that is not axis-aligned (x + y + z = 1 on integers)', () => {
    const onPlane = fc.tuple(small, small).map(([x, y]) => [x, y, 1 - x - y] as Vec);
    balanced(checkAgainstOracle(onPlane, 4000));
  });
});

describe('exact predicates equal BigInt determinants', () => {
  // Near-degenerate on purpose: points on a common plane / line perturbed by one ulp, so the filter must defer.
  const nudge = fc.tuple(f32, fc.integer({ min: -1, max: 1 })).map(([x, k]) => (k === 0 ? x : x + k * 2 ** -40));
  it('orient3d', () => {
    fc.assert(
      fc.property(fc.array(nudge, { minLength: 12, maxLength: 12 }), fc.boolean(), (c, planar) => {
        if (planar) {
          // d = a + s (b - a) + t (c - a) with dyadic s, t: exactly coplanar in f64 when no rounding occurs.
          for (let k = 0; k < 3; k++) c[9 + k] = c[k] + 0.5 * (c[3 + k] - c[k]) + 0.25 * (c[6 + k] - c[k]);
        }
        const s = toIntegers(c);
        const [ax, ay, az, bx, by, bz, cx, cy, cz, dx, dy, dz] = s;
        const m = [ax - dx, ay - dy, az - dz, bx - dx, by - dy, bz - dz, cx - dx, cy - dy, cz - dz];
        const det =
          m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) + m[2] * (m[3] * m[7] - m[4] * m[6]);
        const want = det > 0n ? 1 : det < 0n ? -1 : 0;
        expect(orient3d(c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9], c[10], c[11])).toBe(want);
      }),
      { numRuns: 3000, seed: 3 },
    );
  });
  it('orient2d', () => {
    fc.assert(
      fc.property(fc.array(nudge, { minLength: 6, maxLength: 6 }), fc.boolean(), (c, line) => {
        if (line) {
          c[4] = c[0] + 0.5 * (c[2] - c[0]);
          c[5] = c[1] + 0.5 * (c[3] - c[1]);
        }
        const [ax, ay, bx, by, cx, cy] = toIntegers(c);
        const det = (ax - cx) * (by - cy) - (ay - cy) * (bx - cx);
        expect(orient2d(c[0], c[1], c[2], c[3], c[4], c[5])).toBe(det > 0n ? 1 : det < 0n ? -1 : 0);
      }),
      { numRuns: 3000, seed: 4 },
    );
  });
  it('planeSign, including points exactly on the plane and huge / tiny magnitudes', () => {
    const mag = fc.constantFrom(1, 2 ** -60, 2 ** 60, 1e-30, 1e30);
    fc.assert(
      fc.property(fc.array(nudge, { minLength: 7, maxLength: 7 }), mag, fc.boolean(), (c, s, on) => {
        const [a, b, cc, , x, y, z] = c.map((v) => v * s);
        // d chosen so the point lies on the plane when `on` (exact when the products are exact, else near it).
        const d = on ? -(a * x + b * y + cc * z) : c[3] * s * s;
        expect(planeSign(a, b, cc, d, x, y, z)).toBe(exactPlaneSign([a, b, cc, d], x, y, z));
      }),
      { numRuns: 3000, seed: 5 },
    );
  });
});
