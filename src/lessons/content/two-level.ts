/**
 * Lesson 11: two-level BVHs (TLAS over BLASes), taught on the instance scene the 3D view shows (`instances-tumble`:
 * a thousand rocks, teapots and bunnies): one BLAS per distinct mesh in object space, the TLAS over the instances at
 * the frame on screen, the flat alternative (one BVH over every world triangle), and "an instance moved: rebuild the
 * TLAS only" timed side by side against the flat rebuild on that frame; rays through both levels checked against the
 * flat tree. Measured in the lessons worker with the TS core (measure-instances.ts), again when the frame changes.
 */
import type { Lesson, Sentence } from '../types';

const SCENE = { scene: 'instances-tumble', mode: 'instances', frame: 0 } as const;

/** Said while the scene plays: the numbers stay those of the frame play started from. */
const PLAYING: Sentence = {
  text: 'The scene is playing: the lesson’s numbers are for frame {queryFrame}, where it started. Pause, and they are measured again on the frame on screen.',
  when: (f) => f.scenePlaying === 1,
};

export const twoLevel: Lesson = {
  id: 'two-level',
  title: '11. Two levels: TLAS over BLASes',
  summary: 'One tree per mesh, one over the instances: move an instance and rebuild only the small top tree. Timed.',
  base: { ...SCENE },
  steps: [
    {
      title: 'One BLAS per mesh, in its own space',
      state: { ...SCENE },
      measure: ['instances'],
      controls: ['player'],
      narration: [
        'A scene often holds many copies of the same mesh: rocks, trees, chairs. This one holds {instanceCount} instances of {blasCount} meshes: {rockInstances} rocks, {teapotInstances} teapots and {bunnyInstances} bunnies.',
        'A two-level BVH builds one bottom-level tree (a BLAS) per distinct mesh, in the mesh’s own coordinates, once: the rock’s {rockNodes} nodes over {rockTriangles} triangles in {rockBuildMs|f1} ms, the teapot’s {teapotNodes} over {teapotTriangles} in {teapotBuildMs|f1} ms, the bunny’s {bunnyNodes} over {bunnyTriangles} in {bunnyBuildMs|f1} ms: {blasBuildMs|f1} ms in all, measured here, whatever the instances do afterwards.',
        'Each instance is one of those BLASes plus a transform (rotation, scale, position): the 3D view draws each mesh once per instance from its transform.',
      ],
    },
    {
      title: 'The TLAS over the instances, or one flat tree',
      state: { ...SCENE },
      measure: ['instances'],
      controls: ['player'],
      narration: [
        'The top-level tree (the TLAS) is an ordinary BVH whose leaves are instances: at frame {queryFrame}, {tlasNodes} nodes over the {instanceCount} instances’ world boxes (the stats panel shows this tree), placed and built in {tlasFirstMs|f1} ms.',
        'The alternative is to flatten the scene: every instance’s triangles transformed into the world, {instancedTriangles} of them, and one BVH over them all, {flatNodes} nodes.',
        'Memory: {flatKB|int} KB of nodes and indices for the flat tree, plus {worldTrianglesMB|f1} MB of world triangles; {twoLevelKB|f1} KB for the TLAS and the three BLASes ({flatOverTwoLevelBytes|x} less), plus {objectMeshesKB|f1} KB for the meshes in object space and the transforms. One copy of each mesh’s tree, however many instances.',
        PLAYING,
      ],
    },
    {
      title: 'An instance moves: rebuild the TLAS only',
      state: { ...SCENE },
      measure: ['instances'],
      controls: ['player'],
      panel: 'bars',
      bars: ['tlasBuildMs', 'flatBuildMs'],
      narration: [
        'When instances move, their triangles do not change in their own space: only their world boxes and the TLAS over them must be rebuilt. Without two levels, every world triangle moves, and the one flat tree must be rebuilt.',
        PLAYING,
      ],
      question: {
        prompt:
          'Instances move, and the frame must be rebuilt. How much cheaper is rebuilding the TLAS over the {instanceCount} instances than rebuilding one flat BVH over all {instancedTriangles} world triangles?',
        choices: [
          { label: 'less than 10 times cheaper', correct: (f) => (f.flatOverTlasWork ?? 0) < 10 },
          {
            label: '10 to 1,000 times cheaper',
            correct: (f) => (f.flatOverTlasWork ?? 0) >= 10 && (f.flatOverTlasWork ?? 0) <= 1000,
          },
          { label: 'more than 1,000 times cheaper', correct: (f) => (f.flatOverTlasWork ?? 0) > 1000 },
        ],
        reveal: [
          'Counted from the two trees at frame {queryFrame}: a TLAS rebuild is {tlasRebuildWork|int} steps (each instance placed once, its boxes binned), a flat rebuild {flatRebuildWork|int} (each world triangle transformed once, then binned): {flatOverTlasWork|x} the work. The answer is judged on this count, which is the same on every run.',
          'Timed, side by side in {tlasRounds} rounds: the TLAS rebuild took {tlasBuildMs|f2} ms (median; {tlasBuildLo|f2} to {tlasBuildHi|f2}), the flat rebuild (world triangles transformed, one BVH built) {flatBuildMs|int} ms ({flatBuildLo|int} to {flatBuildHi|int}): {flatOverTlas|x} as long. Steps are not equally dear (placing an instance costs more than reading a triangle), so the timing follows the count in size, not exactly.',
          'The first runs, the coldest of this measurement: the TLAS built with the instances placed, {tlasFirstMs|f1} ms; the first flat round, {flatBuildFirstMs|int} ms.',
          'Measured with the TS core in the lessons worker. The panel times the page’s engine instead, once per frame drawn (the first frame cold), and charts them as the scene plays.',
        ],
        why: 'The TLAS sorts {instanceCount} boxes; a flat rebuild transforms and sorts every triangle of every instance.',
        hidesPanel: true,
      },
    },
    {
      title: 'A ray through two levels',
      state: { ...SCENE },
      measure: ['instances'],
      controls: ['player'],
      narration: [
        'A ray walks the TLAS like any BVH; at an instance’s leaf it is moved into that instance’s own space by the inverse transform and walks the shared BLAS there, keeping its closest hit as it goes.',
        'At frame {queryFrame}, over {instanceRays} seeded rays aimed at instances ({instanceRayHits} hit), the two-level walk made {twoLevelTestsPerRay|f1} box + triangle tests per ray, entering {instancesEnteredPerRay|f2} BLASes on average; the flat tree {flatTestsPerRay|f1}. Both found the same hit for {instanceSameHits} of {instanceRays} rays.',
        'Press Play: each frame only the TLAS is rebuilt, and the panel charts its time against one flat rebuild. Pause on any frame and this lesson measures that frame again.',
        PLAYING,
        'This is the abstraction the Vulkan and DirectX ray-tracing APIs expose: bottom-level structures per mesh, a top-level one over instances with their transforms.',
      ],
    },
  ],
};
