/**
 * The motions of the refit scenes, as pure functions of time (no DOM, no three.js; the worker, the benchmark and the
 * tests run them): a smooth seeded twist-and-breathe of a real mesh (every vertex moves, the topology and the tree's
 * grouping stay sensible, so refit keeps the tree good), and parts drifting apart (clusters of triangles fly off
 * along seeded directions, so a refitted tree's boxes grow and overlap: the quality ratio climbs until a rebuild).
 * Each returns the first vertex whose position came out NaN or infinite (-1 when all are finite), so a bad
 * displacement is refused naming the vertex and the last good frame stays.
 */
import { mulberry32 } from '../../core/random';
import type { Mesh } from '../../core/types';

/** Centre and largest half-extent of the referenced vertices (the scale the motions are relative to). */
export function frameOf(positions: Float32Array): { center: [number, number, number]; radius: number } {
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < positions.length; i += 3) {
    for (let a = 0; a < 3; a++) {
      const v = positions[i + a];
      if (v < lo[a]) lo[a] = v;
      if (v > hi[a]) hi[a] = v;
    }
  }
  if (!(lo[0] <= hi[0])) return { center: [0, 0, 0], radius: 1 };
  const center: [number, number, number] = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])];
  return { center, radius: Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2 || 1 };
}

/** A seeded smooth twist about the vertical axis plus a travelling breathing wave. */
export interface TwistBreathe {
  rest: Float32Array;
  center: [number, number, number];
  radius: number;
  /** Peak twist (radians) from the bottom of the mesh to the top. */
  twist: number;
  /** Peak breathing amplitude, as a fraction of the radius. */
  breathe: number;
  /** Seeded wave vector and phase of the breathing wave. */
  wave: [number, number, number, number];
}

export function makeTwistBreathe(rest: Float32Array, seed: number, twist = 0.6, breathe = 0.06): TwistBreathe {
  const { center, radius } = frameOf(rest);
  const r = mulberry32(seed);
  const k = 1.5 + r() * 2;
  const th = r() * Math.PI * 2;
  const ph = r() * Math.PI;
  const wave: [number, number, number, number] = [
    (k * Math.cos(th) * Math.sin(ph)) / radius,
    (k * Math.cos(ph)) / radius,
    (k * Math.sin(th) * Math.sin(ph)) / radius,
    r() * Math.PI * 2,
  ];
  return { rest, center, radius, twist, breathe, wave };
}

/**
 * Positions at time `time` (seconds) into `out` (same length as rest). Returns -1, or the first vertex with a
 * non-finite result.
 */
export function twistBreatheAt(m: TwistBreathe, time: number, out: Float32Array): number {
  const rest = m.rest;
  const [cx, cy, cz] = m.center;
  const inv = 1 / m.radius;
  const angle = m.twist * Math.sin(0.9 * time);
  const amp = m.breathe * m.radius;
  const [kx, ky, kz, p0] = m.wave;
  const phase = p0 + 1.7 * time;
  let bad = -1;
  for (let i = 0; i < rest.length; i += 3) {
    const x = rest[i] - cx;
    const y = rest[i + 1] - cy;
    const z = rest[i + 2] - cz;
    // Twist: rotate about the vertical axis by an angle growing with height.
    const a = angle * y * inv;
    const c = Math.cos(a);
    const s = Math.sin(a);
    // Breathe: push along the direction from the centre by a travelling wave.
    const w = 1 + (amp * Math.sin(kx * x + ky * y + kz * z + phase)) / (Math.hypot(x, y, z) + m.radius * 0.25);
    const ox = (c * x + s * z) * w + cx;
    const oy = y * w + cy;
    const oz = (c * z - s * x) * w + cz;
    out[i] = ox;
    out[i + 1] = oy;
    out[i + 2] = oz;
    if (bad < 0 && (ox - ox !== 0 || oy - oy !== 0 || oz - oz !== 0)) bad = i / 3;
  }
  return bad;
}

/** The breathing bunny's motion (its simulation and the page's framing): strong enough that a refitted tree visibly
 * drifts within a second (quality ratio ~1.3 after 10 frames). */
export function sceneTwistBreathe(rest: Float32Array): TwistBreathe {
  return makeTwistBreathe(rest, 2121, 2.0, 0.12);
}

/**
 * A sphere that holds the mesh's bounding box at every time, from the motion itself (it never repeats exactly, so no
 * sampling could be complete): the twist turns a vertex about the vertical axis through the centre, keeping its
 * distance from that axis and its height, and the breathing scales both by w = 1 + amp * sin(...) / (|p| + R/4), at
 * most 1 + amp / (|p| + R/4). So every vertex stays in the cylinder of the largest scaled axis distance H and height
 * Y, every frame's box in the box [-H, H] x [-Y, Y] x [-H, H] about the centre, and that box in this sphere.
 */
export function twistBreatheSphere(m: TwistBreathe): { center: [number, number, number]; radius: number } {
  const [cx, cy, cz] = m.center;
  const amp = m.breathe * m.radius;
  let h = 0;
  let y = 0;
  for (let i = 0; i < m.rest.length; i += 3) {
    const dx = m.rest[i] - cx;
    const dy = m.rest[i + 1] - cy;
    const dz = m.rest[i + 2] - cz;
    const grow = 1 + amp / (Math.hypot(dx, dy, dz) + m.radius * 0.25);
    h = Math.max(h, Math.hypot(dx, dz) * grow);
    y = Math.max(y, Math.abs(dy) * grow);
  }
  return { center: [cx, cy, cz], radius: Math.sqrt(2 * h * h + y * y) };
}

/** Triangles grouped into clusters that drift apart, each along its own seeded direction. */
export interface DriftApart {
  /** Non-indexed rest positions (9 floats per triangle: drifting parts must not share vertices). */
  rest: Float32Array;
  /** Cluster of each triangle. */
  clusterOf: Uint16Array;
  /** Velocity of each cluster, 3 floats, in radii per second. */
  velocity: Float32Array;
  radius: number;
}

/**
 * Splits a mesh into `clusters` spatial groups (by the seeded nearest of `clusters` random centre triangles) that
 * drift apart. The result is a triangle soup (indices expanded) with the same triangle order as the input.
 */
export function makeDriftApart(mesh: Mesh, seed: number, clusters = 24, speed = 0.25): DriftApart {
  const p = mesh.positions;
  const ix = mesh.indices;
  const n = ix ? ix.length / 3 : p.length / 9;
  const rest = new Float32Array(9 * n);
  for (let t = 0; t < n; t++) {
    for (let c = 0; c < 3; c++) {
      const v = ix ? 3 * ix[3 * t + c] : 9 * t + 3 * c;
      rest[9 * t + 3 * c] = p[v];
      rest[9 * t + 3 * c + 1] = p[v + 1];
      rest[9 * t + 3 * c + 2] = p[v + 2];
    }
  }
  const { center, radius } = frameOf(rest);
  const r = mulberry32(seed);
  const k = Math.max(1, Math.min(clusters, n));
  const seeds = new Float64Array(3 * k);
  for (let j = 0; j < k; j++) {
    const t = Math.floor(r() * n);
    seeds[3 * j] = (rest[9 * t] + rest[9 * t + 3] + rest[9 * t + 6]) / 3;
    seeds[3 * j + 1] = (rest[9 * t + 1] + rest[9 * t + 4] + rest[9 * t + 7]) / 3;
    seeds[3 * j + 2] = (rest[9 * t + 2] + rest[9 * t + 5] + rest[9 * t + 8]) / 3;
  }
  const clusterOf = new Uint16Array(n);
  for (let t = 0; t < n; t++) {
    const x = (rest[9 * t] + rest[9 * t + 3] + rest[9 * t + 6]) / 3;
    const y = (rest[9 * t + 1] + rest[9 * t + 4] + rest[9 * t + 7]) / 3;
    const z = (rest[9 * t + 2] + rest[9 * t + 5] + rest[9 * t + 8]) / 3;
    let best = 0;
    let bestD = Infinity;
    for (let j = 0; j < k; j++) {
      const d = (x - seeds[3 * j]) ** 2 + (y - seeds[3 * j + 1]) ** 2 + (z - seeds[3 * j + 2]) ** 2;
      if (d < bestD) {
        bestD = d;
        best = j;
      }
    }
    clusterOf[t] = best;
  }
  // Each cluster flies outward from the centre (plus a seeded sideways part), so clusters separate.
  const velocity = new Float32Array(3 * k);
  for (let j = 0; j < k; j++) {
    let vx = seeds[3 * j] - center[0] + (r() - 0.5) * radius;
    let vy = seeds[3 * j + 1] - center[1] + (r() - 0.5) * radius;
    let vz = seeds[3 * j + 2] - center[2] + (r() - 0.5) * radius;
    const l = Math.hypot(vx, vy, vz) || 1;
    vx /= l;
    vy /= l;
    vz /= l;
    const s = speed * radius * (0.5 + r());
    velocity[3 * j] = vx * s;
    velocity[3 * j + 1] = vy * s;
    velocity[3 * j + 2] = vz * s;
  }
  return { rest, clusterOf, velocity, radius };
}

/** Seconds for the drifting parts to fly out and come back. */
export const DRIFT_PERIOD_S = 12;
/** The drifting scene's parts and seed (its simulation, the page's framing, bench/motion.ts and the tests). */
export const DRIFT_PARTS = 24;
export const DRIFT_SEED = 2121;

/**
 * The sphere every frame of a drift cycle stays in: each vertex moves on a segment from its rest position to rest +
 * velocity * period / 2 and back, and a distance from a fixed centre is largest at a segment's ends, so the sphere
 * about the box of both ends' positions, through the farthest of them, holds every frame (not a sampled guess).
 */
export function driftApartCycleSphere(
  m: DriftApart,
  period = DRIFT_PERIOD_S,
): { center: [number, number, number]; radius: number } {
  const far = period / 2;
  const rest = m.rest;
  const v = m.velocity;
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  const each = (fn: (x: number, a: number) => void) => {
    for (let t = 0; t < m.clusterOf.length; t++) {
      const c = 3 * m.clusterOf[t];
      for (let k = 9 * t; k < 9 * t + 9; k++) {
        const a = k % 3;
        fn(rest[k], a);
        fn(rest[k] + v[c + a] * far, a);
      }
    }
  };
  each((x, a) => {
    if (x < lo[a]) lo[a] = x;
    if (x > hi[a]) hi[a] = x;
  });
  const center: [number, number, number] = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])];
  let r2 = 0;
  for (let t = 0; t < m.clusterOf.length; t++) {
    const c = 3 * m.clusterOf[t];
    for (let k = 9 * t; k < 9 * t + 9; k += 3) {
      for (const f of [0, far]) {
        const dx = rest[k] + v[c] * f - center[0];
        const dy = rest[k + 1] + v[c + 1] * f - center[1];
        const dz = rest[k + 2] + v[c + 2] * f - center[2];
        r2 = Math.max(r2, dx * dx + dy * dy + dz * dz);
      }
    }
  }
  return { center, radius: Math.sqrt(r2) };
}

/**
 * Positions at time `time` into `out`: each cluster moves along its velocity, out and back (a triangle wave of
 * period `period` seconds), so the scene can loop. Returns -1 or the first non-finite vertex.
 */
export function driftApartAt(m: DriftApart, time: number, out: Float32Array, period = DRIFT_PERIOD_S): number {
  const phase = (time / period) % 1;
  const f = (phase < 0.5 ? phase : 1 - phase) * period;
  const rest = m.rest;
  const v = m.velocity;
  let bad = -1;
  for (let t = 0; t < m.clusterOf.length; t++) {
    const c = 3 * m.clusterOf[t];
    const dx = v[c] * f;
    const dy = v[c + 1] * f;
    const dz = v[c + 2] * f;
    for (let k = 9 * t; k < 9 * t + 9; k += 3) {
      const x = rest[k] + dx;
      const y = rest[k + 1] + dy;
      const z = rest[k + 2] + dz;
      out[k] = x;
      out[k + 1] = y;
      out[k + 2] = z;
      if (bad < 0 && (x - x !== 0 || y - y !== 0 || z - z !== 0)) bad = k / 3;
    }
  }
  return bad;
}
