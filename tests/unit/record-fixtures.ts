/**
 * Shared fixtures of the record/timeline/worker tests: seeded random meshes built to provoke the hard cases (shared
 * vertices on a coarse grid so ties in t and axis-aligned faces happen, duplicate and zero-area triangles) and rays
 * (outside and inside, axis-parallel, finite tMax), plus an in-memory event sink.
 */
import { mulberry32 } from '../../src/core/random';
import fc from 'fast-check';
import type { Mesh, Strategy, TriangleTest } from '../../src/core/types';
import type { Ray } from '../../src/core';
import { EventWriter, type EventBatch } from '../../src/worker/event-codec';

export const STRATEGIES: readonly Strategy[] = ['median', 'sah-sweep', 'sah-binned', 'lbvh'];
export const TESTS: readonly TriangleTest[] = ['watertight', 'moller'];

export const rng = mulberry32;

/** A random mesh of n triangles; `grid` snaps coordinates to multiples of 1/4 (ties, flat boxes). */
export function randomMesh(seed: number, n: number, grid: boolean, indexed: boolean): Mesh {
  const r = rng(seed);
  const coord = () => (grid ? Math.round((r() * 2 - 1) * 8) / 4 : (r() * 2 - 1) * 2);
  const tris: number[] = [];
  for (let i = 0; i < n; i++) {
    const kind = r();
    if (kind < 0.08 && i > 0) {
      // Duplicate of an earlier triangle: equal t, the lower index must win.
      const j = Math.floor(r() * i);
      for (let k = 0; k < 9; k++) tris.push(tris[9 * j + k]);
    } else if (kind < 0.12) {
      // Zero-area (all three vertices on a line).
      const ax = coord(),
        ay = coord(),
        az = coord();
      for (let k = 0; k < 3; k++) tris.push(ax + k * 0.25, ay, az);
    } else {
      // A smallish triangle around a random centre.
      const cx = coord(),
        cy = coord(),
        cz = coord();
      const s = grid ? 0.5 : 0.6;
      for (let k = 0; k < 3; k++) {
        tris.push(cx + (grid ? Math.round((r() * 2 - 1) * 2) / 4 : (r() * 2 - 1) * s));
        tris.push(cy + (grid ? Math.round((r() * 2 - 1) * 2) / 4 : (r() * 2 - 1) * s));
        tris.push(cz + (grid ? Math.round((r() * 2 - 1) * 2) / 4 : (r() * 2 - 1) * s));
      }
    }
  }
  const soup = new Float32Array(tris);
  if (!indexed) return { positions: soup, indices: null };
  // Weld identical vertices so triangles share edges (the watertight case).
  const map = new Map<string, number>();
  const pos: number[] = [];
  const idx = new Uint32Array(3 * n);
  for (let v = 0; v < 3 * n; v++) {
    const key = `${soup[3 * v]},${soup[3 * v + 1]},${soup[3 * v + 2]}`;
    let id = map.get(key);
    if (id === undefined) {
      id = pos.length / 3;
      map.set(key, id);
      pos.push(soup[3 * v], soup[3 * v + 1], soup[3 * v + 2]);
    }
    idx[v] = id;
  }
  return { positions: new Float32Array(pos), indices: idx };
}

export function randomRays(seed: number, count: number): Ray[] {
  const r = rng(seed ^ 0x9e3779b9);
  const rays: Ray[] = [];
  for (let i = 0; i < count; i++) {
    const kind = r();
    let ox: number, oy: number, oz: number;
    if (kind < 0.2) {
      ox = (r() * 2 - 1) * 1.5;
      oy = (r() * 2 - 1) * 1.5;
      oz = (r() * 2 - 1) * 1.5;
    } else {
      const th = r() * Math.PI * 2;
      const ph = Math.acos(2 * r() - 1);
      ox = 5 * Math.sin(ph) * Math.cos(th);
      oy = 5 * Math.sin(ph) * Math.sin(th);
      oz = 5 * Math.cos(ph);
    }
    const tx = (r() * 2 - 1) * 1.5;
    const ty = (r() * 2 - 1) * 1.5;
    const tz = (r() * 2 - 1) * 1.5;
    let dx = tx - ox,
      dy = ty - oy,
      dz = tz - oz;
    // Axis-parallel components (infinite inverse direction) now and then.
    if (r() < 0.15) dx = 0;
    if (r() < 0.15) dy = 0;
    if (dx === 0 && dy === 0 && dz === 0) dz = 1;
    const tMax = r() < 0.25 ? 0.5 + r() * 5 : Infinity;
    rays.push({ ox, oy, oz, dx, dy, dz, tMin: r() < 0.1 ? 0.5 : 0, tMax });
  }
  return rays;
}

export const meshCase = fc.record({
  seed: fc.integer({ min: 0, max: 0x7fffffff }),
  n: fc.integer({ min: 1, max: 90 }),
  grid: fc.boolean(),
  indexed: fc.boolean(),
  strategy: fc.constantFrom(...STRATEGIES),
  maxLeafSize: fc.integer({ min: 1, max: 6 }),
  triangle: fc.constantFrom(...TESTS),
});

/** Collects every batch a writer produces (small max batch so batch boundaries are exercised). */
export function collectingWriter(maxBatch = 64): { writer: EventWriter; batches: EventBatch[] } {
  const batches: EventBatch[] = [];
  const writer = new EventWriter((b) => batches.push(b), maxBatch);
  return { writer, batches };
}
