/** Lesson 6: ordered traversal: near child first, the stack, pruning by the closest hit; the two mistakes measured. */
import type { Lesson } from '../types';
import { ray } from './helpers';

const FRONT = ray([0, 4.8, 30], [0, 0, -1]);
const ALONG_Z = ray([0.05, 0, -1.6], [0, 0, 1]);

export const traversal: Lesson = {
  id: 'traversal',
  title: '6. Traversal: near first, the stack, pruning',
  summary: 'Visit the nearer child first, keep the other on a stack, drop what lies beyond the closest hit.',
  base: { scene: 'bunny', mode: 'ray', strategy: 'sah-sweep', ray: FRONT },
  steps: [
    {
      title: 'Which child first?',
      state: { scene: 'flat-2d', ray: ALONG_Z, depth: [0, 1], strategy: 'sah-binned', leafSize: 1 },
      panel: 'boxes',
      narration: ['This ray goes through both children of the root.'],
      question: {
        prompt: 'Which child will the ray visit first? Choose below, or click its box in the picture.',
        choices: [
          {
            label: 'the left child (node 1)',
            correct: (f) => f.firstChild === f.rootLeft,
            node: (f) => f.rootLeft ?? -1,
          },
          {
            label: 'the right child (node {rootRight})',
            correct: (f) => f.firstChild === f.rootRight,
            node: (f) => f.rootRight ?? -1,
          },
        ],
        reveal: [
          'It visits node {firstChild} first, because the ray enters its box earlier; node {secondChild} waits on the stack.',
        ],
        why: 'The nearer box is the likelier to hold the closest hit, and an early hit lets the far box be skipped.',
      },
      highlight: [
        { node: (f) => f.firstChild, label: 'near child: visited first', afterAnswer: true },
        { node: (f) => f.secondChild, label: 'far child: waits on the stack', afterAnswer: true },
      ],
    },
    {
      title: 'The stack is the frontier',
      controls: ['player'],
      highlight: [
        { node: (f) => f.firstChild, label: 'near child' },
        { node: (f) => f.secondChild, label: 'far child' },
      ],
      narration: [
        'When both children are hit, the traversal goes into the nearer one and pushes the other on a small stack: the boxes still to look at.',
        'For this ray the stack never held more than {maxStackDepth} nodes. A tree {maxDepth} levels deep needs at most {maxDepth} entries, so a fixed array is enough: nothing is allocated per ray.',
        'Step through the ray with the player to watch the stack grow and shrink.',
      ],
    },
    {
      title: 'Pruning by the closest hit',
      controls: ['player'],
      highlight: [{ node: (f) => f.biggestBeyondNode, label: 'beyond the hit: {biggestBeyondTriangles} triangles' }],
      narration: [
        'Once a triangle is hit at distance t, any box that starts beyond t can hold only farther hits.',
        {
          text: 'This ray dropped {prunedBeyond} subtrees from the stack for that reason, {trianglesSkippedBeyond} triangles in all.',
          when: (f) => (f.prunedBeyond ?? 0) > 0,
        },
        {
          text: 'This ray found its hit late enough that nothing was dropped for that reason; try another ray.',
          when: (f) => f.prunedBeyond === 0,
        },
      ],
    },
    {
      title: 'Two mistakes, measured',
      panel: 'bars',
      bars: ['boxTests', 'farFirstBoxTests', 'noPruneBoxTests', 'bothVariantsBoxTests'],
      toggles: ['farFirst', 'noClosestHitPruning'],
      controls: ['ray', 'player'],
      highlight: [
        { node: (f) => f.firstChild, label: 'near child' },
        { node: (f) => f.secondChild, label: 'far child' },
      ],
      narration: [
        'Turn the mistakes on and off: the 3D view and the player show the traversal recorded with them, every extra box it tests. This ray: {boxTests} box tests done right, {farFirstBoxTests} with the far child first, {noPruneBoxTests} without closest-hit pruning, {bothVariantsBoxTests} with both. With your toggles: {toggledBoxTests}.',
        'One ray can go either way; over {variantRays} rays from all around: {meanBoxTests|f1} box tests per ray done right, {meanFarFirstBoxTests|f1} far first, {meanNoPruneBoxTests|f1} without pruning, {meanBothBoxTests|f1} with both.',
      ],
    },
  ],
};
