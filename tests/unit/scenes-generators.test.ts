/**
 * The procedural scenes give their documented triangle counts and stay inside their documented bounds,
 * deterministically; each teaching scene has the property it is there to teach; every scene builds with
 * its own default settings.
 */
import { describe, expect, it } from 'vitest';
import { buildBVH, validateMesh } from '../../src/core/index';
import type { Mesh } from '../../src/core/types';
import { findScene, SCENES } from '../../src/scenes/registry';
import { TEACHING_BOUNDS, TEACHING_TRIANGLES, teachingMesh, type TeachingKind } from '../../src/scenes/teaching';
import { tessellatedMesh } from '../../src/scenes/tessellated-mesh';
import { planTeapot, planTorusKnot, teapotTriangles } from '../../src/scenes/tessellated';

const triangleCount = (m: Mesh) => (m.indices ? m.indices.length : m.positions.length / 3) / 3;

function bounds(m: Mesh): number[] {
  const b = [Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity];
  for (let i = 0; i < m.positions.length; i++) {
    const a = i % 3;
    b[a] = Math.min(b[a], m.positions[i]);
    b[a + 3] = Math.max(b[a + 3], m.positions[i]);
  }
  return b;
}

/** Vertex k (0..2) of triangle t as [x, y, z]. */
function vertex(m: Mesh, t: number, k: number): number[] {
  const v = m.indices ? m.indices[3 * t + k] : 3 * t + k;
  return [m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]];
}

const KINDS = Object.keys(TEACHING_TRIANGLES) as TeachingKind[];

describe('teaching scenes', () => {
  it.each(KINDS)('%s has its documented triangle count, inside the documented bounds, and is valid', (kind) => {
    const m = teachingMesh(kind, 7);
    validateMesh(m);
    expect(triangleCount(m)).toBe(TEACHING_TRIANGLES[kind]);
    const b = bounds(m);
    for (let a = 0; a < 3; a++) {
      expect(b[a]).toBeGreaterThanOrEqual(TEACHING_BOUNDS[a]);
      expect(b[a + 3]).toBeLessThanOrEqual(TEACHING_BOUNDS[a + 3]);
    }
    // Spread across the box, not a speck: x spans more than half of it.
    expect(b[3] - b[0]).toBeGreaterThan(1);
  });

  it.each(KINDS)('%s is deterministic for a seed and differs between seeds', (kind) => {
    const a = teachingMesh(kind, 7);
    expect(teachingMesh(kind, 7)).toEqual(a);
    expect(Array.from(teachingMesh(kind, 8).positions)).not.toEqual(Array.from(a.positions));
  });

  it('the flat scene lies in the plane y = 0 and has no zero-area triangles', () => {
    const m = teachingMesh('flat', 7);
    for (let i = 1; i < m.positions.length; i += 3) expect(m.positions[i]).toBe(0);
    for (let t = 0; t < triangleCount(m); t++) {
      const [a, b, c] = [vertex(m, t, 0), vertex(m, t, 1), vertex(m, t, 2)];
      const cross = (b[0] - a[0]) * (c[2] - a[2]) - (b[2] - a[2]) * (c[0] - a[0]);
      expect(Math.abs(cross)).toBeGreaterThan(1e-4);
    }
  });

  it('centroid-fan: every triangle has its vertex mean and its box centre exactly at the origin', () => {
    const m = teachingMesh('centroid-fan', 7);
    for (let t = 0; t < triangleCount(m); t++) {
      const vs = [vertex(m, t, 0), vertex(m, t, 1), vertex(m, t, 2)];
      for (let a = 0; a < 3; a++) {
        const xs = vs.map((v) => v[a]);
        expect(xs[0] + xs[1] + xs[2]).toBe(0);
        expect(Math.min(...xs) + Math.max(...xs)).toBe(0);
      }
    }
  });

  it('cluster-outlier: one object (4 triangles) sits far from all the others', () => {
    const m = teachingMesh('cluster-outlier', 7);
    const n = triangleCount(m);
    const centre = (t: number) =>
      [0, 1, 2].map((a) => (vertex(m, t, 0)[a] + vertex(m, t, 1)[a] + vertex(m, t, 2)[a]) / 3);
    const far = [];
    for (let t = 0; t < n; t++) if (Math.hypot(...centre(t).map((c) => c + 0.65)) > 1) far.push(t);
    expect(far).toEqual([n - 4, n - 3, n - 2, n - 1]);
  });

  it('slivers are long and thin: length >= 1.2 and area / length^2 below 0.025', () => {
    const m = teachingMesh('slivers', 7);
    for (let t = 0; t < triangleCount(m); t++) {
      const [a, b, c] = [vertex(m, t, 0), vertex(m, t, 1), vertex(m, t, 2)];
      const e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
      const e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
      const len = Math.hypot(...e1);
      const cr = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]];
      const area = Math.hypot(...cr) / 2;
      expect(len).toBeGreaterThanOrEqual(1.2);
      expect(area / (len * len)).toBeLessThan(0.025);
      expect(area).toBeGreaterThan(0);
    }
  });
});

describe('scale scenes', () => {
  it('round torus-knot targets give exactly that many triangles', () => {
    for (const n of [1_000, 10_000, 100_000, 250_000, 1_000_000, 2_000_000]) expect(planTorusKnot(n).triangles).toBe(n);
  });

  it('any torus-knot target is met within 2%', () => {
    for (let n = 1_000; n <= 2_000_000; n = Math.round(n * 1.37) + 1) {
      const plan = planTorusKnot(n);
      expect(plan.triangles).toBe(2 * plan.tubularSegments * plan.radialSegments);
      expect(Math.abs(plan.triangles - n) / n).toBeLessThan(0.02);
    }
  });

  it('the teapot plan picks the segment count whose triangle count is nearest the target', () => {
    for (const n of [1_000, 10_000, 37_000, 100_000, 1_000_000]) {
      const { segments, triangles } = planTeapot(n);
      expect(triangles).toBe(teapotTriangles(segments));
      for (const s of [segments - 1, segments + 1]) {
        expect(Math.abs(teapotTriangles(s) - n)).toBeGreaterThanOrEqual(Math.abs(triangles - n));
      }
    }
  });

  it.each([
    ['torus-knot', 1_000],
    ['torus-knot', 10_000],
    ['teapot', 1_000],
    ['teapot', 10_000],
  ] as const)('three.js %s at %i triangles has the planned count and sane bounds', async (shape, n) => {
    const m = tessellatedMesh(shape, n);
    validateMesh(m);
    const scene = findScene(`${shape}-${n / 1000}k`)!;
    expect(triangleCount(m)).toBe(scene.triangles);
    const b = bounds(m);
    // Torus knot of radius 1 and tube 0.3: within about 1.6 of the origin. Teapot of size 1: about 3 wide.
    for (let a = 0; a < 3; a++) {
      expect(b[a + 3] - b[a]).toBeGreaterThan(0.5);
      expect(Math.max(Math.abs(b[a]), Math.abs(b[a + 3]))).toBeLessThan(shape === 'teapot' ? 3.5 : 1.8);
    }
  });
});

describe('every small scene builds with its default settings', () => {
  const small = SCENES.filter((s) => s.category === 'teaching' || s.id === 'bunny' || s.id.endsWith('-1k'));
  it.each(small.map((s) => [s.id, s] as const))('%s', async (_id, scene) => {
    const mesh = await scene.load();
    expect(triangleCount(mesh)).toBe(scene.triangles);
    const bvh = buildBVH(mesh, scene.build);
    expect(bvh.triangleCount).toBe(scene.triangles);
    expect(bvh.nodeCount).toBeGreaterThan(1);
  });
});
