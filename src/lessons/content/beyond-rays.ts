/**
 * Lesson 14: beyond rays: the same tree answers other questions. Broad-phase collision (two trees descended together,
 * only where boxes touch), frustum culling (whole branches accepted or rejected by one box test), nearest point (the
 * best distance so far bounds the search). Each measured in the lessons worker with the core's queries on the step's
 * mesh, against brute force (measure-beyond.ts); the 3D view shows each query's own effect scene and mode.
 */
import type { Lesson } from '../types';

export const beyondRays: Lesson = {
  id: 'beyond-rays',
  title: '14. Beyond rays: collision, culling, nearest point',
  summary: 'The same boxes reject pairs of shapes, whole branches outside the camera, and far triangles. Counted.',
  base: { scene: 'collide-bunnies', mode: 'collide' },
  steps: [
    {
      title: 'Broad phase: two trees at once',
      state: { scene: 'collide-bunnies', mode: 'collide' },
      measure: ['beyond'],
      narration: [
        'Collision asks which triangles of one object touch which of another. On screen, a second bunny swings through the first (press Play, or step through the recorded query with the player). Measured here on one placement: the bunny against a copy of itself, turned a quarter turn and pushed 40% of its size into it.',
      ],
      question: {
        prompt:
          'Brute force would test all {collideBrutePairs} triangle pairs. Descending both trees together, and only into pairs of boxes that overlap, how many pairs (box pairs and triangle pairs) are tested?',
        choices: [
          { label: 'about a tenth of them', correct: (f) => (f.collideSaving ?? 0) < 30 },
          {
            label: 'about a hundredth to a thousandth',
            correct: (f) => (f.collideSaving ?? 0) >= 30 && (f.collideSaving ?? 0) <= 3000,
          },
          { label: 'fewer still', correct: (f) => (f.collideSaving ?? 0) > 3000 },
        ],
        reveal: [
          '{collideBoxPairs} box pairs and {collideTriPairs} triangle pairs: {collideSaving|x} fewer tests than brute force, finding {collidePairs} intersecting triangle pairs.',
        ],
        why: 'Two boxes that do not overlap rule out every pair of triangles under them, in one test.',
      },
    },
    {
      title: 'Frustum culling: whole branches at once',
      state: { scene: 'cull-frustum', mode: 'cull' },
      measure: ['beyond'],
      narration: [
        'A camera sees what lies inside its frustum (six planes). A node whose box is wholly outside one plane is dropped with everything under it; one wholly inside all six is kept whole, without looking further.',
        'On screen a second camera circles the dragon. Measured here with a narrow camera to one side that sees part of it: {cullNodes} node boxes and {cullTriTests} triangle boxes classified, {cullTests} tests in all against {triangles} for testing every triangle; {cullVisible} triangles kept, {cullAccepted} of them accepted whole under inside nodes.',
        {
          text: 'The kept set is exactly what brute force keeps (conservative: a triangle whose box meets the frustum is kept).',
          when: (f) => f.cullAgree === 1,
        },
      ],
    },
    {
      title: 'Nearest point: the best so far bounds the search',
      state: { scene: 'nearest-probe', mode: 'nearest' },
      measure: ['beyond'],
      narration: [
        'The nearest triangle to a point: visit the nearer box first, and skip any box farther than the best distance found so far, the way a ray skips boxes beyond its closest hit.',
        'On screen the probe circles the bunny (drag it, or type a point). Over {nearestQueries} seeded points around the bunny, measured here, a query tested {nearestBoxesPerQuery|f1} boxes and {nearestTrisPerQuery|f1} triangles on average, not {triangles}; {nearestAgree} of {nearestQueries} answers equal brute force.',
        'The same hierarchy serves range queries (all triangles within a radius) and, refitted every frame, dynamic scenes: extended objects that move are the BVH’s sweet spot.',
      ],
    },
  ],
};
