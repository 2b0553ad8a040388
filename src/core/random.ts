/**
 * The project's one seeded pseudo-random generator (mulberry32: 32-bit state, Weyl increment,
 * xor-shift-multiply). Scenes, rays, benchmarks and tests use it so that every run on every machine
 * sees the same numbers.
 */

/** A generator of floats in [0, 1), fully determined by `seed`. */
export function mulberry32(seed: number): () => number {
  let state = seed >>> 0;
  return () => {
    state = (state + 0x6d2b79f5) >>> 0;
    let t = state;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}
