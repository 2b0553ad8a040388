/** Lesson 4: building by median split, level by level, on the flat scene (2D) and then on the bunny. */
import type { Lesson } from '../types';

export const medianSplit: Lesson = {
  id: 'median-split',
  title: '4. Building: the median split',
  summary: 'Split the widest axis at the median centroid, level by level; watch the tree grow.',
  base: { scene: 'flat-2d', mode: 'build', strategy: 'median', leafSize: 1, depth: [0, 0] },
  steps: [
    {
      title: 'Start with one box',
      panel: 'boxes',
      narration: ['Building starts with one box around everything: the root, over all {triangles} triangles.'],
      question: {
        prompt:
          'The median split cuts along the axis where the triangle centres are most spread out. Which axis will the root be split on?',
        choices: [
          { label: 'x (left and right)', correct: (f) => f.rootSplitAxis === 0 },
          { label: 'z (top and bottom in this view)', correct: (f) => f.rootSplitAxis === 2 },
        ],
        reveal: ['It splits on {rootSplitAxis|axis}.'],
        why: 'The scene is wider than tall here: x from {rootMinX|f2} to {rootMaxX|f2}, z from {rootMinZ|f2} to {rootMaxZ|f2}.',
      },
    },
    {
      title: 'Level 1: two halves',
      panel: 'boxes',
      state: { depth: [0, 1] },
      highlight: [
        { node: (f) => f.rootLeft, label: 'left half' },
        { node: (f) => f.rootRight, label: 'right half' },
      ],
      narration: [
        'Sort the triangles by their centre on {rootSplitAxis|axis} and cut at the median: half go left, half go right.',
        'Each child box then shrinks to fit its own triangles, so siblings may overlap or leave a gap.',
      ],
    },
    {
      title: 'Level 2',
      panel: 'boxes',
      state: { depth: [0, 2] },
      narration: ['Each child is split the same way, on its own widest axis: four boxes now.'],
    },
    {
      title: 'Level 3',
      panel: 'boxes',
      state: { depth: [0, 3] },
      narration: ['Eight boxes. The tree beside the picture grows one level per step.'],
    },
    {
      title: 'Down to the leaves',
      panel: 'boxes',
      state: { depth: [0, 8] },
      narration: [
        'Splitting stops when a node holds few enough triangles (here {leafSize}). This tree has {leaves} leaves, {inner} inner nodes and is {maxDepth} levels deep.',
        'log2 of {triangles} is {log2Triangles|f1}: halving at every level gives a depth close to it.',
      ],
    },
    {
      title: 'The same on the bunny',
      state: { scene: 'bunny', leafSize: 4, depth: [0, 5] },
      controls: ['player', 'depth'],
      narration: [
        'On the bunny ({triangles} triangles, leaves of up to {leafSize}) the median build gives {nodes} nodes, {maxDepth} levels deep.',
        'Play the recorded build with the player to watch nodes being split.',
      ],
    },
  ],
};
