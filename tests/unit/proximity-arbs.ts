/** Shared arbitraries of the proximity queries' property tests (core and WASM parity). */
import fc from 'fast-check';

/** Rigid: unit quaternion rotation + translation; permute: exact axis permutation with signs; affine: anything. */
export const transformArb: fc.Arbitrary<number[]> = fc.oneof(
  fc
    .tuple(
      fc.double({ min: -1, max: 1, noNaN: true }),
      fc.double({ min: -1, max: 1, noNaN: true }),
      fc.double({ min: -1, max: 1, noNaN: true }),
      fc.double({ min: -1, max: 1, noNaN: true }),
      fc.tuple(fc.integer({ min: -3, max: 3 }), fc.integer({ min: -3, max: 3 }), fc.integer({ min: -3, max: 3 })),
    )
    .filter(([w, x, y, z]) => w * w + x * x + y * y + z * z > 0.01)
    .map(([w0, x0, y0, z0, t]) => {
      const n = Math.hypot(w0, x0, y0, z0);
      const [w, x, y, z] = [w0 / n, x0 / n, y0 / n, z0 / n];
      return [
        1 - 2 * (y * y + z * z),
        2 * (x * y - w * z),
        2 * (x * z + w * y),
        t[0] / 2,
        2 * (x * y + w * z),
        1 - 2 * (x * x + z * z),
        2 * (y * z - w * x),
        t[1] / 2,
        2 * (x * z - w * y),
        2 * (y * z + w * x),
        1 - 2 * (x * x + y * y),
        t[2] / 2,
      ];
    }),
  fc
    .tuple(
      fc.constantFrom([0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]),
      fc.tuple(fc.constantFrom(1, -1), fc.constantFrom(1, -1), fc.constantFrom(1, -1)),
      fc.tuple(fc.integer({ min: -2, max: 2 }), fc.integer({ min: -2, max: 2 }), fc.integer({ min: -2, max: 2 })),
    )
    .map(([perm, sg, t]) => {
      const m = new Array<number>(12).fill(0);
      for (let r = 0; r < 3; r++) {
        m[4 * r + perm[r]] = sg[r];
        m[4 * r + 3] = t[r];
      }
      return m;
    }),
  fc.array(fc.double({ min: -2, max: 2, noNaN: true }), { minLength: 12, maxLength: 12 }),
);
