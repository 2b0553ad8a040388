/**
 * Lesson 12: refit + rebuild on the breathing bunny: refit timed against a rebuild, the quality ratio climbing under
 * "always refit", parts drifting apart (the boxes balloon: tests per ray against a fresh build), and the threshold
 * policy's rebuilds and cost per frame. Every figure is measured in the lessons worker with the core, on the scene's
 * mesh under the motion effect's own motions; the motion panel beside it runs the same policies live.
 */
import type { Lesson } from '../types';

export const refitRebuild: Lesson = {
  id: 'refit-rebuild',
  title: '12. Moving meshes: refit or rebuild',
  summary: 'Refit is O(n) and keeps the tree; quality drifts as things move; rebuild past a threshold. Measured.',
  base: { scene: 'bunny-breathing', mode: 'motion' },
  steps: [
    {
      title: 'Refit: same tree, new boxes',
      narration: [
        'When vertices move but the triangles stay the same, refit keeps the tree as it is and recomputes every box from its children, bottom-up: one O(n) pass, and every node of a level can be done in parallel.',
      ],
      question: {
        prompt:
          'How much longer than one refit does a full rebuild (binned SAH) of the {triangles}-triangle bunny take?',
        choices: [
          { label: 'under 10 times as long', correct: (f) => (f.rebuildOverRefit ?? 0) < 10 },
          {
            label: '10 to 100 times as long',
            correct: (f) => (f.rebuildOverRefit ?? 0) >= 10 && (f.rebuildOverRefit ?? 0) <= 100,
          },
          { label: 'over 100 times as long', correct: (f) => (f.rebuildOverRefit ?? 0) > 100 },
        ],
        reveal: [
          'Measured here: a refit takes {refitMs|f2} ms (median over {motionFrames} frames), a rebuild {rebuildMs|f1} ms: {rebuildOverRefit|x} as long.',
        ],
        why: 'A refit touches each node once; a build sorts or bins the triangles at every level (O(n log n)).',
      },
    },
    {
      title: 'Refit forever: the quality drifts',
      narration: [
        'Refit cannot regroup triangles: the grouping made for the rest pose is kept however the mesh bends. The motion panel charts the quality ratio, the tree’s SAH cost over its cost when it was built; press Play and choose “Always refit (never rebuild)” to watch it.',
      ],
      question: {
        prompt:
          'Refitting every frame for {motionSeconds|f1} s of this twisting and breathing, how high does the quality ratio get?',
        choices: [
          { label: 'below 1.1: refit keeps the tree good', correct: (f) => (f.refitWorstRatio ?? 0) < 1.1 },
          {
            label: 'between 1.1 and 2',
            correct: (f) => (f.refitWorstRatio ?? 0) >= 1.1 && (f.refitWorstRatio ?? 0) <= 2,
          },
          { label: 'above 2', correct: (f) => (f.refitWorstRatio ?? 0) > 2 },
        ],
        reveal: [
          'It peaked at {refitWorstRatio|f2} after {refitWorstSecond|f1} s ({refitFinalRatio|f2} at the end). At that frame a ray needs {breatheTestsRefit|f1} box + triangle tests in the refitted tree, {breatheTestsRebuilt|f1} in a fresh build of the same pose.',
        ],
        why: 'The boxes stay correct, only looser: each still bounds its triangles, but neighbours in the rest pose may be far apart now.',
      },
    },
    {
      title: 'Parts that fly apart',
      narration: [
        'Worse: the same bunny torn into parts that drift apart (the drift-apart motion of the motion effect), refitted only. The quality ratio after 1 s is {driftRatio1s|f2}, after 2 s {driftRatio2s|f2}, after 4 s {driftRatio4s|f2}, after 6 s {driftRatio6s|f2}.',
        'After 6 s a ray needs {driftTestsRefit|f1} box + triangle tests in the refitted tree and {driftTestsRebuilt|f1} in a fresh build: {driftTestsRatio|x} as many. The boxes balloon and overlap, and traversal slides toward brute force.',
      ],
    },
    {
      title: 'The policy: rebuild past a threshold',
      narration: [
        'The usual answer: refit every frame, and rebuild when the quality ratio passes a threshold (total box surface area against the last rebuild).',
        'With a threshold of {policyThreshold|f2} the {motionSeconds|f1} s of breathing needed {policyRebuilds} rebuilds, the ratio never stood above {policyMaxRatio|f2}, and the average frame cost {policyMsPerFrame|f2} ms: against {refitMs|f2} ms for refit alone (which drifts) and {rebuildMs|f1} ms for a rebuild every frame.',
        'In the motion panel, pick “Rebuild when the quality ratio exceeds the threshold”, press Play and move the slider: a low threshold rebuilds often and keeps the tree good; a high one saves the rebuilds and lets the tests per ray climb.',
      ],
    },
  ],
};
