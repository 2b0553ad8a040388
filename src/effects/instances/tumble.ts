/**
 * The motion of the instance scene, a pure function of time (no DOM; the worker, the benchmark and the tests run it):
 * rigid instances tumbling about seeded axes while drifting on seeded circles inside a box, written straight into
 * the row-major 3x4 object-to-world transforms the TLAS takes (src/core/instances.ts). Scales are uniform per
 * instance but differ between instances, and some instances are mirrored, so the two-level queries' handling of
 * scale and orientation is exercised by the scene too.
 */
import { mulberry32 } from '../../core/random';

export interface Tumble {
  count: number;
  /** Per instance: axis (3), angular speed, start angle, scale (signed: negative = mirrored), orbit centre (3),
   * orbit radius, orbit speed, orbit phase: 13 numbers. */
  params: Float64Array;
}

const P = 13;

/** `count` instances spread over a cube of half-size `extent`, each scaled to about `size`. */
export function makeTumble(count: number, seed: number, extent: number, size: number): Tumble {
  const r = mulberry32(seed);
  const params = new Float64Array(P * count);
  for (let i = 0; i < count; i++) {
    const o = P * i;
    const z = 2 * r() - 1;
    const phi = 2 * Math.PI * r();
    const s = Math.sqrt(1 - z * z);
    params[o] = s * Math.cos(phi);
    params[o + 1] = s * Math.sin(phi);
    params[o + 2] = z;
    params[o + 3] = 0.4 + 1.6 * r();
    params[o + 4] = 2 * Math.PI * r();
    params[o + 5] = size * (0.6 + 0.8 * r()) * (r() < 0.15 ? -1 : 1);
    params[o + 6] = (2 * r() - 1) * extent;
    params[o + 7] = (2 * r() - 1) * extent;
    params[o + 8] = (2 * r() - 1) * extent;
    params[o + 9] = extent * 0.15 * r();
    params[o + 10] = 0.2 + 0.6 * r();
    params[o + 11] = 2 * Math.PI * r();
    params[o + 12] = 0;
  }
  return { count, params };
}

/** Writes the transforms at time `time` (seconds) into out (12 per instance). */
export function tumbleAt(m: Tumble, time: number, out: Float64Array): void {
  const p = m.params;
  for (let i = 0; i < m.count; i++) {
    const o = P * i;
    const ax = p[o],
      ay = p[o + 1],
      az = p[o + 2];
    const a = p[o + 4] + p[o + 3] * time;
    const c = Math.cos(a);
    const s = Math.sin(a);
    const k = 1 - c;
    const sc = p[o + 5];
    const orbit = p[o + 11] + p[o + 10] * time;
    const tx = p[o + 6] + p[o + 9] * Math.cos(orbit);
    const ty = p[o + 7] + p[o + 9] * Math.sin(orbit);
    const tz = p[o + 8] + p[o + 9] * Math.sin(0.7 * orbit);
    // Rodrigues' rotation matrix times the (signed, uniform) scale.
    const w = 12 * i;
    out[w] = (c + ax * ax * k) * sc;
    out[w + 1] = (ax * ay * k - az * s) * sc;
    out[w + 2] = (ax * az * k + ay * s) * sc;
    out[w + 3] = tx;
    out[w + 4] = (ay * ax * k + az * s) * sc;
    out[w + 5] = (c + ay * ay * k) * sc;
    out[w + 6] = (ay * az * k - ax * s) * sc;
    out[w + 7] = ty;
    out[w + 8] = (az * ax * k - ay * s) * sc;
    out[w + 9] = (az * ay * k + ax * s) * sc;
    out[w + 10] = (c + az * az * k) * sc;
    out[w + 11] = tz;
  }
}

/**
 * A sphere that holds every instance's world box at every time (the orbits never line up again, so no sampling could
 * be complete). An instance's translation stays within its orbit radius of the orbit centre on each axis (cos, sin
 * and sin of the orbit angle are at most 1), and its points within |scale| * (its mesh's radius) of the translation,
 * so its box stays in the cube of that half-size about the orbit centre; the sphere holds every cube's corners.
 * `meshRadius[i]`: the largest distance of instance i's mesh's vertices from its object-space origin.
 */
export function tumbleSphere(
  m: Tumble,
  meshRadius: ArrayLike<number>,
): { center: [number, number, number]; radius: number } {
  const p = m.params;
  const half = new Float64Array(m.count);
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < m.count; i++) {
    const o = P * i;
    half[i] = Math.abs(p[o + 9]) + Math.abs(p[o + 5]) * meshRadius[i];
    for (let a = 0; a < 3; a++) {
      lo[a] = Math.min(lo[a], p[o + 6 + a] - half[i]);
      hi[a] = Math.max(hi[a], p[o + 6 + a] + half[i]);
    }
  }
  const center: [number, number, number] = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])];
  let r2 = 0;
  for (let i = 0; i < m.count; i++) {
    let d2 = 0;
    for (let a = 0; a < 3; a++) d2 += (Math.abs(p[P * i + 6 + a] - center[a]) + half[i]) ** 2;
    r2 = Math.max(r2, d2);
  }
  return { center, radius: Math.sqrt(r2) };
}
