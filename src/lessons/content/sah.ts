/** Lesson 5: the surface area heuristic: the cost of a plane, the curve, the minimum, leaves, bins, and timings. */
import type { Lesson } from '../types';

export const sahLesson: Lesson = {
  id: 'sah',
  title: '5. The surface area heuristic',
  summary: 'Score every plane; take the cheapest; stop when splitting does not pay; sweep and bins, timed.',
  base: { scene: 'cluster-outlier', mode: 'build', strategy: 'sah-sweep', leafSize: 4, depth: [0, 2] },
  steps: [
    {
      title: 'The cost of a plane',
      panel: 'sah',
      narration: [
        'A random ray hits a box with a chance roughly proportional to its surface area. So a split is scored by: cost = 1 + (area of left / area of parent) x triangles left + (area of right / area of parent) x triangles right.',
        'Not splitting at all, a leaf here would cost {sahLeafCost} (every triangle tested).',
      ],
    },
    {
      title: 'Where will SAH cut?',
      panel: 'sah',
      narration: ['This scene is a tight cluster of objects and one far outlier.'],
      question: {
        prompt: 'Where will the cheapest plane be?',
        choices: [
          {
            label: 'in the middle, half the triangles each side',
            correct: (f) => Math.abs((f.sahBestIndex ?? 0) - (f.triangles ?? 0) / 2) <= (f.triangles ?? 0) / 8,
          },
          {
            label: 'next to the outlier, cutting off the empty gap',
            correct: (f) => Math.abs((f.sahBestIndex ?? 0) - (f.triangles ?? 0) / 2) > (f.triangles ?? 0) / 8,
          },
        ],
        reveal: [
          'The cheapest plane puts {sahBestIndex} of {triangles} triangles on one side, at cost {sahBestCost|f2}; the median plane would cost {sahMedianCost|f2}.',
        ],
        why: 'Cutting the outlier off leaves a small box around the cluster, and few rays enter the big empty gap.',
        hidesPanel: true,
      },
    },
    {
      title: 'The whole curve',
      panel: 'sah',
      highlight: [
        { node: (f) => f.rootLeft, label: 'left of the cheapest plane' },
        { node: (f) => f.rootRight, label: 'right of it' },
      ],
      narration: [
        'The chart scores all {sahCandidates} planes between neighbouring centres along {sahAxis|axis}; the builder takes the minimum ({sahBestCost|f2}).',
        'Since the minimum is below the leaf cost ({sahLeafCost}), the root is split.',
      ],
    },
    {
      title: 'When splitting does not pay',
      panel: 'sah',
      narration: [
        'Further down, a small node can cost less as a leaf than split: the builder then stops.',
        'In this tree {keptLeaves} leaves hold more than one triangle for that reason; one with {keptLeafCount} triangles costs {keptLeafCost|f2} as a leaf against {keptLeafSplitCost|f2} for its best split.',
      ],
    },
    {
      title: 'Bins: the same chart, fewer planes',
      panel: 'sah',
      narration: [
        'Binning drops the centres into a few buckets and scores only the bucket boundaries.',
        'The cheapest plane with 16 bins costs {sahBin16Cost|f2}, with 8 bins {sahBin8Cost|f2}, against {sahBestCost|f2} for the exact sweep over all planes.',
      ],
    },
    {
      title: 'Naive, sorted, binned: measured',
      state: { scene: 'bunny', depth: [0, 4] },
      panel: 'bars',
      bars: ['naiveRootMs', 'sweepRootMs', 'bin16RootMs', 'bin8RootMs'],
      measure: ['builds'],
      narration: [
        'The root split of the bunny ({triangles} triangles, one axis), timed here: recomputing both boxes for every plane (O(n^2)) took {naiveRootMs|f1} ms; one sorted sweep with running boxes {sweepRootMs|f2} ms, {naiveOverSweep|x} faster; 16 bins {bin16RootMs|f2} ms; 8 bins {bin8RootMs|f2} ms.',
        'Whole trees: sweep {sweepBuildMs|f1} ms for SAH cost {sweepSah|f2}; 16 bins {bin16BuildMs|f1} ms, cost {bin16Sah|f2}; 8 bins {bin8BuildMs|f1} ms, cost {bin8Sah|f2} ({bin8Loss|f1}% above the sweep); median {medianBuildMs|f1} ms, cost {medianSah|f2}.',
      ],
    },
  ],
};
