/**
 * Lesson 9: LBVH, the linear BVH: Morton codes of the centroids (the Z curve drawn through them on the flat scene),
 * the sorted order, the split at the highest differing bit, and the build against binned SAH on the bunny: its work
 * counted (judged) and timed (shown beside it), with both trees' SAH cost and tests per ray (the article's "Variants
 * worth knowing": LBVH).
 */
import type { Lesson } from '../types';
import { rangeChoices } from './helpers';

export const lbvhLesson: Lesson = {
  id: 'lbvh',
  title: '9. LBVH: sort along a curve',
  summary: 'Morton codes, the Z curve, the split on the highest differing bit; its build time and tree cost, measured.',
  base: { scene: 'flat-2d', mode: 'build', strategy: 'lbvh', leafSize: 1, depth: [0, 0] },
  steps: [
    {
      title: 'A code for every centroid',
      panel: 'morton',
      narration: [
        'LBVH scores no planes at all. It puts the {mortonPoints} triangle centres on a {mortonCells} x {mortonCells} grid over their bounds and gives each one a code: the bits of its cell column and row, interleaved (x first in each pair).',
        'Sorting by that code visits the centres along the Z-shaped Morton curve drawn here, numbered in sorted order: neighbours on the curve are neighbours in space.',
        'The sort is the whole build: a radix sort is O(n), and the tree is read off the sorted codes.',
      ],
    },
    {
      title: 'Where does the root split?',
      panel: 'morton',
      narration: [
        'The root splits the sorted list where the highest bit that differs between its first and last code turns from 0 to 1. Here that is bit {mortonRootBit} (bits count from 0 at the right).',
      ],
      question: {
        prompt: 'Bit {mortonRootBit} is the top bit of which coordinate?',
        choices: [
          { label: 'x: the cut is a vertical line', correct: (f) => f.mortonRootAxis === 0 },
          { label: 'z: the cut is a horizontal line', correct: (f) => f.mortonRootAxis === 2 },
        ],
        reveal: [
          {
            text: 'It is the top bit of x: 0 in the left half of the grid, 1 in the right half. The root cuts at x = {mortonRootCut|f2}: {mortonRootLeft} triangles before the cut, {mortonRootRight} after.',
            when: (f) => f.mortonRootAxis === 0,
          },
          {
            text: 'It is the top bit of z: the root cuts at z = {mortonRootCut|f2}: {mortonRootLeft} triangles before the cut, {mortonRootRight} after.',
            when: (f) => f.mortonRootAxis === 2,
          },
        ],
        why: 'Interleaving puts the top bit of x first, so when the codes span the whole grid the first cut halves it in x; the next bit halves each half in z, and so on.',
        hidesPanel: true,
      },
    },
    {
      title: 'Every level the same way',
      panel: 'morton',
      state: { depth: [0, 1] },
      controls: ['depth'],
      narration: [
        'Each node splits its own range of the sorted list the same way, at the highest bit where its first and last codes differ. The cuts alternate x and z and halve grid cells, not triangle counts: a lopsided node stays lopsided.',
        'All {mortonSplits} splits give a tree of {nodes} nodes, {maxDepth} levels below the root.',
        {
          text: '{mortonEqualSplits} ranges held one code only (centres in the same cell): those are split in the middle of the list.',
          when: (f) => (f.mortonEqualSplits ?? 0) > 0,
        },
      ],
      task: {
        prompt: 'Show every level of splits (the depth filter, or Show me).',
        done: (f, s) => f.mortonDepth !== undefined && s.depth[1] >= f.mortonDepth - 1,
        hint: 'Raise the upper end of the depth filter until no new dashed cut appears.',
        hintAfter: 20,
        showMe: () => ({ depth: [0, 12] }),
        praise: [
          '{mortonSplits} cuts in all. Each node needs only its first and last code, which is why a GPU can build every node at once (Karras 2012).',
        ],
      },
    },
    {
      title: 'Build time: LBVH against binned SAH',
      state: { scene: 'bunny', strategy: 'lbvh', leafSize: 4, depth: [0, 4] },
      panel: 'bars',
      bars: ['lbvhBuildMs', 'binnedBuildMs'],
      measure: ['lbvh'],
      narration: [
        'On the bunny ({triangles} triangles) both builders run here, in this browser, {lbvhRounds} rounds each, side by side.',
      ],
      question: {
        prompt:
          'Count the work of each build on the bunny: every triangle read in every pass, every bin or bucket swept. How much less work is the LBVH build than binned SAH (16 bins)?',
        choices: rangeChoices('lbvhWorkRatio', [1, 3], {
          below: 'no less',
          between: 'up to 3 times less',
          above: 'more than 3 times less',
        }),
        reveal: [
          'Counted from the two trees built here: LBVH {lbvhBuildWork} steps, binned SAH {binnedBuildWork} ({lbvhWorkRatio|x} as many). A count is the same on every run, and that is what the answer is judged on.',
          'Timed as context, {lbvhRounds} rounds side by side: LBVH {lbvhBuildMs|f2} ms (median; {lbvhBuildLo|f2} to {lbvhBuildHi|f2}), binned SAH {binnedBuildMs|f1} ms ({binnedBuildLo|f1} to {binnedBuildHi|f1}): {lbvhBuildSpeedup|x} as fast ({lbvhBuildSpeedupLo|f1}x to {lbvhBuildSpeedupHi|f1}x round by round), a figure that moves with the load of the machine. The count predicts its order, not its exact value: a binning step computes a bin and grows its box, dearer than a radix step.',
        ],
        why: 'LBVH sorts once (three radix passes) and reads the tree off the codes; binned SAH passes over every triangle again at every level, binning it on three axes and partitioning it.',
        hidesPanel: true,
      },
    },
    {
      title: 'What the speed costs',
      state: { scene: 'bunny', strategy: 'lbvh', leafSize: 4, depth: [0, 4] },
      panel: 'bars',
      bars: ['lbvhTestsPerRay', 'binnedTestsPerRay'],
      measure: ['lbvh'],
      narration: [
        'The cuts follow the grid, not the triangles, so the boxes are looser: the LBVH tree costs {lbvhSah|f2} by the SAH, the binned SAH tree {binnedSah|f2} ({lbvhSahLoss|f1}% more).',
      ],
      question: {
        prompt:
          'Tracing the same {lbvhTestRays} seeded rays through both trees: how many more box + triangle tests per ray does the LBVH tree need?',
        choices: rangeChoices('lbvhTestsRatio', [1.05, 1.5], {
          below: 'under 5% more (or fewer)',
          between: '5% to 50% more',
          above: 'over 50% more',
        }),
        reveal: ['LBVH: {lbvhTestsPerRay|f1} tests per ray; binned SAH: {binnedTestsPerRay|f1} ({lbvhTestsRatio|x}).'],
        why: 'Somewhat lower quality for a much faster build: LBVH suits trees rebuilt every frame or built on the GPU; SAH suits trees traced many times.',
        hidesPanel: true,
      },
    },
  ],
};
