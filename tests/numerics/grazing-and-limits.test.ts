/**
 * Hard cases: grazing rays (nearly parallel to a triangle), hits at t near 0 and near the far limit.
 * The TypeScript core computes in float64 from f32 vertices, so these cases are judged at the f64 tolerance
 * (F64_TOLERANCE, 2^-40): at the f32 tolerance a slope-1e-6 ray's t is undetermined by tens of units.
 */
import { F32_TOLERANCE, F64_TOLERANCE, meshFrom } from '../../src/core/testing';
import { runCases, type RayCase } from './cases';
import { ray } from './harness';

const F64 = F64_TOLERANCE;
// A large triangle in z = 0 covering (0.5, 0.25) with wide margins, and a quad of two coplanar triangles
// in z = -1 sharing the diagonal y = x (for grazing a shared edge), plus a far triangle in z = -2.
const plane = meshFrom(
  [-1, -1, 0, 3, -1, 0, -1, 3, 0, -2, -2, -1, 2, -2, -1, 2, 2, -1, -2, 2, -1, -4, -4, -2, 8, -4, -2, -4, 8, -2],
  [0, 1, 2, 3, 4, 5, 3, 5, 6, 7, 8, 9],
);

/** A ray starting `run` before the point (px, py, 0) in +x, at height run * slope: it meets z = 0 there at t = 1. */
function grazing(px: number, py: number, run: number, slope: number, tMax = Infinity) {
  return ray(px - run, py, run * slope, run, 0, -run * slope, 0, tMax);
}

const cases: RayCase[] = [];
for (const slope of [1e-3, 1e-6, 1e-9]) {
  cases.push({
    name: `grazing slope ${slope}, hit inside`,
    ray: grazing(0.5, 0.25, 100, slope),
    expect: 'exact',
    t: 1,
    prim: 0,
    tol: F64,
  });
  cases.push({
    name: `grazing slope ${slope}, crossing outside`,
    ray: grazing(5, 0.5, 100, slope),
    expect: 'exact',
    tol: F64,
    t: NaN,
  });
  cases.push({
    name: `grazing slope -${slope}, from below`,
    ray: ray(-99.5, 0.25, -100 * slope, 100, 0, 100 * slope),
    expect: 'exact',
    t: 1,
    prim: 0,
    tol: F64,
  });
}
// At slope 1e-12 even float64 cannot place the hit (t undetermined by units): any judged answer is right.
cases.push({
  name: 'grazing slope 1e-12, undecidable',
  ray: grazing(0.5, 0.25, 100, 1e-12),
  expect: 'judge',
  tol: F64,
});
// Crossing outside the z = 0 triangle the ray goes on to the quad at z = -1 and the floor: fix the expectation.
for (const c of cases) if (Number.isNaN(c.t)) delete c.t;
cases.push(
  // Grazing the shared diagonal of the quad at z = -1 (from (0,0,-1+h) towards (1,1,-1)): must hit one of them.
  {
    name: 'grazing a shared edge of a coplanar quad',
    ray: ray(-99, -99, -1 + 1e-6, 100, 100, -1e-6),
    expect: 'must-hit',
  },
  // t near 0: the triangle is 1e-7, 1e-10, 1e-14 ahead of the origin.
  { name: 't near 0 (1e-7)', ray: ray(0.5, 0.25, 1e-7, 0, 0, -1), expect: 'exact', t: 1e-7, prim: 0, tol: F64 },
  { name: 't near 0 (1e-10)', ray: ray(0.5, 0.25, 1e-10, 0, 0, -1), expect: 'exact', t: 1e-10, prim: 0, tol: F64 },
  {
    name: 't near 0 (2^-40 tMin)',
    ray: ray(0.5, 0.25, 2 ** -20, 0, 0, -1, 2 ** -30),
    expect: 'exact',
    t: 2 ** -20,
    prim: 0,
    tol: F64,
  },
  { name: 'origin on the triangle, tMin 0', ray: ray(0.5, 0.25, 0, 0, 0, -1), expect: 'judge' },
  {
    name: 'origin on the triangle, tMin 1e-9',
    ray: ray(0.5, 0.25, 0, 0, 0, -1, 1e-9),
    expect: 'exact',
    t: 1,
    prim: 1,
    tol: F64,
  },
  { name: 'just behind the origin', ray: ray(0.5, 0.25, 1e-9, 0, 0, 1, 0, 10), expect: 'exact', miss: true, tol: F64 },
  // Near the far limit: the hit is at t = 2.
  {
    name: 'far limit just above t',
    ray: ray(0.5, 0.25, 2, 0, 0, -1, 0, 2 * (1 + 1e-9)),
    expect: 'exact',
    t: 2,
    prim: 0,
    tol: F64,
  },
  {
    name: 'far limit just below t',
    ray: ray(0.5, 0.25, 2, 0, 0, -1, 0, 2 * (1 - 1e-9)),
    expect: 'exact',
    miss: true,
    tol: F64,
  },
  { name: 'far limit exactly t', ray: ray(0.5, 0.25, 2, 0, 0, -1, 0, 2), expect: 'judge' },
  {
    name: 'far limit just above t (f32 margin)',
    ray: ray(0.5, 0.25, 2, 0, 0, -1, 0, 2 * (1 + 1e-3)),
    expect: 'exact',
    t: 2,
    tol: F32_TOLERANCE,
  },
  {
    name: 'near limit just below t',
    ray: ray(0.5, 0.25, 2, 0, 0, -1, 2 * (1 - 1e-9), 10),
    expect: 'exact',
    t: 2,
    prim: 0,
    tol: F64,
  },
  {
    name: 'near limit just above t',
    ray: ray(0.5, 0.25, 2, 0, 0, -1, 2 * (1 + 1e-9), 10),
    expect: 'exact',
    t: 3,
    prim: 1,
    tol: F64,
  },
  { name: 'empty interval tMin = tMax = t', ray: ray(0.5, 0.25, 2, 0, 0, -1, 2, 2), expect: 'judge' },
  // Very far: origin 1e10 away (farther, a generic direction cannot be certified even in f64: Moller-Trumbore's
  // o - v0 carries an error of eps * 1e20 > the triangle itself), tMax 1e30.
  {
    name: 'far hit at t = 1e10',
    ray: ray(0.5, 0.25, 1e10, 0, 0, -1, 0, 1e30),
    expect: 'exact',
    t: 1e10,
    prim: 0,
    tol: F64,
  },
  {
    name: 'far hit beyond tMax 1e9',
    ray: ray(0.5, 0.25, 1e10, 0, 0, -1, 0, 1e9),
    expect: 'exact',
    miss: true,
    tol: F64,
  },
  {
    name: 'far hit at t = 1e20, axis-aligned',
    ray: ray(0.5, 0.25, 1e20, 0, 0, -1, 0, 1e30),
    expect: 'judge',
    tol: F64,
  },
);

runCases('grazing-and-limits/plane', plane, cases, { maxLeafSize: 1 });
