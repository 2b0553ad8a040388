/** Lesson 2: the box and the slab test, on the flat scene seen from above, with the code walked line by line. */
import type { Lesson } from '../types';
import { ray } from './helpers';

const ACROSS = ray([-1.6, 0, -1.0], [1, 0, 0.55]);
const BACKWARD = ray([1.6, 0, 0.9], [-1, 0, -0.4]);
const MISSING = ray([-1.6, 0, -0.2], [1, 0, 1.4]);
const PARALLEL = ray([0.2, 0, -1.5], [0, 0, 1]);

export const slabTest: Lesson = {
  id: 'slab-test',
  title: '2. The box and the slab test',
  summary: 'When a ray is inside a box, axis by axis; the swap, the miss, the axis-parallel ray.',
  base: { scene: 'flat-2d', mode: 'ray', ray: ACROSS, depth: [0, 0] },
  steps: [
    {
      title: 'A box is two corners',
      panel: 'slab',
      narration: [
        'An axis-aligned box is just its min and max corners. Seen from above, the root box of this flat scene spans x from {rootMinX|f2} to {rootMaxX|f2} and z from {rootMinZ|f2} to {rootMaxZ|f2}.',
        'Between the two x planes lies a slab; the same for z. The ray is inside the box exactly when it is inside every slab at once.',
      ],
    },
    {
      title: 'The x slab',
      panel: 'slab',
      controls: ['ray2d'],
      narration: [
        'Where does the ray cross the two x planes? Divide the distance to each plane by the ray direction: it is inside the x slab from t = {slabXNear|f2} to t = {slabXFar|f2}.',
        'Step through the code beside the picture: the highlighted line is the one running.',
      ],
    },
    {
      title: 'Overlap: the z slab',
      panel: 'slab',
      controls: ['ray2d'],
      narration: [
        'On z the ray is inside from t = {slabZNear|f2} to t = {slabZFar|f2}.',
        {
          text: 'Both intervals overlap from t = {slabEnter|f2} to t = {slabExit|f2}: that is where the ray is inside the box.',
          when: (f) => f.slabHit === 1,
        },
        'No square roots, no division per box once 1/d is known: a few multiplies and comparisons.',
      ],
    },
    {
      title: 'A ray running backwards: the swap',
      panel: 'slab',
      state: { ray: BACKWARD },
      controls: ['ray2d'],
      narration: [
        {
          text: 'This ray runs toward -x, so the formula gives the max plane the smaller t and the code swaps the two.',
          when: (f) => f.slabXSwapped === 1,
        },
        'After the swap the x interval is t = {slabXNear|f2} to {slabXFar|f2}, and the test goes on as before.',
      ],
      question: {
        prompt: 'This ray runs toward -x. Which x plane does it cross first?',
        choices: [
          { label: 'the min plane', correct: (f) => f.slabXSwapped === 0 },
          { label: 'the max plane', correct: (f) => f.slabXSwapped === 1 },
        ],
        reveal: ['It crosses the max plane first, at t = {slabXNear|f2}; the min plane comes at t = {slabXFar|f2}.'],
        why: 'Moving toward -x, a ray reaches the larger x first, so tNear and tFar trade places.',
      },
    },
    {
      title: 'The miss',
      panel: 'slab',
      state: { ray: MISSING },
      controls: ['ray2d'],
      narration: [
        {
          text: 'This ray leaves the z slab (t = {slabZFar|f2}) before it enters the x slab (t = {slabXNear|f2}): the intervals do not overlap, so it misses.',
          when: (f) =>
            f.slabHit === 0 && f.slabZFar !== undefined && f.slabXNear !== undefined && f.slabZFar < f.slabXNear,
        },
        { text: 'The intervals do not overlap, so the ray misses the box.', when: (f) => f.slabHit === 0 },
        {
          text: 'This ray is inside both slabs from t = {slabEnter|f2} to {slabExit|f2}: a hit.',
          when: (f) => f.slabHit === 1,
        },
      ],
    },
    {
      title: 'Your turn: miss it',
      panel: 'slab',
      controls: ['ray2d'],
      narration: [
        {
          text: 'Right now the ray is inside the box from t = {slabEnter|f2} to {slabExit|f2}.',
          when: (f) => f.slabHit === 1,
        },
        { text: 'The intervals no longer overlap: a miss.', when: (f) => f.slabHit === 0 },
      ],
      task: {
        prompt:
          'Aim a ray that misses the root box: drag the ray handles in the 2D view, or type an origin and an angle.',
        done: (f) => f.rootHit === 0,
        hint: 'Point the ray away from the box, or start it beside the box going parallel to one side.',
        hintAfter: 20,
        showMe: () => ({ ray: ray([-1.6, 0, 1.2], [1, 0, 0.3]) }),
        praise: ['Missed: the slab intervals do not overlap, so nothing inside this box can be hit.'],
      },
    },
    {
      title: 'An axis-parallel ray',
      panel: 'slab',
      state: { ray: PARALLEL },
      controls: ['ray2d'],
      narration: [
        {
          text: 'This ray has no x component, so 1/d would be infinite. The code asks instead whether the origin lies between the x planes; it does, so the x slab holds for every t.',
          when: (f) => f.slabXParallel === 1,
        },
        'On z it is inside from t = {slabZNear|f2} to {slabZFar|f2}.',
        'Every ray in this flat scene is also parallel to the y slab (its min and max y are both 0), and passes the same check.',
      ],
      question: {
        prompt: 'Does this ray, pointing straight along +z, hit the box?',
        choices: [
          { label: 'yes', correct: (f) => f.slabHit === 1 },
          { label: 'no', correct: (f) => f.slabHit === 0 },
        ],
        reveal: [
          { text: 'Yes: inside from t = {slabEnter|f2} to {slabExit|f2}.', when: (f) => f.slabHit === 1 },
          { text: 'No: its origin is outside the x slab.', when: (f) => f.slabHit === 0 },
        ],
        why: 'A ray parallel to a slab is inside it for every t or for none: the origin decides.',
      },
    },
  ],
};
