/** Lesson 1: why one ray against every triangle is hopeless, and what the tree does for the same ray. */
import type { Lesson } from '../types';
import { aboutChoices, magnitudeChoices, ray, rayChanged } from './helpers';

const FRONT = ray([0, 4.8, 30], [0, 0, -1]);
const EAR = ray([-1.2, 8.6, 30], [0, 0, -1]);

export const bruteForce: Lesson = {
  id: 'brute-force',
  title: '1. Brute force',
  summary: 'One ray against every triangle, counted; the same ray with a BVH.',
  base: { scene: 'bunny', mode: 'ray', strategy: 'median', ray: FRONT },
  steps: [
    {
      title: 'Every triangle, every ray',
      narration: [
        'Without any structure, the only way to know what a ray hits first is to try every triangle and keep the nearest hit.',
        'This bunny has {triangles} triangles, so the ray on screen costs {bruteTests} ray/triangle tests.',
      ],
      question: {
        prompt:
          'A 1920 x 1080 frame sends one ray per pixel. About how many ray/triangle tests is one frame of this mesh?',
        choices: magnitudeChoices('bruteFrameTests'),
        reveal: ['{pixels1080} pixels times {triangles} triangles is {bruteFrameTests|words} tests.'],
        why: 'Brute force pays once per triangle per ray, so the cost is pixels times triangles.',
      },
    },
    {
      title: 'What that costs in time',
      measure: ['frame'],
      narration: [
        'This page just timed brute force on this mesh: {nsPerTest|f1} ns per ray/triangle test in this browser.',
        'At that rate one brute-force 1080p frame takes {bruteFrameSeconds|f1} seconds.',
        'A 60 Hz game has 16 ms per frame, and real scenes have millions of triangles, not thousands.',
      ],
    },
    {
      title: 'The same ray, with a tree',
      narration: [
        'Now the ray goes through a bounding volume hierarchy: boxes inside boxes, each wrapping part of the mesh. Before a triangle is tested, the ray has to get into every box around it.',
      ],
      question: {
        prompt: 'How many boxes will this ray test on its way to the bunny?',
        choices: aboutChoices('boxTests', [6, 60, 600], 'boxes'),
        reveal: [
          'It tested {boxTests} boxes and {triangleTests} triangles, not {triangles}: {testsTotal} tests instead of {bruteTests}, {reduction|f1} times fewer.',
        ],
        why: 'A box the ray misses rules out everything inside it with one test.',
      },
      highlight: [{ node: 0, label: 'root box: tested first' }],
    },
    {
      title: 'The frame again',
      measure: ['frame'],
      narration: [
        'If every pixel cost what this ray did ({testsTotal} tests), a 1080p frame would need {bvhFrameTests|words} tests instead of {bruteFrameTests|words}.',
        'At the measured {nsPerTest|f1} ns per test that is about {bvhFrameMs|int} ms instead of {bruteFrameSeconds|f1} s (counting a box test like a triangle test).',
        'Renderers are faster per test than this page (SIMD, GPUs), but the ratio is what the tree buys.',
      ],
    },
    {
      title: 'Your ray',
      controls: ['ray', 'player'],
      narration: [
        'The counts follow whatever ray is on screen.',
        'This ray: {boxTests} boxes and {triangleTests} triangles out of {triangles}.',
      ],
      task: {
        prompt: 'Cast a ray of your own: click somewhere on the bunny, or type a new origin in the ray panel.',
        done: rayChanged(FRONT),
        hint: 'Click the mesh in the 3D view, or change a number in the ray panel and press Apply.',
        hintAfter: 20,
        showMe: () => ({ ray: EAR }),
        praise: [
          'Your ray tested {boxTests} boxes and {triangleTests} triangles; brute force would test {bruteTests}.',
        ],
      },
    },
  ],
};
