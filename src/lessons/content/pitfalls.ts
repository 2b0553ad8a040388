/**
 * Lesson 8: the article's "common bugs and edge cases", each shown failing and then fixed on a scene built to
 * expose it, both numbers measured live by the TS core on the scene on screen (measure-pitfalls.ts): unpadded
 * boxes and Moller-Trumbore at shared edges, pruning and order (lesson 6), coincident centroids, overlapping
 * siblings, recursion vs a fixed stack, and refitting forever (last). The page builds and records the failing
 * variant itself (app state unpaddedBoxes, triangle, coincidentFallback, farFirst, noClosestHitPruning, the
 * motion policy), so the 3D view, the tree view and the player show the failure, not only the narration.
 */
import type { TriangleTest } from '../../core/types';
import type { Lesson, LessonStep, MotionStepState, StepState } from '../types';
import { ray } from './helpers';

/**
 * Rays aimed exactly at a ridge of the corrugated sheet (rays of edgeAimedRays, copied to the last bit): the
 * first is lost by the unpadded slab test, the second by Moller-Trumbore. The lesson measures what they do.
 */
const GRAZE = ray(
  [-0.5117849727399426, 0.8564934540939497, -1.3003368988315864],
  [0.3344757427699643, -0.5908986140442061, 0.8576715554580125],
);
const SEAM = ray(
  [0.6145149901961001, 1.136955998135699, 0.0783014390167085],
  [-0.4909912929390582, -0.9737515069972407, 0.08585595204343521],
);
const FRONT = ray([0, 4.8, 30], [0, 0, -1]);
/**
 * The seeded ray (measure.ts sampleRays(tree, 1000, 5), number 377) that needs the deepest stack of the 1,000 on the
 * bunny's binned SAH tree, 4 per leaf: the stack step draws the worst case it talks about.
 */
const DEEPEST = ray(
  [-5.1365180496705065, -6.449695549446332, 9.777837157976476],
  [3.495101886382015, 8.670889359632621, -8.946467618621268],
);
/** The seam ray traced with one triangle test, beside the leak counts of both (the failing and the fixed step). */
const seamStep = (triangle: TriangleTest): Pick<LessonStep, 'state' | 'measure' | 'panel' | 'bars'> => ({
  state: { ray: SEAM, triangle },
  measure: ['edges'],
  panel: 'bars',
  bars: ['mollerLeaks', 'watertightLeaks'],
});
/** The fan's median build, with or without the coincident-centroid fallback, boxes drawn at `depth`. */
const fan = (coincidentFallback: boolean, depth: [number, number]): StepState => ({
  scene: 'centroid-fan',
  mode: 'build',
  strategy: 'median',
  leafSize: 2,
  ray: null,
  depth,
  coincidentFallback,
});
/** The frame of the drift-apart scene the last steps show: 5 s in (30 frames a second). */
const DRIFT_FRAME = 150;
/** The drift-apart scene paused on a frame under a policy (its tree: binned SAH, 4 triangles a leaf). */
const drifted = (motion: MotionStepState): StepState => ({
  scene: 'drift-apart',
  mode: 'motion',
  strategy: 'sah-binned',
  leafSize: 4,
  ray: null,
  depth: [0, 5],
  motion,
});

export const pitfalls: Lesson = {
  id: 'pitfalls',
  title: '8. Pitfalls, failing then fixed',
  summary: "The article's seven common bugs, each made to fail on a scene built for it, then fixed: measured here.",
  base: { scene: 'shared-edges', mode: 'ray', strategy: 'sah-binned', leafSize: 1, ray: GRAZE, depth: [6, 6] },
  steps: [
    {
      title: 'Boxes that hug their triangles',
      state: { unpaddedBoxes: true },
      measure: ['edges'],
      narration: [
        'Each ridge of this sheet is an edge shared by two triangles, and it lies exactly on an edge of both their leaf boxes: with {leafSize} triangle per leaf, each box hugs its triangle with no room to spare.',
        'The ray drawn is aimed exactly at a ridge: it must hit the sheet, at the ridge or before it. It was traced here with the slab test exactly as the article prints it, no padding: play it to watch its boxes.',
      ],
      question: {
        prompt:
          '{edgeRays} rays are aimed exactly at the shared edges of this mesh. With the slab test exactly as the article prints it (no padding), how many get through the sheet?',
        choices: [
          { label: 'none: a ray that hits a triangle is inside its box', correct: (f) => f.unpaddedLeaks === 0 },
          {
            label: 'a few in a hundred',
            correct: (f) => (f.unpaddedLeakPct ?? 0) > 0 && (f.unpaddedLeakPct ?? 0) <= 10,
          },
          { label: 'more than one in ten', correct: (f) => (f.unpaddedLeakPct ?? 0) > 10 },
        ],
        reveal: [
          '{unpaddedLeaks} of {edgeRays} rays ({unpaddedLeakPct|pct}) found no hit, or a hit behind the sheet.',
          {
            text: 'The ray drawn is one of them: with unpadded boxes it hits nothing ({boxTests} box tests, {triangleTests} triangle tests), and goes on through the sheet.',
            when: (f) => f.hit === 0,
          },
        ],
        why: 'At a box edge the ray enters one slab exactly where it leaves another; rounding puts the entry a hair after the exit, and "tMax <= tMin" calls it a miss.',
      },
    },
    {
      title: 'Fixed: the padded box',
      measure: ['edges'],
      panel: 'bars',
      bars: ['unpaddedLeaks', 'paddedLeaks'],
      narration: [
        'The core tests every box as if grown by 2^-40 of the scene size on each side, and widens the far distance by 1 + 2 gamma(3) (Ize 2013): the box can never exclude a point of its triangle.',
        "The same {edgeRays} rays: {unpaddedLeaks} lost with the article's test, {paddedLeaks} with the padded one.",
        {
          text: 'The same ray, traced with the padded boxes, hits triangle {hitPrim} at t = {hitT|f2}, as it should.',
          when: (f) => f.hit === 1,
        },
      ],
    },
    {
      title: 'Moller-Trumbore vs watertight',
      ...seamStep('moller'),
      narration: [
        'Now the boxes are padded, and the triangle test is on trial: the same rays aimed at shared edges. The ray drawn, aimed at a shared edge, was traced with Moller-Trumbore.',
      ],
      question: {
        prompt: 'Which triangle test lets rays slip between two triangles that share an edge?',
        hidesPanel: true,
        choices: [
          { label: 'Moller-Trumbore', correct: (f) => (f.mollerLeaks ?? 0) > (f.watertightLeaks ?? 0) },
          { label: 'the watertight test', correct: (f) => (f.watertightLeaks ?? 0) > (f.mollerLeaks ?? 0) },
          { label: 'neither', correct: (f) => f.mollerLeaks === f.watertightLeaks },
        ],
        reveal: [
          'Moller-Trumbore let {mollerLeaks} of {edgeRays} rays through ({mollerLeakPct|pct}); the watertight test {watertightLeaks}.',
          {
            text: 'The ray drawn is one of the leaks: it tested {triangleTests} triangles and hit none.',
            when: (f) => f.hit === 0,
          },
        ],
        why: 'Moller-Trumbore rounds each triangle\'s edge test on its own, so both neighbours can say "outside"; the watertight test (Woop et al. 2013) computes the shared edge the same way for both.',
      },
    },
    {
      title: 'Fixed: the watertight test',
      ...seamStep('watertight'),
      narration: [
        "The watertight test shears the triangle into the ray's frame and computes each edge function once per edge, the same for both triangles that share it: a point on the edge is inside one of them, never neither.",
        'Over the {edgeRays} rays: {mollerLeaks} leaks with Moller-Trumbore, {watertightLeaks} with the watertight test.',
        {
          text: 'The same ray, traced with the watertight test, hits triangle {hitPrim} at t = {hitT|f2}.',
          when: (f) => f.hit === 1,
        },
      ],
    },
    {
      title: 'No pruning, far child first (lesson 6)',
      state: {
        scene: 'bunny',
        ray: FRONT,
        strategy: 'sah-binned',
        leafSize: 4,
        depth: [0, 5],
        farFirst: true,
        noClosestHitPruning: true,
      },
      toggles: ['farFirst', 'noClosestHitPruning'],
      panel: 'bars',
      bars: ['boxTests', 'farFirstBoxTests', 'noPruneBoxTests', 'bothVariantsBoxTests'],
      controls: ['ray'],
      narration: [
        'Lesson 6 ("Two mistakes, measured") made these two fail and fixed them; here they are again on the bunny, with a binned SAH tree. The ray drawn was recorded with both mistakes: untick them to fix it, and play it again.',
        'This ray: {boxTests} box tests near first with pruning, {farFirstBoxTests} far first, {noPruneBoxTests} without closest-hit pruning, {bothVariantsBoxTests} with both. With your toggles: {toggledBoxTests}.',
        'Over {variantRays} rays: {meanBoxTests|f1} per ray done right, {meanFarFirstBoxTests|f1} far first, {meanNoPruneBoxTests|f1} without pruning, {meanBothBoxTests|f1} with both.',
      ],
    },
    {
      title: 'Coincident centroids: the split that cannot split',
      state: fan(false, [0, 0]),
      measure: ['fan'],
      panel: 'bars',
      bars: ['noFallbackDepth', 'noFallbackLargestLeaf', 'noFallbackTriTests'],
      narration: [
        'These {triangles} triangles share one centroid. A builder that partitions by centroid value puts every one of them on the same side: there is no split to make.',
        'The tree on screen was built by the median builder with its fallback switched off: {nodes} node, {leaves} leaf. Play the build to watch it give up.',
      ],
      question: {
        prompt: 'Without a fallback for that case, what does the median builder make of these {triangles} triangles?',
        hidesPanel: true,
        choices: [
          {
            label: 'one leaf holding all of them',
            correct: (f) => f.noFallbackDepth === 0 && f.noFallbackLargestLeaf === f.triangles,
          },
          {
            label: 'a balanced tree of small leaves',
            correct: (f) => (f.noFallbackLargestLeaf ?? 0) <= (f.leafSize ?? 0),
          },
          {
            label: 'a chain, one triangle split off per level',
            correct: (f) => (f.noFallbackDepth ?? 0) >= (f.triangles ?? 0) / 2,
          },
        ],
        reveal: [
          'Depth {noFallbackDepth}, one leaf of {noFallbackLargestLeaf} triangles: every ray that reaches it tests all {noFallbackTriTests|f1} triangles. That is O(n) per ray: brute force with one box in front.',
        ],
        why: 'With every centroid on one point, the median and the split plane are that point: no centroid lies on either side of it.',
      },
    },
    {
      title: 'Fixed: split by triangle index',
      state: fan(true, [0, 4]),
      measure: ['fan'],
      panel: 'bars',
      bars: ['noFallbackTriTests', 'fallbackTriTests', 'noFallbackBoxTests', 'fallbackBoxTests'],
      controls: ['depth'],
      narration: [
        "The core's fallback: when all centroids of a node coincide, split its triangles by index, half and half (an object median). The tree on screen is that tree: {nodes} nodes, {leaves} leaves, {maxDepth} levels below the root.",
        'Depth {noFallbackDepth} became {fallbackDepth}, the largest leaf {noFallbackLargestLeaf} triangles became {fallbackLargestLeaf}; over {fanRays} rays, triangle tests per ray fell from {noFallbackTriTests|f1} to {fallbackTriTests|f1}, box tests rose from {noFallbackBoxTests|f1} to {fallbackBoxTests|f1}.',
        {
          text: 'In all, {fallbackTests|f1} tests per ray instead of {noFallbackTests|f1}: the fallback bounds the depth and the leaves, but these triangles all pass through one point, so every box of the tree contains it and overlaps every other; no partition of the objects can separate them (a spatial split, which clips triangles, could).',
          when: (f) => (f.fallbackTests ?? 0) >= (f.noFallbackTests ?? 0),
        },
        {
          text: 'In all, {fallbackTests|f1} tests per ray instead of {noFallbackTests|f1}.',
          when: (f) => (f.fallbackTests ?? 0) < (f.noFallbackTests ?? 0),
        },
      ],
    },
    {
      title: 'Overlapping siblings',
      state: { scene: 'overlap-bars', mode: 'build', strategy: 'median', leafSize: 1, ray: null, depth: [1, 1] },
      measure: ['overlap'],
      panel: 'boxes',
      narration: [
        'Sixteen bars, staggered: their centres spread wider along x than along z, so the median split cuts along x, straight through them.',
      ],
      question: {
        prompt: 'How much of the root box do its two children (drawn) share?',
        choices: [
          { label: 'nothing: siblings never overlap', correct: (f) => f.rootOverlapPct === 0 },
          {
            label: 'a sliver, under a tenth',
            correct: (f) => (f.rootOverlapPct ?? 0) > 0 && (f.rootOverlapPct ?? 0) < 10,
          },
          { label: 'a tenth or more', correct: (f) => (f.rootOverlapPct ?? 0) >= 10 },
        ],
        reveal: [
          'They share {rootOverlapPct|pct} of the root box (shaded). {rootBothPct|pct} of {overlapRays} rays descend into both children; a ray descends both children at {bothPerRay|f2} nodes on average, {overlapBoxTests|f1} box tests per ray.',
        ],
        why: 'Every bar is longer than the gap between centres, so each half of the split still spans almost the whole width.',
      },
    },
    {
      title: 'Fixed: the SAH splits between them',
      state: { scene: 'overlap-bars', mode: 'build', strategy: 'sah-sweep', leafSize: 1, ray: null, depth: [1, 1] },
      measure: ['overlap'],
      panel: 'boxes',
      controls: ['depth'],
      narration: [
        "The SAH prices the cut along z too, and a cut between two rows of bars makes two small boxes: the root's children share {rootOverlapPct|pct} of it.",
        'Over the same {overlapRays} rays: {rootBothPct|pct} descend into both children of the root, {bothPerRay|f2} nodes per ray where a ray descends both, {overlapBoxTests|f1} box tests per ray.',
        'Overlap is the symptom to look for: {overlappingNodes} inner nodes of this tree have overlapping children, {meanOverlapPct|pct} of the parent on average.',
      ],
    },
    {
      title: 'Recursion vs a fixed stack',
      state: { scene: 'bunny', strategy: 'sah-binned', leafSize: 4, ray: DEEPEST, depth: [0, 5] },
      measure: ['stack'],
      panel: 'bars',
      bars: ['stackMeanNeeded', 'stackMaxNeeded', 'stackBound'],
      controls: ['player'],
      narration: [
        'A GPU thread has no real call stack: a recursive traversal crashes or serializes there. The fix is the loop of lesson 6 with a fixed-size array for the pending nodes.',
        {
          text: 'The ray drawn is, of the {stackRays} rays measured here, the one that needs the deepest stack, walked that way: step through it and watch the stack (the tree view marks its entries) grow to {maxStackDepth} pending nodes.',
          when: (f) => f.maxStackDepth === f.stackMaxNeeded,
        },
        {
          text: 'The ray drawn is walked that way: step through it and watch the stack (the tree view marks its entries); it never holds more than {maxStackDepth} pending nodes.',
          when: (f) => f.maxStackDepth !== f.stackMaxNeeded,
        },
      ],
      question: {
        prompt:
          'How many entries must a fixed stack hold so that no ray can overflow it, on this tree of {nodes} nodes?',
        hidesPanel: true,
        choices: [
          { label: 'one per node ({nodes})', correct: (f) => (f.stackMaxNeeded ?? 0) > (f.stackBound ?? 0) * 2 },
          {
            label: 'one per level of the tree ({stackBound})',
            correct: (f) => (f.stackMaxNeeded ?? Infinity) <= (f.stackBound ?? 0),
          },
        ],
        reveal: [
          'Over {stackRays} rays the stack never held more than {stackMaxNeeded} entries ({stackMeanNeeded|f1} on average): at most one pending sibling per level, so {stackBound} entries (the depth) always suffice.',
          'A recursive traversal would have nested {recursionMaxCalls} calls deep for the deepest of those rays, each call a stack frame instead of one array entry.',
        ],
        why: 'The traversal pushes only the other child of a node it goes into, and a path down the tree has as many nodes as the tree has levels.',
      },
    },
    {
      title: 'Refitting forever',
      state: drifted({ policy: 'refit', frame: DRIFT_FRAME }),
      measure: ['drift'],
      panel: 'bars',
      bars: ['driftBoxStart', 'driftBoxEnd', 'driftBoxRebuilt'],
      narration: [
        'The bunny in 24 parts drifting apart, under "always refit": {driftSeconds|f1} s in (frame {driftFrames}), the tree still has the topology it was built with; each refit only grew its boxes to fit.',
      ],
      question: {
        prompt:
          'After {driftSeconds|f1} s of refitting only, how many box tests does a ray need, compared with the start?',
        hidesPanel: true,
        choices: [
          { label: 'about the same', correct: (f) => (f.driftBoxEnd ?? 0) < 1.25 * (f.driftBoxStart ?? 0) },
          {
            label: 'up by a quarter to double',
            correct: (f) =>
              (f.driftBoxEnd ?? 0) >= 1.25 * (f.driftBoxStart ?? 0) &&
              (f.driftBoxEnd ?? 0) < 2 * (f.driftBoxStart ?? 0),
          },
          { label: 'more than double', correct: (f) => (f.driftBoxEnd ?? 0) >= 2 * (f.driftBoxStart ?? 0) },
        ],
        reveal: [
          '{driftBoxStart|f1} box tests per ray at the start, {driftBoxEnd|f1} now; the quality ratio (SAH cost against the last build) is {driftQuality|f2}: the swollen, overlapping boxes on screen.',
          'A rebuild of this frame would need {driftBoxRebuilt|f1} box tests per ray; it costs {driftRebuildMs|f1} ms against {driftRefitMs|f2} ms per refit.',
        ],
        why: 'Refit keeps which triangles share a box; when the parts fly apart, each box stretches over the empty space between them, and siblings overlap more and more.',
      },
    },
    {
      title: 'Fixed: rebuild past a threshold',
      state: drifted({ policy: 'threshold', frame: DRIFT_FRAME, threshold: 1.3 }),
      measure: ['drift'],
      panel: 'bars',
      bars: ['driftBoxEnd', 'driftPolicyBoxTests'],
      narration: [
        'The fix: refit every frame, and rebuild when the quality ratio passes {driftThreshold|f2}. The same {driftFrames} frames replayed under that policy:',
        {
          text: 'it rebuilt {driftRebuilds} times, first after {driftFirstRebuildSecond|f2} s; now the quality ratio is {driftPolicyQuality|f2} and a ray needs {driftPolicyBoxTests|f1} box tests, against {driftBoxEnd|f1} refitting forever.',
          when: (f) => (f.driftRebuilds ?? 0) > 0,
        },
        {
          text: 'the quality never passed the threshold, so it never rebuilt: {driftPolicyBoxTests|f1} box tests per ray.',
          when: (f) => f.driftRebuilds === 0,
        },
        'Play the scene, or pick another policy, in the Motion panel.',
      ],
    },
  ],
};
