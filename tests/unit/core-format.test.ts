/** Pins the flat node format (src/core/format.ts): exact words of a tiny known tree, for every builder. */
import { describe, expect, it } from 'vitest';
import {
  anyHit,
  buildBVH,
  closestHit,
  computeMetrics,
  NODE_BYTES,
  refit,
  sahCost,
  traceClosestBatch,
  type Mesh,
} from '../../src/core/index';
import { STRATEGIES } from './core-helpers';

// Triangle A spans x 0..1 (centroid x 0.5), triangle B spans x 2..3 (centroid x 2.5): every builder must split on x.
const A = [0, 0, 0, 1, 0, 0, 0, 1, 0];
const B = [2, 0, 0, 3, 0, 0, 2, 1, 1];

function words(mesh: Mesh, strategy: (typeof STRATEGIES)[number]) {
  const bvh = buildBVH(mesh, { strategy, maxLeafSize: 1 });
  return { bvh, f: Array.from(bvh.f32), u: Array.from(bvh.u32) };
}

describe('node format', () => {
  for (const strategy of STRATEGIES) {
    it(`${strategy}: two triangles give root + two leaves with exact words`, () => {
      const { bvh, f, u } = words({ positions: new Float32Array([...A, ...B]), indices: null }, strategy);
      expect(bvh.nodeCount).toBe(3);
      expect(bvh.buffer.byteLength).toBe(3 * NODE_BYTES);
      // Root: box of both, word 6 = right child index 2, word 7 = (0 << 2) | axis x (0).
      expect(f.slice(0, 6)).toEqual([0, 0, 0, 3, 1, 1]);
      expect(u.slice(6, 8)).toEqual([2, 0]);
      // Node 1 (left child = root + 1): leaf over primIndices[0], word 7 = (1 << 2) | 3 = 7.
      expect(f.slice(8, 14)).toEqual([0, 0, 0, 1, 1, 0]);
      expect(u.slice(14, 16)).toEqual([0, 7]);
      // Node 2: leaf over primIndices[1].
      expect(f.slice(16, 22)).toEqual([2, 0, 0, 3, 1, 1]);
      expect(u.slice(22, 24)).toEqual([1, 7]);
      expect(Array.from(bvh.primIndices)).toEqual([0, 1]);
    });

    it(`${strategy}: primIndices map leaves back to input order`, () => {
      // Same triangles, B first and indexed: the left (smaller x) leaf must report input triangle 1.
      const positions = new Float32Array([...B, ...A]);
      const { bvh, u } = words({ positions, indices: new Uint32Array([0, 1, 2, 3, 4, 5]) }, strategy);
      expect(u.slice(6, 8)).toEqual([2, 0]);
      expect(Array.from(bvh.primIndices)).toEqual([1, 0]);
      expect(Array.from(bvh.f32.slice(8, 14))).toEqual([0, 0, 0, 1, 1, 0]);
    });
  }

  it('a leaf of several triangles packs count << 2 | 3 and lists them in index order', () => {
    const bvh = buildBVH(
      { positions: new Float32Array([...B, ...A]), indices: null },
      { strategy: 'median', maxLeafSize: 4 },
    );
    expect(bvh.nodeCount).toBe(1);
    expect(Array.from(bvh.u32.slice(6, 8))).toEqual([0, (2 << 2) | 3]);
    expect(Array.from(bvh.primIndices)).toEqual([0, 1]);
  });

  it('an empty mesh has zero nodes; a single triangle is one leaf', () => {
    for (const strategy of STRATEGIES) {
      const empty = buildBVH({ positions: new Float32Array(0), indices: new Uint32Array(0) }, { strategy });
      expect(empty.nodeCount).toBe(0);
      expect(empty.buffer.byteLength).toBe(0);
      expect(sahCost(empty)).toBe(0);
      const none: Mesh = { positions: new Float32Array(0), indices: new Uint32Array(0) };
      const ray = { ox: 0, oy: 0, oz: 1, dx: 0, dy: 0, dz: -1, tMin: 0, tMax: Infinity };
      const h = { t: 0, prim: 0, u: 0, v: 0 };
      expect(closestHit(empty, none, ray, h)).toBe(false);
      expect(h).toEqual({ t: Infinity, prim: -1, u: 0, v: 0 });
      expect(anyHit(empty, none, ray)).toBe(false);
      expect(
        traceClosestBatch(empty, none, new Float64Array([0, 0, 1, 0, 0, -1]), new Float64Array(1), new Int32Array(1)),
      ).toBe(0);
      expect(refit(empty, none)).toEqual({ sahCost: 0, buildSahCost: 0, qualityRatio: 1 });
      const one = buildBVH({ positions: new Float32Array(A), indices: null }, { strategy });
      expect(
        closestHit(one, { positions: new Float32Array(A), indices: null }, { ...ray, ox: 0.25, oy: 0.25 }, h),
      ).toBe(true);
      expect(h.prim).toBe(0);
      expect(h.t).toBe(1);
      expect(one.nodeCount).toBe(1);
      expect(Array.from(one.u32)).toEqual([...new Uint32Array(new Float32Array([0, 0, 0, 1, 1, 0]).buffer), 0, 7]);
      expect(computeMetrics(one).leafSizeHistogram).toEqual([0, 1]);
    }
  });

  it('boxes are f32 and never exclude a vertex (non-representable doubles are rounded by the Float32Array)', () => {
    const p = new Float32Array([0.1, 0.2, 0.3, 1.1, 0.7, 0.3, 0.4, 1.3, 0.9]);
    const bvh = buildBVH({ positions: p, indices: null });
    expect(Array.from(bvh.f32.slice(0, 6))).toEqual([p[0], p[1], p[2], p[3], p[7], p[8]]);
  });
});
