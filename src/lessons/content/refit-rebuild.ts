/**
 * Lesson 12: refit + rebuild on the moving scenes: refit against a rebuild on the breathing bunny (the work counted,
 * which the question is judged on, and both timed beside it), the quality ratio climbing under "always refit" (and
 * the frame where it peaks, shown), parts drifting apart (drift-apart: the swollen boxes of refitting forever), and
 * the threshold policy with the learner's own threshold: rebuilds and cost per frame. Every figure is measured in the lessons worker with the core, on the scene's mesh
 * under the motion effect's own motions (measure-motion.ts; the drift figures are measure-pitfalls.ts'); the 3D
 * view and the motion panel show the same policy and frame, set through the app state (docs/motion.md).
 */
import type { Lesson } from '../types';
import { rangeChoices } from './helpers';

/** The motion effect's frame rate (src/effects/types.ts FRAME_RATE). */
const FPS = 30;

export const refitRebuild: Lesson = {
  id: 'refit-rebuild',
  title: '12. Moving meshes: refit or rebuild',
  summary: 'Refit is O(n) and keeps the tree; quality drifts as things move; rebuild past a threshold. Measured.',
  base: { scene: 'bunny-breathing', mode: 'motion', motion: { policy: 'threshold', frame: 0, threshold: 1.3 } },
  steps: [
    {
      title: 'Refit: same tree, new boxes',
      measure: ['motion'],
      narration: [
        'When vertices move but the triangles stay the same, refit keeps the tree as it is and recomputes every box from its children, bottom-up: one O(n) pass, and all the nodes of a level can be done in parallel.',
      ],
      question: {
        prompt:
          'Count the work: every triangle read, every child box, every bin swept. How many times the work of one refit is a full rebuild (binned SAH) of the {triangles}-triangle bunny?',
        choices: rangeChoices('rebuildOverRefitWork', [10, 100], {
          below: 'under 10 times',
          between: '10 to 100 times',
          above: 'over 100 times',
        }),
        reveal: [
          'Counted on this tree: a refit takes {motionRefitWork} steps, a rebuild {motionRebuildWork}: {rebuildOverRefitWork|x} as many. A count is the same on every run, and that is what the answer is judged on.',
          'Timed as context: a refit {refitMs|f2} ms (median over {motionFrames} frames, {refitMsLo|f2} to {refitMsHi|f2}), a rebuild {rebuildMs|f1} ms (median of {motionRebuildRounds} rounds, {rebuildMsLo|f1} to {rebuildMsHi|f1}): {rebuildOverRefit|x} as long, {rebuildOverRefitLo|f1}x to {rebuildOverRefitHi|f1}x round by round beside a refit of the same tree. That figure moves with the load of the machine; it tends to run above the count, as a binning step (a bin computed, its box grown) costs more than a refit step.',
        ],
        why: 'A refit touches each node once; a build bins and partitions the triangles again at every level (O(n log n)).',
      },
    },
    {
      title: 'Refit forever: the quality drifts',
      state: { motion: { policy: 'refit', frame: 0 } },
      measure: ['motion'],
      narration: [
        'Refit cannot regroup triangles: the grouping made for the rest pose is kept however the mesh bends. The policy is now “always refit”; the motion panel charts the quality ratio (the SAH cost over the cost when the tree was built) while it plays.',
      ],
      question: {
        prompt:
          'Refitting every frame for {motionSeconds|f1} s of this twisting and breathing, how high does the quality ratio get?',
        choices: rangeChoices('refitWorstRatio', [1.1, 2], {
          below: 'below 1.1: refit keeps the tree good',
          between: 'between 1.1 and 2',
          above: 'above 2',
        }),
        reveal: [
          'It peaked at {refitWorstRatio|f2} after {refitWorstSecond|f1} s ({refitFinalRatio|f2} at the end). At that frame a ray needs {breatheTestsRefit|f1} box + triangle tests in the refitted tree, {breatheTestsRebuilt|f1} in a fresh build of the same pose.',
        ],
        why: 'The boxes stay correct, only looser: each still bounds its triangles, but neighbours in the rest pose may be far apart now.',
      },
      task: {
        prompt: 'Show the frame where the ratio peaks.',
        done: (f, s) => f.refitWorstSecond !== undefined && s.motion?.frame === Math.round(f.refitWorstSecond * FPS),
        hint: 'Show me seeks the motion to that frame, paused.',
        hintAfter: 15,
        showMe: (f) => ({ motion: { policy: 'refit', frame: Math.round((f.refitWorstSecond ?? 0) * FPS) } }),
        praise: [
          'Frame {refitWorstSecond|f1} s: the refitted boxes at their loosest (quality ratio {refitWorstRatio|f2}).',
        ],
      },
    },
    {
      title: 'Parts that fly apart',
      state: { scene: 'drift-apart', motion: { policy: 'refit', frame: 150 } },
      measure: ['drift'],
      panel: 'bars',
      bars: ['driftBoxStart', 'driftBoxEnd', 'driftBoxRebuilt'],
      narration: [
        'Worse: the bunny in parts that drift apart, refitted only (5 s in on screen). After {driftSeconds|f1} s of this motion, measured here, the quality ratio is {driftQuality|f2}: a ray tests {driftBoxEnd|f1} boxes, against {driftBoxStart|f1} before the drift and {driftBoxRebuilt|f1} in a fresh build.',
        'Triangles grouped as neighbours stay grouped after they fly apart, so the boxes balloon and overlap and traversal slides toward brute force. Only a rebuild regroups them ({driftRebuildMs|f1} ms, against {driftRefitMs|f2} ms per refit).',
      ],
    },
    {
      title: 'The policy: rebuild past a threshold',
      state: { motion: { policy: 'threshold', frame: 60, threshold: 1.3 } },
      measure: ['motion'],
      narration: [
        'The usual answer: refit every frame, and rebuild when the quality ratio passes a threshold (total box surface area against the last rebuild). Refit is cheap enough for every frame; the rebuild is paid only when the boxes have drifted too far.',
        'With a threshold of {policyThreshold|f2} the {motionSeconds|f1} s of breathing needed {policyRebuilds} rebuilds, the ratio never stood above {policyMaxRatio|f2}, and the average frame cost {policyMsPerFrame|f2} ms: against {refitMs|f2} ms for refit alone (which drifts) and {rebuildMs|f1} ms for a rebuild every frame.',
      ],
      task: {
        prompt: 'Lower the threshold to 1.1 or less with the slider in the motion panel, and see the rebuilds grow.',
        done: (_f, s) => s.motion?.threshold !== undefined && s.motion.threshold <= 1.1,
        hint: 'The slider is under “Threshold (SAH cost / cost at the last rebuild)”.',
        hintAfter: 25,
        showMe: () => ({ motion: { policy: 'threshold', frame: 60, threshold: 1.08 } }),
        praise: [
          'At {policyThreshold|f2}: {policyRebuilds} rebuilds in {motionSeconds|f1} s, {policyMsPerFrame|f2} ms per frame on average, the ratio kept under {policyMaxRatio|f2}.',
        ],
      },
    },
  ],
};
