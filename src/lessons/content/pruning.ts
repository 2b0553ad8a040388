/** Lesson 3: the invariant (a missed box holds nothing the ray can hit) and what it prunes, counted live. */
import type { Lesson } from '../types';
import { rangeChoices, ray } from './helpers';

const FRONT = ray([0, 4.8, 30], [0, 0, -1]);
const OVER = ray([0, 20, 30], [0, 0, -1]);

export const pruning: Lesson = {
  id: 'pruning',
  title: '3. The invariant and pruning',
  summary: 'A missed box skips its whole subtree; the triangles skipped, counted.',
  base: { scene: 'bunny', mode: 'ray', strategy: 'median', ray: FRONT },
  steps: [
    {
      title: 'The one rule',
      narration: [
        'Every box encloses everything beneath it in the tree. So if a ray misses a box, it cannot hit anything inside it: the whole subtree can be skipped.',
        'The root box wraps all {triangles} triangles.',
      ],
      highlight: [{ node: 0, label: 'root box: all {triangles} triangles' }],
      controls: ['ray'],
      task: {
        prompt: 'Aim a ray that misses the root box.',
        done: (f) => f.rootHit === 0,
        hint: 'Cast a ray from above the bunny going sideways, or aim at empty space far from the mesh.',
        hintAfter: 20,
        showMe: () => ({ ray: OVER }),
        praise: ['One box test ({boxTests} in all) and every one of the {triangles} triangles is ruled out.'],
      },
    },
    {
      title: 'A miss at the top',
      state: { ray: OVER },
      highlight: [{ node: 0, label: 'root box: missed' }],
      narration: [
        {
          text: 'This ray passes over the bunny. It tested {boxTests} box and no triangles: missing the root ruled out all {triangles} at once.',
          when: (f) => f.rootHit === 0,
        },
      ],
    },
    {
      title: 'A hit: what was skipped',
      narration: [
        'This ray does hit the bunny. On its way, every box test that missed skipped the whole subtree below that box.',
      ],
      question: {
        prompt: 'What share of the triangles does this ray never test?',
        choices: rangeChoices('skippedPct', [50, 99], {
          below: 'less than half',
          between: 'about 90%',
          above: 'more than 99%',
        }),
        reveal: [
          '{trianglesSkipped} of {triangles} triangles, {skippedPct|pct}, were skipped without a test; it tested {triangleTests}.',
          '{prunedMissed} missed boxes skipped {trianglesSkippedMissed} triangles.',
          {
            text: '{prunedBeyond} more subtrees were skipped because they start beyond the closest hit already found ({trianglesSkippedBeyond} triangles).',
            when: (f) => (f.prunedBeyond ?? 0) > 0,
          },
        ],
        why: 'Each descent keeps roughly half of what is left, so a few misses near the top remove almost everything.',
      },
      highlight: [
        {
          node: (f) => f.biggestPrunedNode,
          label: 'skipped: {biggestPrunedTriangles} triangles',
          afterAnswer: true,
        },
      ],
    },
    {
      title: 'Empty space is free',
      state: { scene: 'scattered', strategy: 'sah-binned', ray: ray([-2.5, 0.1, 2.5], [1, -0.05, -1]) },
      narration: [
        'Twenty small objects with empty space between them: each leaf wraps one object.',
        'This ray crossed the scene with {boxTests} box tests and {triangleTests} triangle tests; {trianglesSkipped} of {triangles} triangles were skipped.',
      ],
      controls: ['ray'],
    },
  ],
};
