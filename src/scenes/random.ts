/**
 * A tiny seeded pseudo-random generator for the procedural scenes, so that every scene is the same
 * on every machine and every run (the gallery's pictures and the tests' counts never drift).
 * The mixing is the well-known "mulberry32" construction: 32-bit state, Weyl increment, xor-shift-multiply.
 */
import { mulberry32 } from '../core/random';

export type Random = () => number;

/** Returns a generator of floats in [0, 1), fully determined by `seed`. */
export const seededRandom = mulberry32;

/** A float in [lo, hi). */
export function between(rand: Random, lo: number, hi: number): number {
  return lo + (hi - lo) * rand();
}
