/**
 * Property-based tests of the BVH queries against brute force, for every builder: closest hit (same t, same
 * triangle: ties go to the lowest index in both), any hit, the Moller-Trumbore option, batch tracing, counters,
 * robustness on axis-parallel rays through shared edges, NaN / zero-direction rays.
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import {
  anyHit,
  bruteForceAnyHit,
  bruteForceClosestHit,
  buildBVH,
  closestHit,
  traceClosestBatch,
  type Mesh,
  type Ray,
} from '../../src/core/index';
import bunny from 'bunny';
import { expectSameClosest, meshArb, newHit, rayArb, rng, STRATEGIES } from './core-helpers';

const SEED = 20261213;
const caseArb = meshArb.chain((mesh) =>
  fc.record({
    mesh: fc.constant(mesh),
    rays: fc.array(rayArb(mesh), { minLength: 1, maxLength: 24 }),
    leaf: fc.integer({ min: 1, max: 6 }),
    bins: fc.integer({ min: 2, max: 40 }),
  }),
);

describe('closest hit and any hit equal brute force', () => {
  for (const strategy of STRATEGIES) {
    it(`${strategy}`, () => {
      fc.assert(
        fc.property(caseArb, ({ mesh, rays, leaf, bins }) => {
          const bvh = buildBVH(mesh, { strategy, maxLeafSize: leaf, bins });
          const h = newHit();
          const g = newHit();
          for (const ray of rays) {
            const hitB = closestHit(bvh, mesh, ray, h);
            const hitR = bruteForceClosestHit(mesh, ray, g);
            expect(hitB).toBe(hitR);
            expectSameClosest(h, g);
            expect(anyHit(bvh, mesh, ray)).toBe(bruteForceAnyHit(mesh, ray));
            // A segment ending before the closest hit must miss; one ending just at it must hit.
            if (hitR && g.t > 0) {
              expect(anyHit(bvh, mesh, { ...ray, tMax: g.t * 0.999999 })).toBe(
                bruteForceAnyHit(mesh, { ...ray, tMax: g.t * 0.999999 }),
              );
              expect(anyHit(bvh, mesh, { ...ray, tMax: g.t })).toBe(true);
            }
          }
        }),
        { seed: SEED, numRuns: 120 },
      );
    });
  }

  // Moller-Trumbore is neither watertight nor conservative: on ill-conditioned input (subnormal coordinates, rays
  // nearly parallel to a face) it can report a hit a rounding error OUTSIDE the triangle and so outside its own box,
  // which a BVH rightly prunes. So this property uses integer coordinates, where that cannot happen.
  const intCase = meshArb
    .filter((m) => m.positions.every((x) => Number.isInteger(x)))
    .chain((mesh) =>
      fc.record({ mesh: fc.constant(mesh), rays: fc.array(rayArb(mesh), { minLength: 1, maxLength: 24 }) }),
    );
  const intRays = intCase.map(({ mesh, rays }) => ({
    mesh,
    rays: rays.map((r) => ({ ...r, dx: Math.round(r.dx * 4), dy: Math.round(r.dy * 4), dz: Math.round(r.dz * 4) })),
  }));
  it('moller option equals brute-force moller', () => {
    fc.assert(
      fc.property(intRays, fc.constantFrom(...STRATEGIES), ({ mesh, rays }, strategy) => {
        const bvh = buildBVH(mesh, { strategy });
        const h = newHit();
        const g = newHit();
        for (const ray of rays) {
          expect(closestHit(bvh, mesh, ray, h, { triangle: 'moller' })).toBe(
            bruteForceClosestHit(mesh, ray, g, 'moller'),
          );
          expectSameClosest(h, g);
          expect(anyHit(bvh, mesh, ray, { triangle: 'moller' })).toBe(bruteForceAnyHit(mesh, ray, 'moller'));
        }
      }),
      { seed: SEED + 1, numRuns: 80 },
    );
  });

  it('tMin / tMax restrict the interval like brute force', () => {
    fc.assert(
      fc.property(
        caseArb,
        fc.double({ min: 0, max: 6, noNaN: true }),
        fc.double({ min: 0, max: 12, noNaN: true }),
        ({ mesh, rays }, a, b) => {
          const bvh = buildBVH(mesh);
          const h = newHit();
          const g = newHit();
          for (const r of rays) {
            const ray: Ray = { ...r, tMin: Math.min(a, b), tMax: Math.max(a, b) };
            expect(closestHit(bvh, mesh, ray, h)).toBe(bruteForceClosestHit(mesh, ray, g));
            expectSameClosest(h, g);
          }
        },
      ),
      { seed: SEED + 2, numRuns: 60 },
    );
  });

  it('traceClosestBatch equals closestHit per ray and counts hits', () => {
    fc.assert(
      fc.property(caseArb, ({ mesh, rays }) => {
        const bvh = buildBVH(mesh, { strategy: 'sah-binned' });
        const buf = new Float64Array(rays.length * 6);
        rays.forEach((r, i) => buf.set([r.ox, r.oy, r.oz, r.dx, r.dy, r.dz], 6 * i));
        const outT = new Float64Array(rays.length);
        const outPrim = new Int32Array(rays.length);
        const hits = traceClosestBatch(bvh, mesh, buf, outT, outPrim);
        let expected = 0;
        const g = newHit();
        rays.forEach((_, i) => {
          const o = 6 * i;
          const ray: Ray = {
            ox: buf[o],
            oy: buf[o + 1],
            oz: buf[o + 2],
            dx: buf[o + 3],
            dy: buf[o + 4],
            dz: buf[o + 5],
            tMin: 0,
            tMax: Infinity,
          };
          bruteForceClosestHit(mesh, ray, g);
          expect(outPrim[i]).toBe(g.prim);
          expect(outT[i]).toBe(g.prim >= 0 ? g.t : Infinity);
          if (g.prim >= 0) expected++;
        });
        expect(hits).toBe(expected);
      }),
      { seed: SEED + 3, numRuns: 60 },
    );
  });
});

describe('a real mesh (Stanford bunny, 3,674 triangles)', () => {
  const mesh: Mesh = {
    positions: new Float32Array((bunny.positions as number[][]).flat()),
    indices: new Uint32Array((bunny.cells as number[][]).flat()),
  };
  it('every builder agrees with brute force on 300 random rays through the bounding box', () => {
    const r = rng(2026);
    const rays: Ray[] = [];
    for (let i = 0; i < 300; i++) {
      const o = [r() * 40 - 20, r() * 40 - 10, r() * 40 - 20];
      const tgt = [r() * 16 - 8, r() * 16, r() * 12 - 6];
      rays.push({
        ox: o[0],
        oy: o[1],
        oz: o[2],
        dx: tgt[0] - o[0],
        dy: tgt[1] - o[1],
        dz: tgt[2] - o[2],
        tMin: 0,
        tMax: Infinity,
      });
    }
    const g = newHit();
    const expected = rays.map((ray) => (bruteForceClosestHit(mesh, ray, g), { ...g }));
    expect(expected.filter((h) => h.prim >= 0).length).toBeGreaterThan(50);
    for (const strategy of STRATEGIES) {
      const bvh = buildBVH(mesh, { strategy });
      const h = newHit();
      rays.forEach((ray, i) => {
        closestHit(bvh, mesh, ray, h);
        expect(h).toEqual(expected[i]);
      });
    }
  });
});

/** A z = 0 grid of unit squares, two triangles each, sharing every edge and vertex. */
function grid(nx: number, ny: number): Mesh {
  const pos: number[] = [];
  for (let j = 0; j <= ny; j++) for (let i = 0; i <= nx; i++) pos.push(i, j, 0);
  const idx: number[] = [];
  for (let j = 0; j < ny; j++)
    for (let i = 0; i < nx; i++) {
      const a = j * (nx + 1) + i;
      idx.push(a, a + 1, a + nx + 2, a, a + nx + 2, a + nx + 1);
    }
  return { positions: new Float32Array(pos), indices: new Uint32Array(idx) };
}

describe('robustness', () => {
  const mesh = grid(8, 8);

  it('axis-parallel rays (0 and -0 components) through grid vertices and edges never slip through', () => {
    for (const strategy of STRATEGIES) {
      const bvh = buildBVH(mesh, { strategy, maxLeafSize: 2 });
      const h = newHit();
      for (let i = 0; i <= 16; i++)
        for (let j = 0; j <= 16; j++)
          for (const zero of [0, -0]) {
            // Every half-integer and integer point of the grid, straight down and straight up.
            const x = i / 2;
            const y = j / 2;
            for (const dz of [-1, 1]) {
              const ray: Ray = { ox: x, oy: y, oz: -3 * dz, dx: zero, dy: zero, dz, tMin: 0, tMax: Infinity };
              expect(closestHit(bvh, mesh, ray, h)).toBe(true);
              expect(h.t).toBe(3);
              expect(anyHit(bvh, mesh, ray)).toBe(true);
            }
          }
      // Grazing: a ray lying in the plane of the grid misses (edge-on triangles have zero projected area).
      expect(closestHit(bvh, mesh, { ox: -1, oy: 0.5, oz: 0, dx: 1, dy: 0, dz: 0, tMin: 0, tMax: Infinity }, h)).toBe(
        false,
      );
      // Just outside the grid misses.
      expect(anyHit(bvh, mesh, { ox: 8.0001, oy: 4, oz: 1, dx: 0, dy: -0, dz: -1, tMin: 0, tMax: Infinity })).toBe(
        false,
      );
    }
  });

  it('watertight: rays through shared edges of a tilted fan always hit exactly one of the neighbours', () => {
    const n = 64;
    const pos: number[] = [0.3, 0.2, 0.1];
    for (let k = 0; k < n; k++) {
      const a = (2 * Math.PI * k) / n;
      pos.push(0.3 + Math.cos(a), 0.2 + Math.sin(a), 0.1 + 0.37 * Math.cos(a) + 0.21 * Math.sin(a));
    }
    const idx: number[] = [];
    for (let k = 0; k < n; k++) idx.push(0, 1 + k, 1 + ((k + 1) % n));
    const fan: Mesh = { positions: new Float32Array(pos), indices: new Uint32Array(idx) };
    const bvh = buildBVH(fan, { strategy: 'sah-sweep', maxLeafSize: 1 });
    const h = newHit();
    let tested = 0;
    for (let k = 0; k < n; k++) {
      const p = fan.positions;
      for (const w of [0.1, 0.37, 0.5, 0.83]) {
        // A point on the spoke edge between triangles k - 1 and k, hit from above at an angle.
        const x = p[0] + w * (p[3 * (1 + k)] - p[0]);
        const y = p[1] + w * (p[3 * (1 + k) + 1] - p[1]);
        const z = p[2] + w * (p[3 * (1 + k) + 2] - p[2]);
        const ray: Ray = { ox: x + 0.3, oy: y - 0.2, oz: z + 2, dx: -0.3, dy: 0.2, dz: -2, tMin: 0, tMax: Infinity };
        expect(closestHit(bvh, fan, ray, h)).toBe(true);
        expect([k, (k + n - 1) % n]).toContain(h.prim);
        tested++;
      }
    }
    expect(tested).toBe(4 * n);
  });

  it('NaN, infinite, zero-direction rays and empty intervals are misses, never exceptions', () => {
    for (const strategy of STRATEGIES) {
      const bvh = buildBVH(mesh, { strategy });
      const h = newHit();
      const base: Ray = { ox: 1, oy: 1, oz: 1, dx: 0, dy: 0, dz: -1, tMin: 0, tMax: Infinity };
      expect(closestHit(bvh, mesh, base, h)).toBe(true);
      const bad: Partial<Ray>[] = [
        { ox: NaN },
        { dy: NaN },
        { oz: Infinity },
        { dx: -Infinity },
        { dx: 0, dy: 0, dz: 0 },
        { dx: -0, dy: 0, dz: -0 },
        { tMin: NaN },
        { tMax: NaN },
        { tMin: 2, tMax: 1 },
      ];
      for (const b of bad) {
        const ray = { ...base, ...b };
        expect(closestHit(bvh, mesh, ray, h)).toBe(false);
        expect(h.prim).toBe(-1);
        expect(h.t).toBe(Infinity);
        expect(anyHit(bvh, mesh, ray)).toBe(false);
        expect(bruteForceClosestHit(mesh, ray, h)).toBe(false);
      }
      const rays = new Float64Array([NaN, 0, 0, 0, 0, -1, 1, 1, 1, 0, 0, 0, 1, 1, 1, 0, 0, -1]);
      const outT = new Float64Array(3);
      const outPrim = new Int32Array(3);
      expect(traceClosestBatch(bvh, mesh, rays, outT, outPrim)).toBe(1);
      expect(Array.from(outPrim.slice(0, 2))).toEqual([-1, -1]);
      expect(outT[0]).toBe(Infinity);
    }
  });

  it('zero-area triangles never report hits', () => {
    // Repeated vertex, exactly collinear vertices, and a point: all zero area; one real triangle behind them.
    const positions = new Float32Array([
      0,
      0,
      1,
      0,
      0,
      1,
      1,
      1,
      1, // v0 = v1
      0,
      0,
      2,
      1,
      1,
      2,
      2,
      2,
      2, // collinear
      0.5,
      0.5,
      3,
      0.5,
      0.5,
      3,
      0.5,
      0.5,
      3, // point
      -5,
      -5,
      0,
      5,
      -5,
      0,
      0,
      5,
      0, // real, at z = 0
    ]);
    const m: Mesh = { positions, indices: null };
    const h = newHit();
    for (const strategy of STRATEGIES) {
      const bvh = buildBVH(m, { strategy, maxLeafSize: 1 });
      for (const [x, y] of [
        [0, 0],
        [0.5, 0.5],
        [1, 1],
        [0.25, 0.25],
        [0.5, 0.4],
      ]) {
        for (const triangle of ['watertight', 'moller'] as const) {
          const ray: Ray = { ox: x, oy: y, oz: 10, dx: 0, dy: 0, dz: -1, tMin: 0, tMax: Infinity };
          expect(closestHit(bvh, m, ray, h, { triangle })).toBe(true);
          expect(h.prim).toBe(3);
          expect(bruteForceClosestHit(m, ray, h, triangle)).toBe(true);
          expect(h.prim).toBe(3);
        }
      }
    }
  });

  it('counters add up and do not change results', () => {
    const bvh = buildBVH(mesh, { strategy: 'sah-binned', maxLeafSize: 1 });
    const c = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
    const h = newHit();
    const g = newHit();
    const ray: Ray = { ox: 2.3, oy: 3.7, oz: 5, dx: 0.1, dy: -0.05, dz: -1, tMin: 0, tMax: Infinity };
    closestHit(bvh, mesh, ray, g);
    closestHit(bvh, mesh, ray, h, { counters: c });
    expect(h).toEqual(g);
    expect(c.triangleTests).toBeGreaterThanOrEqual(1);
    expect(c.triangleTests).toBeLessThan(128);
    expect(c.nodesVisited).toBeGreaterThanOrEqual(1 + c.triangleTests);
    expect(c.boxTests).toBe(1 + 2 * (c.nodesVisited - c.triangleTests));
    const once = { ...c };
    closestHit(bvh, mesh, ray, h, { counters: c });
    expect(c.boxTests).toBe(2 * once.boxTests);
    // A miss outside the root box tests exactly one box.
    const m = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
    anyHit(bvh, mesh, { ...ray, ox: 100 }, { counters: m });
    expect(m).toEqual({ boxTests: 1, triangleTests: 0, nodesVisited: 0 });
  });
});
