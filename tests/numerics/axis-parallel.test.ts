/**
 * Hard cases: axis-parallel rays (one and two zero direction components, including -0), rays lying in a
 * box face plane, rays starting exactly on a box face or inside a box. These break slab tests that compute
 * 0 * Infinity = NaN or pick the near slab from the sign of -0 wrongly.
 */
import { meshFrom, tessellatedCube } from '../../src/core/testing';
import { runCases, type RayCase } from './cases';
import { ray } from './harness';

// A closed cube [-1, 1]^3 of 2 x 2 quads per face: vertices on -1, 0, 1, so leaf boxes are flat and
// their faces lie on the planes x, y, z in {-1, 0, 1}.
const cube = tessellatedCube(2, 1);
const o = [0.3, 0.2, -0.1] as const;
const cubeCases: RayCase[] = [
  { name: '+z, two zero components', ray: ray(...o, 0, 0, 1), expect: 'exact', t: 1.1 },
  { name: '-0 x component', ray: ray(...o, -0, 0, 1), expect: 'exact', t: 1.1 },
  { name: '-0 y component', ray: ray(...o, 0, -0, 1), expect: 'exact', t: 1.1 },
  { name: '-0 x and y components', ray: ray(...o, -0, -0, 1), expect: 'exact', t: 1.1 },
  { name: '-z with -0 x', ray: ray(...o, -0, 0, -1), expect: 'exact', t: 0.9 },
  { name: '+x with -0 y and z', ray: ray(...o, 1, -0, -0), expect: 'exact', t: 0.7 },
  { name: '-y, two zero components', ray: ray(...o, 0, -1, 0), expect: 'exact', t: 1.2 },
  { name: 'one zero component (y)', ray: ray(...o, 0.25, 0, 1), expect: 'exact', t: 1.1 },
  { name: 'one -0 component (y)', ray: ray(...o, 0.25, -0, 1), expect: 'exact', t: 1.1 },
  { name: 'one zero component (x), -z', ray: ray(...o, 0, 0.5, -1), expect: 'exact', t: 0.9 },
  { name: 'unnormalized tiny direction', ray: ray(...o, 0, 0, 2 ** -60), expect: 'exact', t: 1.1 * 2 ** 60 },
  { name: 'huge direction', ray: ray(...o, 0, -0, 2 ** 60), expect: 'exact', t: 1.1 * 2 ** -60 },
  // Lying in the plane x = 0, which is a face plane of leaf boxes (faces split at x = 0): aimed at a shared edge.
  { name: 'in box face plane x=0, at a shared edge', ray: ray(0, 0.5, 0, 0, 0, 1), expect: 'must-hit' },
  { name: 'in box face plane x=-0, -0 dx, at a shared edge', ray: ray(-0, 0.5, 0, -0, 0, 1), expect: 'must-hit' },
  { name: 'in face planes x=0 and y=0, at a shared vertex', ray: ray(0, 0, 0, 0, 0, 1), expect: 'must-hit' },
  { name: 'in face planes, -0 components, at a shared vertex', ray: ray(0, 0, 0, -0, -0, -1), expect: 'must-hit' },
  { name: 'in face plane y=0, at a face-diagonal vertex', ray: ray(0.5, 0, 0.5, 1, 0, 0), expect: 'must-hit' },
  // Starting exactly on the cube's face z = -1: the t = 0 touch is ambiguous, with tMin > 0 it is excluded.
  { name: 'origin on a box face, tMin 0', ray: ray(0.3, 0.2, -1, 0, 0, 1), expect: 'judge' },
  { name: 'origin on a box face, tMin 1e-3', ray: ray(0.3, 0.2, -1, 0, 0, 1, 1e-3), expect: 'exact', t: 2 },
  { name: 'origin on a box face, leaving', ray: ray(0.3, 0.2, 1, 0, 0, 1, 1e-3), expect: 'exact', miss: true },
  // Lying in the root box's face plane x = 1 (and in the plane of the cube's +x face): ambiguous, must not blow up.
  { name: 'in root box face plane x=1', ray: ray(1, 0.5, -5, 0, 0, 1), expect: 'judge' },
  // Parallel to a slab and outside it: 0 * Infinity must not let the ray in.
  { name: 'parallel outside slab x>1', ray: ray(2, 0.5, -5, 0, 0, 1), expect: 'exact', miss: true },
  { name: 'parallel outside slab x>1, -0 dx', ray: ray(2, 0.5, -5, -0, 0, 1), expect: 'exact', miss: true },
  { name: 'parallel outside slab x<-1, -0 dx', ray: ray(-2, 0.5, -5, -0, 0, 1), expect: 'exact', miss: true },
  { name: 'parallel outside slab y<-1, two zeros', ray: ray(0.5, -1.5, -5, 0, 0, 1), expect: 'exact', miss: true },
  { name: 'from outside, two zeros', ray: ray(0.3, 0.2, -5, 0, 0, 1), expect: 'exact', t: 4 },
  { name: 'from outside, -0 components', ray: ray(0.3, 0.2, 5, -0, -0, -1), expect: 'exact', t: 4 },
];
runCases('axis-parallel/cube', cube, cubeCases, { maxLeafSize: 1 });
runCases('axis-parallel/cube leaf 4', cube, cubeCases, { maxLeafSize: 4 });

// A tilted quad z = 2.5 + 0.5 y over [-1, 1]^2: its boxes have thickness in z ([2, 3]).
// Triangle 0 is below the diagonal y = x, triangle 1 above it.
const tilted = meshFrom([-1, -1, 2, 1, -1, 2, 1, 1, 3, -1, 1, 3], [0, 1, 2, 0, 2, 3]);
runCases(
  'axis-parallel/tilted quad',
  tilted,
  [
    { name: 'origin on the box face z=2', ray: ray(0.5, -0.25, 2, 0, 0, 1), expect: 'exact', t: 0.375, prim: 0 },
    { name: 'origin inside the box', ray: ray(0.5, -0.25, 2.25, 0, 0, 1), expect: 'exact', t: 0.125, prim: 0 },
    {
      name: 'origin inside the box, past the surface',
      ray: ray(0.5, -0.25, 2.5, 0, 0, 1),
      expect: 'exact',
      miss: true,
    },
    { name: '-z with -0 x and y', ray: ray(-0.5, 0.5, 3, -0, -0, -1), expect: 'exact', t: 0.25, prim: 1 },
    { name: 'origin on the root face x=-1, dy=0', ray: ray(-1, 0, 2.25, 1, 0, 0.5), expect: 'exact', t: 0.5, prim: 1 },
    {
      name: 'origin on the root face x=-1, dy=-0',
      ray: ray(-1, 0, 2.25, 1, -0, 0.5),
      expect: 'exact',
      t: 0.5,
      prim: 1,
    },
    { name: 'origin on box corner', ray: ray(1, -1, 2, -1, 1, 1), expect: 'judge' },
  ],
  { maxLeafSize: 1 },
);
