/**
 * A tiny seeded pseudo-random generator for the procedural scenes, so that every scene is the same
 * on every machine and every run (the gallery's pictures and the tests' counts never drift).
 * The mixing is the well-known "mulberry32" construction: 32-bit state, Weyl increment, xor-shift-multiply.
 */

export type Random = () => number;

/** Returns a generator of floats in [0, 1), fully determined by `seed`. */
export function seededRandom(seed: number): Random {
  let state = seed >>> 0;
  return () => {
    state = (state + 0x6d2b79f5) >>> 0;
    let t = state;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

/** A float in [lo, hi). */
export function between(rand: Random, lo: number, hi: number): number {
  return lo + (hi - lo) * rand();
}
