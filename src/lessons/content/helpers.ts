/** Small helpers for writing lessons: rays, "about 10^k" choices, ray comparison. */
import type { Facts } from '../facts';
import type { Choice, LessonRay, ResolvedState, Vec3 } from '../types';

export function ray(origin: Vec3, direction: Vec3): LessonRay {
  return { origin, direction };
}

/** True when v is within half an order of magnitude of `target` (the right bucket of "about 6, 60 or 600"). */
export function near(v: number | undefined, target: number): boolean {
  return v !== undefined && v > 0 && Math.abs(Math.log10(v) - Math.log10(target)) < 0.5;
}

/** "about 6 / 60 / 600" style choices over a fact, judged on its live value. */
export function aboutChoices(fact: keyof Facts, targets: number[], unit: string): Choice[] {
  return targets.map((t) => ({
    label: `about ${t.toLocaleString('en-US')} ${unit}`,
    correct: (f: Facts) => near(f[fact] as number | undefined, t),
  }));
}

/** Magnitude buckets 10^e for huge counts: "about a million / billion / trillion". */
export function magnitudeChoices(fact: keyof Facts): Choice[] {
  const names: [number, string][] = [
    [6, 'about a million (10^6)'],
    [9, 'about a billion (10^9)'],
    [12, 'about a trillion (10^12)'],
  ];
  return names.map(([e, label]) => ({
    label,
    correct: (f: Facts) => {
      const v = f[fact] as number | undefined;
      return v !== undefined && v > 0 && Math.abs(Math.log10(v) - e) <= 1.5;
    },
  }));
}

export function sameRay(a: LessonRay | null, b: LessonRay | null): boolean {
  if (!a || !b) return a === b;
  return a.origin.every((v, i) => v === b.origin[i]) && a.direction.every((v, i) => v === b.direction[i]);
}

/** A task helper: the state's ray is not the given one. */
export const rayChanged = (from: LessonRay) => (_f: Facts, s: ResolvedState) => s.ray !== null && !sameRay(s.ray, from);

/** a / b for two facts (NaN when either is absent, so a choice judged on it is not right). */
export function ratio(a: number | undefined, b: number | undefined): number {
  return (a ?? NaN) / (b ?? NaN);
}

/** The live number a range question is judged on: a fact, or a figure worked out from facts (a ratio). */
export type Measured = keyof Facts | ((f: Facts) => number | undefined);

/**
 * The three-range prediction: one choice below `lo`, one from `lo` to `hi` (both included), one above `hi`, judged
 * on the live value. An unmeasured value (absent or NaN) makes no choice right, so a missing fact is never
 * rewarded as "the smallest". `descending` lists the choices from the top range down.
 */
export function rangeChoices(
  value: Measured,
  [lo, hi]: [number, number],
  labels: { below: string; between: string; above: string },
  descending = false,
): Choice[] {
  const read = (f: Facts): number => {
    const v = typeof value === 'function' ? value(f) : (f[value] as number | undefined);
    return typeof v === 'number' ? v : NaN;
  };
  const choices: Choice[] = [
    { label: labels.below, correct: (f) => read(f) < lo },
    { label: labels.between, correct: (f) => read(f) >= lo && read(f) <= hi },
    { label: labels.above, correct: (f) => read(f) > hi },
  ];
  return descending ? choices.reverse() : choices;
}
