/**
 * Lesson 15: the article's FAQ as "check yourself": one prediction per question of the FAQ, each answered from a
 * run on screen (the BVH's tests per ray, leaf references and sibling overlap, SAH vs median, box tests against
 * triangle tests, refit against rebuild, a nearest-point query). Every answer is judged on a count of the run
 * (tests, references, node and triangle visits), which is the same on every run; timings, which move with the
 * machine's load, are shown beside the counts with their spread, never judged.
 */
import type { Facts } from '../facts';
import type { Lesson } from '../types';
import { aboutChoices, rangeChoices, ray } from './helpers';

const FRONT = ray([0, 4.8, 30], [0, 0, -1]);

export const checkYourself: Lesson = {
  id: 'check-yourself',
  title: '15. Check yourself: the FAQ',
  summary: "One prediction per question of the article's FAQ, each answered by a run on screen.",
  base: { scene: 'bunny', mode: 'ray', strategy: 'sah-binned', leafSize: 4, ray: FRONT, depth: [0, 5] },
  steps: [
    {
      title: 'Why O(log n) and not O(n)?',
      narration: ['The bunny has {triangles} triangles; the ray drawn is aimed at it.'],
      question: {
        prompt: 'How many box and triangle tests does this ray take through the BVH, all told?',
        choices: aboutChoices('testsTotal', [40, 400, 4000], 'tests'),
        reveal: [
          '{boxTests} box tests and {triangleTests} triangle tests, {testsTotal} in all, where brute force makes {bruteTests}: {reduction|x} fewer. log2 {triangles} is {log2Triangles|f1}.',
          'A missed box drops its whole subtree in one test. The bound is expected, not guaranteed: a ray grazing many overlapping boxes can still cost O(n).',
        ],
        why: 'Each box the ray misses prunes everything under it, so the work grows with the depth of the tree, about log2 n.',
      },
    },
    {
      title: 'BVH or kd-tree?',
      measure: ['faq', 'overlap'],
      narration: ['A kd-tree splits space: a triangle that straddles a plane is referenced on both sides.'],
      question: {
        prompt: 'In this BVH, how many leaves reference each triangle?',
        choices: [
          { label: 'exactly one', correct: (f: Facts) => f.minLeafRefs === 1 && f.maxLeafRefs === 1 },
          { label: 'one or more: straddlers are in several', correct: (f: Facts) => (f.maxLeafRefs ?? 0) > 1 },
        ],
        reveal: [
          {
            text: 'Every one of the {triangles} triangles is in exactly one leaf: a BVH partitions the objects.',
            when: (f: Facts) => f.minLeafRefs === 1 && f.maxLeafRefs === 1,
          },
          {
            text: 'Triangles are in {minLeafRefs} to {maxLeafRefs} leaves.',
            when: (f: Facts) => !(f.minLeafRefs === 1 && f.maxLeafRefs === 1),
          },
          "The price: sibling boxes may overlap. The root's two children share {rootOverlapPct|pct} of the root box, and {rootBothPct|pct} of {overlapRays} rays descend into both.",
        ],
        why: "A BVH splits the list of triangles, so each lands on one side; its boxes then grow to fit and may overlap. Lesson 13 counts the kd-tree's references.",
      },
    },
    {
      title: 'What does the SAH buy?',
      state: { scene: 'cluster-outlier', ray: null, mode: 'build', strategy: 'sah-sweep' },
      measure: ['speed'],
      narration: [
        'A cluster of objects and one outlier; the same {speedRays} rays through an SAH tree and a median tree.',
      ],
      question: {
        prompt: 'Which tree needs fewer tests per ray here?',
        choices: rangeChoices(
          'testsRatio',
          [0.95, 1.05],
          { above: 'the SAH tree', between: 'about the same', below: 'the median tree' },
          true,
        ),
        reveal: [
          'SAH {sahTestsPerRay|f1} tests per ray, median {medianTestsPerRay|f1} ({testsRatio|f2}x): counted, so the same on every run, and that is what the answer is judged on.',
          'Timed as context: the SAH tree traced {speedRatio|f2}x as fast (median of {speedRounds} rounds side by side, {speedRatioLo|f2}x to {speedRatioHi|f2}x), a figure that moves with the load of the machine.',
        ],
        why: 'The SAH prices a split by the area of each child times its triangles: the chance a ray enters it times the work inside.',
      },
    },
    {
      title: 'Why axis-aligned boxes?',
      measure: ['faq'],
      narration: [
        'Tighter volumes (oriented boxes, k-DOPs) prune more rays but cost more per test and more bytes per node.',
      ],
      question: {
        prompt:
          'The article says a box test is so cheap a ray can afford to visit more boxes. Over {costRays} rays through this tree, how many box tests does a ray make for each triangle test?',
        choices: rangeChoices('boxesPerTriangleTest', [1, 5], {
          below: 'fewer than one: the triangles dominate',
          between: 'one to five',
          above: 'more than five',
        }),
        reveal: [
          '{faqBoxTests|f1} box tests and {faqTriTests|f1} triangle tests per ray: {boxesPerTriangleTest|f1} boxes for each triangle. Counted, so the answer is the same on every run.',
          "Timed side by side as context ({costRounds} rounds, median and range): {nsPerBoxTest|f1} ns per box test ({nsPerBoxTestLo|f1} to {nsPerBoxTestHi|f1}), {nsPerTriangleTest|f1} ns per triangle test ({nsPerTriangleTestLo|f1} to {nsPerTriangleTestHi|f1}); the boxes take {boxTimePct|pct} of the ray's test time.",
          {
            text: 'The two costs are close: most triangles are rejected after the first edge test, so a missed triangle is cheap too. The box wins by what one test stands for: a whole subtree, in 24 bytes.',
            when: (f: Facts) => (f.triOverBoxCost ?? 0) <= 1.5,
          },
        ],
        why: 'Two corners, six multiplies, no square root, no branch: so cheap that visiting several boxes per triangle costs less than a tighter volume would save.',
      },
    },
    {
      title: 'How is a BVH updated when things move?',
      state: { scene: 'drift-apart', mode: 'motion', ray: null, motion: { policy: 'refit', frame: 150 } },
      measure: ['drift'],
      narration: [
        "The bunny's parts drift apart for {driftSeconds|f1} s ({driftFrames} frames); each frame the tree is refitted.",
      ],
      question: {
        prompt: 'Per frame, which does less work: refitting the tree or rebuilding it?',
        choices: [
          { label: 'refitting', correct: (f: Facts) => (f.rebuildOverRefitVisits ?? NaN) > 1 },
          { label: 'rebuilding', correct: (f: Facts) => (f.rebuildOverRefitVisits ?? NaN) < 1 },
        ],
        reveal: [
          'Counted on this tree (the same on every run, and what the answer is judged on): a refit reads {driftRefitVisits} triangles and child boxes, once each; a rebuild passes over every triangle at each level above it, {driftRebuildVisits} triangle visits at least ({rebuildOverRefitVisits|f1}x).',
          'Timed as context: a refit took {driftRefitMs|f2} ms (median of {driftFrames} frames, {driftRefitMsLo|f2} to {driftRefitMsHi|f2}), a rebuild {driftRebuildMs|f1} ms (median of {driftRounds}, {driftRebuildMsLo|f1} to {driftRebuildMsHi|f1}).',
          'But refit keeps the topology: after the drift the quality ratio is {driftQuality|f2} and a ray needs {driftBoxEnd|f1} box tests instead of {driftBoxRebuilt|f1} in a rebuilt tree. Engines refit most frames and rebuild when quality drifts (lessons 8 and 12).',
        ],
        why: 'Refit walks the nodes once, bottom-up (O(n), and parallel); a rebuild sorts and splits again (O(n log n)).',
      },
    },
    {
      title: 'Only for ray tracing?',
      state: { mode: 'build', ray: null },
      measure: ['faq'],
      narration: [
        'The same tree answers other questions: here, which triangle is nearest to a point, for {nearestPoints} seeded points around the bunny.',
      ],
      question: {
        prompt: 'To find the nearest of {triangles} triangles to a point, how many triangles does the BVH test?',
        choices: aboutChoices('nearestTriTests', [30, 300, 3000], 'triangles'),
        reveal: [
          '{nearestTriTests|f1} triangles and {nearestBoxTests|f1} boxes per query, out of {triangles} triangles: a box farther than the nearest triangle so far is skipped, just as a ray skips a box beyond its closest hit.',
          'Broad-phase collision, frustum culling and range queries prune the same way (lesson 14).',
        ],
        why: 'Any query that can bound its answer by a box (distance, overlap, visibility) prunes subtrees the way a ray does.',
      },
    },
  ],
};
