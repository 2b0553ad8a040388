/**
 * Lesson 13: a BVH against the space partitions of the article's comparison table (kd-tree, uniform grid,
 * quadtree as the 2D octree, BSP in words): the flat scene seen from above, each triangle shaded by how many cells
 * reference it, with the counts of references, straddlers and overlapping siblings for each structure, all measured.
 */
import type { Lesson } from '../types';

export const structuresLesson: Lesson = {
  id: 'structures',
  title: '13. BVH vs kd-tree, grid, octree, BSP',
  summary: 'Objects or space: a BVH keeps each triangle in one leaf; space partitions cut through them. Counted.',
  base: { scene: 'flat-2d', mode: 'build', strategy: 'sah-binned', leafSize: 1, depth: [0, 8] },
  steps: [
    {
      title: 'A BVH partitions the objects',
      panel: 'structures',
      structure: 'bvh',
      narration: [
        'A BVH splits the list of triangles: its {leaves} leaves hold {bvhRefs} references for {triangles} triangles, so each triangle is in exactly one leaf ({bvhStraddlers} are in more than one).',
        'The price is that sibling boxes may overlap: in this SAH tree {bvhOverlapPairs} of {bvhSiblingPairs} sibling pairs do.',
      ],
    },
    {
      title: 'A kd-tree partitions space',
      panel: 'structures',
      structure: 'kd',
      narration: [
        'A kd-tree cuts space instead: each cell is cut by a plane at the median triangle centre, on its longer side, down to one triangle per cell, and a triangle goes to every side it reaches.',
      ],
      question: {
        prompt: 'For these {triangles} triangles, how many triangle references will the kd-tree leaves hold?',
        choices: [
          { label: 'exactly {triangles}, one per triangle, like the BVH', correct: (f) => f.kdRefs === f.triangles },
          {
            label: 'more than {triangles}: a triangle crossing a plane is in both cells',
            correct: (f) => (f.kdRefs ?? 0) > (f.triangles ?? 0),
          },
        ],
        reveal: [
          '{kdRefs} references in {kdCells} leaves: {kdStraddlers} triangles straddle a plane (numbered: the cells they are in), one of them is in {kdMaxCells} leaves. The cells never overlap ({kdOverlapPairs} overlapping pairs), so a ray walks one path of cells, front to back.',
        ],
        why: 'A plane through space cuts whatever lies across it; a BVH cuts nothing, it only groups.',
        hidesPanel: true,
      },
    },
    {
      title: 'A uniform grid',
      panel: 'structures',
      structure: 'grid',
      narration: [
        'A uniform grid: {gridCells} equal cells, about one per triangle. It holds {gridRefs} references ({gridRefsPerTri|f2} per triangle): {gridStraddlers} triangles are in two or more cells, one in {gridMaxCells}.',
        'It is built in one pass (O(n)) and a moved object is cheap to re-bin, but the cells cannot get finer where triangles crowd: poor for scenes that are not uniform.',
      ],
    },
    {
      title: 'A quadtree, the 2D octree',
      panel: 'structures',
      structure: 'quad',
      narration: [
        'A quadtree (an octree in 3D) cuts every crowded cell into four equal quarters until each holds one triangle: {quadCells} leaves, {quadEmpty} of them empty, {quadRefs} references, {quadStraddlers} triangles in several leaves (one in {quadMaxCells}).',
        'Empty cells and duplicated references are the "higher memory" of the table. A BSP tree cuts with planes at any angle: fewer straddlers for a good choice of planes, but the same duplication, and a plane equation per node.',
      ],
    },
    {
      title: 'When BVH boxes overlap',
      panel: 'structures',
      structure: 'bvh',
      state: { strategy: 'median' },
      narration: ['The same triangles, now grouped by median splits instead of the SAH.'],
      question: {
        prompt: 'Will sibling boxes of the median tree overlap?',
        choices: [
          { label: 'no, as in the SAH tree', correct: (f) => f.bvhOverlapPairs === 0 },
          { label: 'yes, some', correct: (f) => (f.bvhOverlapPairs ?? 0) > 0 },
        ],
        reveal: [
          '{bvhOverlapPairs} of {bvhSiblingPairs} sibling pairs overlap (red), {bvhOverlapPct|f1}% of the root box in all; still {bvhRefs} references, one per triangle. A ray through a red patch may have to descend both children. This tree costs {sahCost|f2} by the SAH.',
        ],
        why: 'Large overlap is the classic sign of a bad split; the SAH exists to keep it small.',
        hidesPanel: true,
      },
    },
    {
      title: 'The trade, counted',
      panel: 'structures',
      structure: 'kd',
      narration: [
        'References per triangle, measured here: BVH 1, kd-tree {kdRefsPerTri|f2}, grid {gridRefsPerTri|f2}, quadtree {quadRefsPerTri|f2}.',
        'One leaf per triangle is why a BVH refits in O(n) when objects move (only boxes grow; nothing has to move between cells), while a kd-tree must be rebuilt; and it is what RTX, RDNA and Apple GPUs traverse in hardware. A kd-tree never overlaps, which can make static traces a little faster.',
        'Points cannot straddle a plane, so for point data a kd-tree or octree has no duplicates at all: there it is the cleaner fit.',
      ],
    },
  ],
};
