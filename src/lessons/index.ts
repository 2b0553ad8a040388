/** The lessons in order, and the tour. Add a lesson here after writing it in ./content (docs/lessons.md). */
import { beyondRays } from './content/beyond-rays';
import { lbvhLesson } from './content/lbvh';
import { twoLevel } from './content/two-level';
import { refitRebuild } from './content/refit-rebuild';
import { structuresLesson } from './content/structures';
import { bruteForce } from './content/brute-force';
import { checkYourself } from './content/check-yourself';
import { medianSplit } from './content/median-split';
import { numbers } from './content/numbers';
import { pitfalls } from './content/pitfalls';
import { pruning } from './content/pruning';
import { sahLesson } from './content/sah';
import { slabTest } from './content/slab-test';
import { tour } from './content/tour';
import { traversal } from './content/traversal';
import { wideBvh } from './content/wide-bvh';
import type { Lesson } from './types';

export const LESSONS: readonly Lesson[] = [
  // First half (#17).
  bruteForce,
  slabTest,
  pruning,
  medianSplit,
  sahLesson,
  traversal,
  numbers,
  // Second half (#23), in the article's order: pitfalls, wide BVHs, check yourself (lessons2a); LBVH, two levels,
  // refit + rebuild, BVH vs other structures, beyond rays (lessons2b).
  pitfalls,
  lbvhLesson,
  wideBvh,
  twoLevel,
  refitRebuild,
  structuresLesson,
  beyondRays,
  checkYourself,
];
export const TOUR: Lesson = tour;

export function findLesson(id: string | null): Lesson | undefined {
  if (id === null) return undefined;
  return id === TOUR.id ? TOUR : LESSONS.find((l) => l.id === id);
}
