/**
 * Lesson 14: beyond rays: the same tree answers other questions. Broad-phase collision (two trees descended together,
 * only where boxes touch), frustum culling (whole branches accepted or rejected by one box test), nearest point (the
 * best distance so far bounds the search). Each step shows its effect's scene paused on a frame, and every number is
 * measured on that frame (measure-beyond.ts places B, the second camera and the probe with the effects' own
 * functions): the narration counts what the effect's panel counts, and follows when the learner drags the point or
 * plays and pauses on another frame. Brute force (n x m pairs, every triangle) is counted for the same frame.
 */
import type { Lesson, Sentence } from '../types';

/** Said while the scene plays: the numbers stay those of the frame play started from. */
const PLAYING: Sentence = {
  text: 'The scene is playing: these numbers are for frame {queryFrame}, where it started. Pause, and they are measured again on the frame on screen.',
  when: (f) => f.scenePlaying === 1,
};

export const beyondRays: Lesson = {
  id: 'beyond-rays',
  title: '14. Beyond rays: collision, culling, nearest point',
  summary: 'The same boxes reject pairs of shapes, whole branches outside the camera, and far triangles. Counted.',
  base: { scene: 'collide-bunnies', mode: 'collide', frame: 0 },
  steps: [
    {
      title: 'Broad phase: two trees at once',
      state: { scene: 'collide-bunnies', mode: 'collide', frame: 0 },
      measure: ['collision'],
      controls: ['player'],
      narration: [
        'Collision asks which triangles of one object touch which of another. On screen, a second bunny (purple, B) passes through the first (A); B’s tree is A’s, carried by B’s transform. Step through the recorded query with the player, or press Play.',
        {
          text: 'At frame {queryFrame}, B’s centre is at ({collideCenterX|f4}, {collideCenterY|f4}, {collideCenterZ|f4}), on its path.',
          when: (f) => f.queryPlaced === 0,
        },
        {
          text: 'B’s centre is where you placed it: ({collideCenterX|f4}, {collideCenterY|f4}, {collideCenterZ|f4}).',
          when: (f) => f.queryPlaced === 1,
        },
        'Drag B’s centre (the white handle) or type a point in the panel: the numbers here are measured again where B is.',
        PLAYING,
      ],
      question: {
        prompt:
          'Brute force would test all {collideBrutePairs} triangle pairs of A and B. Descending both trees together, and only into pairs of boxes that overlap, how many tests (box pairs and triangle pairs) does this placement take?',
        choices: [
          { label: 'about a tenth of them or more', correct: (f) => (f.collideSaving ?? 0) < 30 },
          {
            label: 'about a hundredth to a thousandth',
            correct: (f) => (f.collideSaving ?? 0) >= 30 && (f.collideSaving ?? 0) <= 3000,
          },
          { label: 'fewer still', correct: (f) => (f.collideSaving ?? 0) > 3000 },
        ],
        reveal: [
          '{collideBoxPairs} box pairs and {collideTriPairs} triangle pairs (the panel’s counts): {collideSaving|x} fewer tests than brute force, finding the {collidePairs} intersecting triangle pairs drawn in vermillion.',
        ],
        why: 'Two boxes that do not overlap rule out every pair of triangles under them, in one test.',
      },
    },
    {
      title: 'Frustum culling: whole branches at once',
      state: { scene: 'cull-frustum', mode: 'cull', frame: 0 },
      measure: ['culling'],
      controls: ['player'],
      narration: [
        'A camera sees what lies inside its frustum (six planes). A node whose box is wholly outside one plane is dropped with everything under it; one wholly inside all six is kept whole, without looking further.',
        {
          text: 'On screen a second camera circles the dragon; at frame {queryFrame} its eye is at ({cullEyeX|f4}, {cullEyeY|f4}, {cullEyeZ|f4}).',
          when: (f) => f.queryPlaced === 0,
        },
        {
          text: 'The second camera’s eye is where you placed it: ({cullEyeX|f4}, {cullEyeY|f4}, {cullEyeZ|f4}).',
          when: (f) => f.queryPlaced === 1,
        },
        'Its frustum: {cullNodes} node boxes and {cullTriTests} triangle boxes classified, {cullTests} tests in all against {triangles} for testing every triangle; {cullVisible} triangles kept, {cullAccepted} of them accepted whole under inside nodes.',
        {
          text: 'Brute force, every triangle’s box against the six planes, keeps the same {cullBruteVisible} (culling is conservative: a triangle whose box meets the frustum is kept).',
          when: (f) => f.cullAgree === 1,
        },
        'Drag the eye or type one in the panel, or play and pause: the counts follow the camera on screen.',
        PLAYING,
      ],
    },
    {
      title: 'Nearest point: the best so far bounds the search',
      state: { scene: 'nearest-probe', mode: 'nearest', frame: 0 },
      measure: ['nearest'],
      controls: ['player'],
      narration: [
        'The nearest triangle to a point: visit the nearer box first, and skip any box farther than the best distance found so far, the way a ray skips boxes beyond its closest hit.',
        {
          text: 'At frame {queryFrame} the probe is at ({probeX|f4}, {probeY|f4}, {probeZ|f4}) on its path round the bunny.',
          when: (f) => f.queryPlaced === 0,
        },
        {
          text: 'The probe is where you placed it: ({probeX|f4}, {probeY|f4}, {probeZ|f4}).',
          when: (f) => f.queryPlaced === 1,
        },
        'The closest triangle is {probePrim}, at distance {probeDistance|f4}: found after {probeBoxTests} box tests and {probeTriTests} triangle tests, not {triangles}.',
        {
          text: 'Brute force over every triangle finds the same distance, {probeBruteDistance|f4}.',
          when: (f) => f.probeAgree === 1,
        },
        'Drag the probe or type a point: the search is measured again there.',
        PLAYING,
        'The same hierarchy serves range queries (all triangles within a radius) and, refitted every frame, dynamic scenes: extended objects that move are the BVH’s sweet spot.',
      ],
    },
  ],
};
