/**
 * The slab test as a program a learner can step through, line by line (lesson 2): the code listing shown beside the
 * 2D view, and a trace of its execution for one ray and one box: which line runs, and the values of tNear, tFar,
 * tEnter and tExit after it. This is the textbook test (with an explicit branch for an axis-parallel ray, so no
 * 0 * Infinity appears), not the core's padded, rounding-safe one; both agree away from the box's faces.
 * Pure functions, no DOM.
 */

/** The listing, one string per line; trace steps point at these lines (0-based). */
export const SLAB_CODE: readonly string[] = [
  'function slabTest(origin, dir, boxMin, boxMax) {',
  '  let tEnter = 0, tExit = Infinity;          // the part of the ray still inside',
  '  for (const axis of [0, 1, 2]) {',
  '    if (dir[axis] === 0) {                    // parallel to this slab:',
  '      if (origin[axis] < boxMin[axis] || origin[axis] > boxMax[axis]) return MISS;',
  '      continue;                               // inside it for every t',
  '    }',
  '    let tNear = (boxMin[axis] - origin[axis]) / dir[axis];',
  '    let tFar = (boxMax[axis] - origin[axis]) / dir[axis];',
  '    if (tNear > tFar) [tNear, tFar] = [tFar, tNear]; // the ray runs toward -axis',
  '    tEnter = Math.max(tEnter, tNear);',
  '    tExit = Math.min(tExit, tFar);',
  '    if (tEnter > tExit) return MISS;          // the intervals do not overlap',
  '  }',
  '  return [tEnter, tExit];                     // HIT: inside all three slabs',
  '}',
];

export const SLAB_LINES = {
  init: 1,
  loop: 2,
  parallel: 3,
  parallelMiss: 4,
  parallelContinue: 5,
  near: 7,
  far: 8,
  swap: 9,
  enter: 10,
  exit: 11,
  check: 12,
  hit: 14,
} as const;

export interface SlabStep {
  line: number;
  axis: number;
  tNear: number;
  tFar: number;
  tEnter: number;
  tExit: number;
  /** This step swapped tNear and tFar. */
  swapped: boolean;
  /** Set on the last step. */
  result?: 'hit' | 'miss';
}

/** Per-axis interval [tNear, tFar] of the ray inside each slab (after the swap), for drawing. */
export interface SlabInterval {
  axis: number;
  tNear: number;
  tFar: number;
  swapped: boolean;
  parallel: boolean;
  /** For a parallel axis: the origin lies between the two planes. */
  inside: boolean;
}

export function slabIntervals(
  o: readonly number[],
  d: readonly number[],
  min: ArrayLike<number>,
  max: ArrayLike<number>,
): SlabInterval[] {
  const out: SlabInterval[] = [];
  for (let axis = 0; axis < 3; axis++) {
    if (d[axis] === 0) {
      const inside = o[axis] >= min[axis] && o[axis] <= max[axis];
      out.push({
        axis,
        tNear: inside ? -Infinity : NaN,
        tFar: inside ? Infinity : NaN,
        swapped: false,
        parallel: true,
        inside,
      });
      continue;
    }
    let tNear = (min[axis] - o[axis]) / d[axis];
    let tFar = (max[axis] - o[axis]) / d[axis];
    const swapped = tNear > tFar;
    if (swapped) [tNear, tFar] = [tFar, tNear];
    out.push({ axis, tNear, tFar, swapped, parallel: false, inside: true });
  }
  return out;
}

/** The execution trace of SLAB_CODE for one ray and box. */
export function slabTrace(
  o: readonly number[],
  d: readonly number[],
  min: ArrayLike<number>,
  max: ArrayLike<number>,
): SlabStep[] {
  const steps: SlabStep[] = [];
  let tEnter = 0;
  let tExit = Infinity;
  let tNear = NaN;
  let tFar = NaN;
  const at = (line: number, axis: number, swapped = false, result?: 'hit' | 'miss') =>
    steps.push({ line, axis, tNear, tFar, tEnter, tExit, swapped, ...(result ? { result } : {}) });
  at(SLAB_LINES.init, -1);
  for (let axis = 0; axis < 3; axis++) {
    tNear = NaN;
    tFar = NaN;
    at(SLAB_LINES.loop, axis);
    at(SLAB_LINES.parallel, axis);
    if (d[axis] === 0) {
      if (o[axis] < min[axis] || o[axis] > max[axis]) {
        at(SLAB_LINES.parallelMiss, axis, false, 'miss');
        return steps;
      }
      at(SLAB_LINES.parallelContinue, axis);
      continue;
    }
    tNear = (min[axis] - o[axis]) / d[axis];
    at(SLAB_LINES.near, axis);
    tFar = (max[axis] - o[axis]) / d[axis];
    at(SLAB_LINES.far, axis);
    const swapped = tNear > tFar;
    if (swapped) [tNear, tFar] = [tFar, tNear];
    at(SLAB_LINES.swap, axis, swapped);
    tEnter = Math.max(tEnter, tNear);
    at(SLAB_LINES.enter, axis);
    tExit = Math.min(tExit, tFar);
    at(SLAB_LINES.exit, axis);
    if (tEnter > tExit) {
      at(SLAB_LINES.check, axis, false, 'miss');
      return steps;
    }
    at(SLAB_LINES.check, axis);
  }
  at(SLAB_LINES.hit, -1, false, 'hit');
  return steps;
}

/** The line number where the trace first swaps (or -1), for "jump to the swap". */
export function firstSwap(trace: readonly SlabStep[]): number {
  return trace.findIndex((s) => s.swapped);
}
