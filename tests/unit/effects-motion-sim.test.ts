/**
 * The motion scenes' simulations (src/effects/motion/deform.ts, src/effects/instances/tumble.ts), checked against
 * hand-derived properties: the twist-and-breathe is the rest pose at its zero phase and smooth (small time steps
 * move vertices a little), a non-finite result names its vertex, drifting parts move rigidly (every triangle of a
 * cluster by the same offset) and apart; tumbling transforms are a rotation times the instance's signed uniform
 * scale (M M^T = s^2 I, det M = s^3), so some are mirrored, and the TLAS accepts them.
 */
import { describe, expect, it } from 'vitest';
import { buildBVH } from '../../src/core/index';
import { createInstanceScene, setInstanceTransforms } from '../../src/core/instances';
import { icosphere, torus } from '../../src/core/testing/scenes';
import {
  DRIFT_PERIOD_S,
  driftApartAt,
  driftApartCycleSphere,
  frameOf,
  makeDriftApart,
  makeTwistBreathe,
  sceneTwistBreathe,
  twistBreatheAt,
  twistBreatheSphere,
} from '../../src/effects/motion/deform';
import { tumbleBlasOf, tumbleMeshes, tumbleMotion, tumbleSceneSphere } from '../../src/effects/instances/tumble-scene';
import { makeTumble, tumbleAt } from '../../src/effects/instances/tumble';
import { unionSphere } from '../../src/worker/mesh-attributes';

describe('twist and breathe', () => {
  const mesh = torus(24, 12);
  const m = makeTwistBreathe(mesh.positions, 7);
  it('moves every vertex smoothly and stays within a bounded distance of the rest pose', () => {
    const a = new Float32Array(mesh.positions.length);
    const b = new Float32Array(mesh.positions.length);
    expect(twistBreatheAt(m, 1.0, a)).toBe(-1);
    expect(twistBreatheAt(m, 1.0 + 1 / 240, b)).toBe(-1);
    const { radius } = frameOf(mesh.positions);
    let maxStep = 0;
    let maxFromRest = 0;
    let moved = 0;
    for (let i = 0; i < a.length; i += 3) {
      maxStep = Math.max(maxStep, Math.hypot(a[i] - b[i], a[i + 1] - b[i + 1], a[i + 2] - b[i + 2]));
      const d = Math.hypot(
        a[i] - mesh.positions[i],
        a[i + 1] - mesh.positions[i + 1],
        a[i + 2] - mesh.positions[i + 2],
      );
      maxFromRest = Math.max(maxFromRest, d);
      if (d > 1e-4 * radius) moved++;
    }
    expect(maxStep).toBeLessThan(0.02 * radius);
    expect(maxFromRest).toBeLessThan(1.5 * radius);
    expect(moved).toBeGreaterThan(0.9 * (a.length / 3));
  });
  it('names the first vertex that comes out non-finite', () => {
    const rest = mesh.positions.slice();
    rest[3 * 5 + 1] = NaN;
    const bad = { ...m, rest };
    expect(twistBreatheAt(bad, 0.5, new Float32Array(rest.length))).toBe(5);
  });
});

describe('drift apart', () => {
  it('moves each cluster rigidly, clusters apart, and comes back at the period', () => {
    const mesh = icosphere(3);
    const d = makeDriftApart(mesh, 3, 12);
    const out = new Float32Array(d.rest.length);
    expect(driftApartAt(d, 3, out)).toBe(-1);
    const offset = new Map<number, number[]>();
    for (let t = 0; t < d.clusterOf.length; t++) {
      for (let k = 9 * t; k < 9 * t + 9; k += 3) {
        const o = [out[k] - d.rest[k], out[k + 1] - d.rest[k + 1], out[k + 2] - d.rest[k + 2]];
        const c = d.clusterOf[t];
        const seen = offset.get(c);
        if (seen === undefined) offset.set(c, o);
        else for (let a = 0; a < 3; a++) expect(Math.abs(o[a] - seen[a])).toBeLessThan(1e-5);
      }
    }
    expect(offset.size).toBeGreaterThan(6);
    const norms = [...offset.values()].map((o) => Math.hypot(...o));
    expect(Math.min(...norms)).toBeGreaterThan(0.05);
    driftApartAt(d, 12, out);
    for (let i = 0; i < out.length; i++) expect(Math.abs(out[i] - d.rest[i])).toBeLessThan(1e-5);
  });
});

describe('tumble', () => {
  it('writes rotation x signed uniform scale transforms that the TLAS accepts, some mirrored', () => {
    const n = 400;
    const t = makeTumble(n, 11, 20, 1);
    const xf = new Float64Array(12 * n);
    tumbleAt(t, 2.5, xf);
    let mirrored = 0;
    for (let i = 0; i < n; i++) {
      const m = xf.subarray(12 * i, 12 * i + 12);
      const s = t.params[13 * i + 5];
      const rows = [0, 4, 8].map((o) => [m[o], m[o + 1], m[o + 2]]);
      for (let a = 0; a < 3; a++) {
        for (let b = 0; b < 3; b++) {
          const dot = rows[a][0] * rows[b][0] + rows[a][1] * rows[b][1] + rows[a][2] * rows[b][2];
          expect(Math.abs(dot - (a === b ? s * s : 0))).toBeLessThan(1e-9);
        }
      }
      const det =
        m[0] * (m[5] * m[10] - m[6] * m[9]) - m[1] * (m[4] * m[10] - m[6] * m[8]) + m[2] * (m[4] * m[9] - m[5] * m[8]);
      expect(Math.abs(det - s * s * s)).toBeLessThan(1e-9);
      if (det < 0) mirrored++;
    }
    expect(mirrored).toBeGreaterThan(20);
    const blas = { bvh: buildBVH(icosphere(1)), mesh: icosphere(1) };
    const scene = createInstanceScene([blas], new Array(n).fill(0), xf);
    tumbleAt(t, 2.6, xf);
    setInstanceTransforms(scene, xf);
    expect(scene.tlas.nodeCount).toBe(2 * n - 1);
  });
});

describe('framing a moving scene', () => {
  it("the drift cycle's sphere holds every vertex at every frame, and is no bigger than the farthest one needs", () => {
    const m = makeDriftApart(torus(16, 8), 5, 6);
    const s = driftApartCycleSphere(m);
    const out = new Float32Array(m.rest.length);
    let farthest = 0;
    // Every frame of the cycle at 30 frames per second, and a few times between frames.
    for (let k = 0; k <= DRIFT_PERIOD_S * 30; k += 0.5) {
      driftApartAt(m, k / 30, out);
      for (let i = 0; i < out.length; i += 3) {
        const d = Math.hypot(out[i] - s.center[0], out[i + 1] - s.center[1], out[i + 2] - s.center[2]);
        expect(d).toBeLessThanOrEqual(s.radius * (1 + 1e-6));
        farthest = Math.max(farthest, d);
      }
    }
    // At half the period the parts are farthest out: a vertex there touches the sphere.
    expect(farthest).toBeGreaterThan(s.radius * (1 - 1e-6));
  });

  /** Largest distance from `c` of a corner of the box [lo, hi]. */
  const farCorner = (lo: number[], hi: number[], c: number[]) =>
    Math.hypot(...[0, 1, 2].map((a) => Math.max(Math.abs(lo[a] - c[a]), Math.abs(hi[a] - c[a]))));

  it("the breathing bunny's sphere holds the mesh's box at every frame of a minute, and is not much bigger", () => {
    const mesh = torus(24, 12);
    const m = sceneTwistBreathe(mesh.positions);
    const s = twistBreatheSphere(m);
    const out = new Float32Array(mesh.positions.length);
    let farthest = 0;
    // The motion never repeats: every frame of a minute at 30 frames per second, and half-frames.
    for (let k = 0; k <= 60 * 30; k += 0.5) {
      expect(twistBreatheAt(m, k / 30, out)).toBe(-1);
      const lo = [Infinity, Infinity, Infinity];
      const hi = [-Infinity, -Infinity, -Infinity];
      for (let i = 0; i < out.length; i++) {
        lo[i % 3] = Math.min(lo[i % 3], out[i]);
        hi[i % 3] = Math.max(hi[i % 3], out[i]);
      }
      const d = farCorner(lo, hi, s.center);
      expect(d).toBeLessThanOrEqual(s.radius * (1 + 1e-6));
      farthest = Math.max(farthest, d);
    }
    expect(farthest).toBeGreaterThan(s.radius * 0.9);
  });

  it("the tumbling scene's sphere holds every instance's world box at every sampled time, and is not much bigger", async () => {
    const meshes = await tumbleMeshes();
    const s = tumbleSceneSphere(meshes);
    const motion = tumbleMotion();
    const blasOf = tumbleBlasOf(motion.count);
    const xf = new Float64Array(12 * motion.count);
    let farthest = 0;
    // Two minutes, every 0.5 s (the world boxes from every vertex of every instance).
    for (let t = 0; t <= 120; t += 0.5) {
      tumbleAt(motion, t, xf);
      for (let i = 0; i < motion.count; i++) {
        const p = meshes[blasOf[i]].positions;
        const lo = [Infinity, Infinity, Infinity];
        const hi = [-Infinity, -Infinity, -Infinity];
        for (let v = 0; v < p.length; v += 3) {
          for (let a = 0; a < 3; a++) {
            const w = xf[12 * i + 4 * a] * p[v] + xf[12 * i + 4 * a + 1] * p[v + 1] + xf[12 * i + 4 * a + 2] * p[v + 2];
            const x = w + xf[12 * i + 4 * a + 3];
            if (x < lo[a]) lo[a] = x;
            if (x > hi[a]) hi[a] = x;
          }
        }
        const d = farCorner(lo, hi, s.center);
        expect(d).toBeLessThanOrEqual(s.radius * (1 + 1e-9));
        farthest = Math.max(farthest, d);
      }
    }
    expect(farthest).toBeGreaterThan(s.radius * 0.9);
  });

  it('the union of two spheres holds both and touches each', () => {
    const a = { center: [0, 0, 0] as [number, number, number], radius: 1 };
    const b = { center: [4, 0, 3] as [number, number, number], radius: 2 };
    // Hand-computed: the centres are 5 apart, so the union spans from -1 to 7 along their line: radius 4.
    const u = unionSphere(a, b);
    expect(u.radius).toBeCloseTo(4, 12);
    expect(u.center[0]).toBeCloseTo(2.4, 12);
    expect(u.center[2]).toBeCloseTo(1.8, 12);
    expect(unionSphere(a, { center: [0.5, 0, 0], radius: 0.2 })).toBe(a);
  });
});
