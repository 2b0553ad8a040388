/**
 * Lesson 11: two-level BVHs (TLAS over BLASes): one BLAS per mesh in object space, instances placing it with
 * transforms, the TLAS rebuilt per frame as the instances tumble, timed against one flat BVH over every world
 * triangle; rays through both levels, counted and checked against the flat tree. Measured in the lessons worker with
 * the core (measure-instances.ts) on the step's mesh.
 */
import type { Lesson } from '../types';

export const twoLevel: Lesson = {
  id: 'two-level',
  title: '11. Two levels: TLAS over BLASes',
  summary: 'One tree per mesh, one over the instances: move an instance and rebuild only the small top tree. Timed.',
  base: { scene: 'bunny', mode: 'build', strategy: 'sah-binned', leafSize: 4, depth: [0, 4] },
  steps: [
    {
      title: 'One BLAS per mesh, in its own space',
      measure: ['instances'],
      narration: [
        'A scene often holds many copies of the same mesh: rocks, trees, chairs. A two-level BVH builds one bottom-level tree (a BLAS) per mesh, in the mesh’s own coordinates: here the bunny’s, {blasNodes} nodes over {blasTriangles} triangles, built once in {blasBuildMs|f1} ms.',
        'Each instance is the BLAS plus a transform (rotation, scale, position). Measured here: {instanceCount} bunnies tumbling through space, {instancedTriangles} triangles in the world, one tree of triangles.',
        'The top-level tree (the TLAS) is an ordinary BVH whose leaves are instances: {tlasNodes} nodes over the {instanceCount} instances’ world boxes.',
      ],
    },
    {
      title: 'An instance moves: rebuild the TLAS only',
      measure: ['instances'],
      panel: 'bars',
      bars: ['tlasBuildMs', 'flatBuildMs'],
      narration: [
        'When the instances move, their triangles do not change in their own space: only the world boxes and the TLAS over them must be rebuilt.',
      ],
      question: {
        prompt:
          'Each frame the {instanceCount} instances move. How much cheaper is rebuilding the TLAS than rebuilding one flat BVH over all {instancedTriangles} world triangles?',
        choices: [
          { label: 'less than 10 times cheaper', correct: (f) => (f.flatOverTlas ?? 0) < 10 },
          {
            label: '10 to 1,000 times cheaper',
            correct: (f) => (f.flatOverTlas ?? 0) >= 10 && (f.flatOverTlas ?? 0) <= 1000,
          },
          { label: 'more than 1,000 times cheaper', correct: (f) => (f.flatOverTlas ?? 0) > 1000 },
        ],
        reveal: [
          'The TLAS rebuild took {tlasBuildMs|f2} ms per frame (median over {tlasFrames} frames); one flat build over every world triangle {flatBuildMs|int} ms: {flatOverTlas|x} as long.',
        ],
        why: 'The TLAS sorts {instanceCount} boxes; a flat rebuild re-sorts every triangle of every instance.',
        hidesPanel: true,
      },
    },
    {
      title: 'A ray through two levels',
      measure: ['instances'],
      narration: [
        'A ray walks the TLAS like any BVH; at an instance’s leaf it is moved into that instance’s own space by the inverse transform and walks the shared BLAS there, keeping its closest hit as it goes.',
        'Over {instanceRays} seeded rays ({instanceRayHits} hit a bunny) the two-level walk made {twoLevelTestsPerRay|f1} box + triangle tests per ray, entering {instancesEnteredPerRay|f2} BLASes on average; the flat tree {flatTestsPerRay|f1}. Both found the same hit for {instanceSameHits} of {instanceRays} rays.',
        'Memory: {twoLevelKB|f1} KB of nodes for TLAS and BLAS against {flatKB|int} KB for the flat tree: one copy of the bunny’s tree, however many bunnies.',
      ],
    },
    {
      title: 'At scale: a thousand instances',
      state: { scene: 'instances-tumble', mode: 'instances' },
      narration: [
        'The instance scene: rocks, teapots and bunnies, {triangles} triangles once flattened into the world, but only three BLASes. Press Play: each frame only the TLAS over the instances is rebuilt, and the panel charts its time against what one flat rebuild costs, measured live in the effect worker.',
        'This is the abstraction the Vulkan and DirectX ray-tracing APIs expose: bottom-level structures per mesh, a top-level one over instances with their transforms.',
      ],
    },
  ],
};
