/** The 60-second tour: captioned steps that advance by themselves, played by the same engine as the lessons. */
import type { Lesson } from '../types';
import { ray } from './helpers';

const FRONT = ray([0, 4.8, 30], [0, 0, -1]);

export const tour: Lesson = {
  id: 'tour',
  title: 'The 60-second tour',
  summary: 'The whole idea in under a minute, narrated from the live runs.',
  tour: true,
  base: { scene: 'bunny', mode: 'ray', strategy: 'sah-binned', ray: FRONT },
  steps: [
    {
      title: 'Brute force',
      seconds: 7,
      narration: [
        'One ray, {triangles} triangles: without a structure, {bruteTests} tests for one ray and {bruteFrameTests|words} for a 1080p frame.',
      ],
    },
    {
      title: 'A tree of boxes',
      seconds: 7,
      narration: [
        'A bounding volume hierarchy nests boxes around parts of the mesh. The same ray now costs {boxTests} box tests and {triangleTests} triangle tests.',
      ],
    },
    {
      title: 'The slab test',
      seconds: 7,
      panel: 'slab',
      state: { scene: 'flat-2d', ray: ray([-1.6, 0, -1.0], [1, 0, 0.55]), depth: [0, 0] },
      narration: [
        'A box test is cheap: the ray is inside the x slab from t = {slabXNear|f2} to {slabXFar|f2} and the z slab from {slabZNear|f2} to {slabZFar|f2}; it hits where they overlap.',
      ],
    },
    {
      title: 'Pruning',
      seconds: 7,
      narration: [
        'Miss a box, skip all inside it: this ray never tested {trianglesSkipped} of the {triangles} triangles ({skippedPct|pct}).',
      ],
    },
    {
      title: 'Building: median split',
      seconds: 7,
      panel: 'boxes',
      state: { scene: 'flat-2d', mode: 'build', strategy: 'median', leafSize: 1, depth: [0, 2], ray: null },
      narration: [
        'Building splits the boxes level by level: cut the widest axis at the median, shrink each half to fit.',
      ],
    },
    {
      title: 'Building: SAH',
      seconds: 7,
      panel: 'sah',
      state: { scene: 'cluster-outlier', mode: 'build', strategy: 'sah-sweep', ray: null },
      narration: [
        'The surface area heuristic scores every plane and takes the cheapest: here {sahBestCost|f2} against {sahMedianCost|f2} at the median.',
      ],
    },
    {
      title: 'Traversal',
      seconds: 7,
      narration: [
        'Traversal visits the nearer child first and keeps the other on a stack (at most {maxStackDepth} deep for this ray); boxes beyond the closest hit are dropped.',
      ],
    },
    {
      title: 'The numbers',
      seconds: 7,
      state: { mode: 'build' },
      narration: [
        '{nodes} nodes for {leaves} leaves (2n - 1), {bytesPerNode} bytes each, {maxDepth} levels for log2 n = {log2Leaves|f1}. The lessons take each idea slowly.',
      ],
    },
  ],
};
