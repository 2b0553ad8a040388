/**
 * Lesson 15: the article's FAQ as "check yourself": one prediction per question of the FAQ, each answered from a
 * run on screen (the BVH's tests per ray, leaf references and sibling overlap, SAH vs median, the cost of a box
 * test against a triangle test, refit against rebuild, a nearest-point query).
 */
import type { Facts } from '../facts';
import type { Lesson } from '../types';
import { aboutChoices, ratio, ray } from './helpers';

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
        choices: [
          { label: 'the SAH tree', correct: (f: Facts) => (f.testsRatio ?? 0) > 1.05 },
          {
            label: 'about the same',
            correct: (f: Facts) => (f.testsRatio ?? 0) >= 0.95 && (f.testsRatio ?? 0) <= 1.05,
          },
          { label: 'the median tree', correct: (f: Facts) => (f.testsRatio ?? 0) < 0.95 },
        ],
        reveal: [
          'SAH {sahTestsPerRay|f1} tests per ray, median {medianTestsPerRay|f1} ({testsRatio|f2}x); timed, the SAH tree traced {speedRatio|f2}x as fast ({speedRounds} rounds, {speedRatioLo|f2}x to {speedRatioHi|f2}x).',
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
          'In this browser, which costs more per test: a ray against a box (the slab test) or against a triangle?',
        choices: [
          { label: 'the triangle test', correct: (f: Facts) => (f.triOverBoxCost ?? 0) > 1.2 },
          {
            label: 'about the same',
            correct: (f: Facts) => (f.triOverBoxCost ?? 0) >= 1 / 1.2 && (f.triOverBoxCost ?? 0) <= 1.2,
          },
          { label: 'the box test', correct: (f: Facts) => (f.triOverBoxCost ?? 0) < 1 / 1.2 },
        ],
        reveal: [
          'Measured side by side on the same rays: {nsPerBoxTest|f1} ns per box test, {nsPerTriangleTest|f1} ns per triangle test ({triOverBoxCost|f2}x).',
          {
            text: 'Close: most triangles are rejected after the first edge test, so a missed triangle is cheap too. The box wins by what one test stands for: a whole subtree, in 24 bytes.',
            when: (f: Facts) => (f.triOverBoxCost ?? 0) <= 1.5,
          },
        ],
        why: 'Two corners, six multiplies, no square root, no branch: so cheap that visiting a few more boxes costs less than a tighter volume would save.',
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
        prompt: 'Per frame, which is cheaper: refitting the tree or rebuilding it?',
        choices: [
          { label: 'refitting', correct: (f: Facts) => ratio(f.driftRefitMs, f.driftRebuildMs) < 1 },
          { label: 'rebuilding', correct: (f: Facts) => ratio(f.driftRefitMs, f.driftRebuildMs) >= 1 },
        ],
        reveal: [
          'A refit took {driftRefitMs|f2} ms (median of {driftFrames} frames), a rebuild {driftRebuildMs|f1} ms.',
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
