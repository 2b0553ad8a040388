/**
 * The LBVH and "other structures" lessons' 2D helpers against independent oracles:
 *  - 2D Morton codes against bit-by-bit interleaving; the sorted order and every split of morton2D against the
 *    core's LBVH builder on the flat scene and on random flat triangle sets (the tree it builds is the same one), and
 *    each split bit against a scan for the highest differing bit;
 *  - the clipping overlap test against a separating-axis test (a second implementation);
 *  - kd-tree, grid and quadtree: the cells tile the root without overlapping, every triangle is referenced, and the
 *    reference counts equal a brute-force count of triangles against cells (separating axes);
 *  - the BVH's sibling overlap against a pair-by-pair recount from the raw node buffer.
 */
import fc from 'fast-check';
import { beforeAll, describe, expect, it } from 'vitest';
import { buildBVH } from '../../src/core';
import { computePrimData } from '../../src/core/build/common';
import type { BVH, Mesh } from '../../src/core/types';
import { trianglesFromAbove } from '../../src/lessons/measure-structures';
import { morton2, morton2D, MORTON_BITS } from '../../src/lessons/morton2d';
import {
  buildGrid2D,
  buildKdTree2D,
  buildQuadtree2D,
  bvhOverlap2D,
  partitionCounts,
  triOverlapsRect,
  type Partition,
  type Rect,
} from '../../src/lessons/structures2d';
import { loadSceneMesh } from '../../src/scenes/load';

let flat: Mesh;
beforeAll(async () => {
  flat = await loadSceneMesh('flat-2d');
});

/** Triangles in the subtree of each node, and each inner node's children, read from the core's node buffer. */
function subtreeCounts(bvh: BVH): { count: number[]; left: number[]; right: number[] } {
  const n = bvh.nodeCount;
  const count = new Array<number>(n).fill(0);
  const left = new Array<number>(n).fill(-1);
  const right = new Array<number>(n).fill(-1);
  for (let i = n - 1; i >= 0; i--) {
    const meta = bvh.u32[8 * i + 7];
    if (meta >= 4) count[i] = meta >>> 2;
    else {
      left[i] = i + 1;
      right[i] = bvh.u32[8 * i + 6];
      count[i] = count[i + 1] + count[bvh.u32[8 * i + 6]];
    }
  }
  return { count, left, right };
}

function checkAgainstCore(mesh: Mesh, leaf: number): void {
  const pd = computePrimData(mesh);
  const m = morton2D(Float32Array.from(pd.bounds), leaf);
  const bvh = buildBVH(mesh, { strategy: 'lbvh', maxLeafSize: leaf });
  // The core's prim order is the sorted order, each leaf's triangles then sorted by index (the core's leaf rule).
  for (let i = 0; i < bvh.nodeCount; i++) {
    const meta = bvh.u32[8 * i + 7];
    if (meta < 4) continue;
    const first = bvh.u32[8 * i + 6];
    const mine = Array.from(m.order.subarray(first, first + (meta >>> 2))).sort((a, b) => a - b);
    expect(mine).toEqual(Array.from(bvh.primIndices.subarray(first, first + (meta >>> 2))));
  }
  // Every inner node, depth first, left first: the same split.
  const { count, left } = subtreeCounts(bvh);
  const inner = [...Array(bvh.nodeCount).keys()].filter((i) => left[i] >= 0);
  expect(m.splits.length).toBe(inner.length);
  inner.forEach((node, k) => {
    expect(m.splits[k].count).toBe(count[node]);
    expect(m.splits[k].nLeft).toBe(count[left[node]]);
  });
  // The split bit is the highest bit where the range's first and last codes differ (scan), and it splits there.
  for (const s of m.splits) {
    const a = m.codes[m.order[s.first]];
    const b = m.codes[m.order[s.first + s.count - 1]];
    let bit = -1;
    for (let k = MORTON_BITS - 1; k >= 0; k--)
      if (((a >>> k) & 1) !== ((b >>> k) & 1)) {
        bit = k;
        break;
      }
    expect(s.bit).toBe(bit);
    if (bit >= 0) {
      for (let i = 0; i < s.count; i++) {
        const set = (m.codes[m.order[s.first + i]] >>> bit) & 1;
        expect(set).toBe(i < s.nLeft ? 0 : 1);
      }
      // The cut separates the two sides' centroids on its axis.
      const ax = s.axis === 0 ? 0 : 1;
      for (let i = 0; i < s.count; i++) {
        const c = m.centroids[2 * m.order[s.first + i] + ax];
        if (i < s.nLeft) expect(c).toBeLessThanOrEqual(s.cut + 1e-12);
        else expect(c).toBeGreaterThanOrEqual(s.cut - 1e-9);
      }
    }
  }
}

describe('2D Morton codes (LBVH lesson)', () => {
  it('interleave x above z, bit by bit', () => {
    fc.assert(
      fc.property(fc.integer({ min: 0, max: 1023 }), fc.integer({ min: 0, max: 1023 }), (x, z) => {
        let want = 0;
        for (let k = 0; k < 10; k++) want += (((x >> k) & 1) * 2 + ((z >> k) & 1)) * 4 ** k;
        expect(morton2(x, z)).toBe(want);
      }),
    );
  });

  it('sort and split the flat scene exactly as the core LBVH builder does', () => {
    checkAgainstCore(flat, 1);
    checkAgainstCore(flat, 4);
  });

  it('sort and split random flat triangles as the core does (ties included)', () => {
    const v = fc.integer({ min: -64, max: 64 }).map((k) => k / 16);
    fc.assert(
      fc.property(
        fc.array(fc.tuple(v, v, v, v, v, v), { minLength: 2, maxLength: 40 }),
        fc.integer({ min: 1, max: 3 }),
        (ts, leaf) => {
          const positions = new Float32Array(ts.flatMap(([a, b, c, d, e, f]) => [a, 0, b, c, 0, d, e, 0, f]));
          checkAgainstCore({ positions, indices: null }, leaf);
        },
      ),
      { numRuns: 60 },
    );
  });
});

/**
 * Separating-axis test of a triangle's interior against a rectangle's interior (edge normals of both): 'in' when
 * they overlap by more than a hair on every axis, 'out' when some axis separates them by more than a hair, 'touch'
 * in between (a shared edge or corner: either answer is right, rounding decides).
 */
function satOverlap(t: number[], r: Rect): 'in' | 'out' | 'touch' {
  const rect = [r[0], r[1], r[2], r[1], r[2], r[3], r[0], r[3]];
  const axes: [number, number][] = [
    [1, 0],
    [0, 1],
  ];
  for (let k = 0; k < 3; k++) {
    const j = (k + 1) % 3;
    axes.push([-(t[2 * j + 1] - t[2 * k + 1]), t[2 * j] - t[2 * k]]);
  }
  let depth = Infinity;
  for (const [ax, az] of axes) {
    const len = Math.hypot(ax, az);
    if (len === 0) continue;
    const proj = (pts: number[]) => {
      let lo = Infinity;
      let hi = -Infinity;
      for (let i = 0; i < pts.length; i += 2) {
        const p = (pts[i] * ax + pts[i + 1] * az) / len;
        lo = Math.min(lo, p);
        hi = Math.max(hi, p);
      }
      return [lo, hi];
    };
    const [a0, a1] = proj(t);
    const [b0, b1] = proj(rect);
    depth = Math.min(depth, Math.min(a1, b1) - Math.max(a0, b0));
  }
  return depth > 1e-5 ? 'in' : depth < -1e-5 ? 'out' : 'touch';
}

describe('2D space partitions (structures lesson)', () => {
  it('the clipping overlap test agrees with separating axes', () => {
    const v = fc.integer({ min: -32, max: 32 }).map((k) => k / 8);
    let overlaps = 0;
    fc.assert(
      fc.property(fc.tuple(v, v, v, v, v, v), fc.tuple(v, v, v, v), (t, [a, b, c, d]) => {
        const area = (t[2] - t[0]) * (t[5] - t[1]) - (t[4] - t[0]) * (t[3] - t[1]);
        if (area === 0 || a === c || b === d) return;
        const r: Rect = [Math.min(a, c), Math.min(b, d), Math.max(a, c), Math.max(b, d)];
        const want = satOverlap(t, r);
        if (want === 'touch') return;
        if (want === 'in') overlaps++;
        expect(triOverlapsRect(t, 0, r)).toBe(want === 'in');
      }),
      { numRuns: 2000 },
    );
    expect(overlaps).toBeGreaterThan(100);
  });

  const check = (p: Partition, tris: Float64Array) => {
    const n = tris.length / 6;
    const c = partitionCounts(p, n);
    // Brute force: every triangle against every cell, by separating axes (a touch may go either way).
    const lo = new Array<number>(n).fill(0);
    const hi = new Array<number>(n).fill(0);
    for (const cell of p.cells)
      for (let t = 0; t < n; t++) {
        const o = satOverlap(Array.from(tris.subarray(6 * t, 6 * t + 6)), cell.rect);
        if (o === 'in') lo[t]++;
        if (o !== 'out') hi[t]++;
      }
    c.perTri.forEach((k, t) => {
      expect(k).toBeGreaterThanOrEqual(lo[t]);
      expect(k).toBeLessThanOrEqual(hi[t]);
      expect(k).toBeGreaterThanOrEqual(1);
    });
    expect(c.refs).toBe(c.perTri.reduce((a, b) => a + b, 0));
    // The cells tile the root without overlapping: sample points fall in exactly one cell's interior.
    const xs = p.cells.flatMap((q) => [q.rect[0], q.rect[2]]);
    const zs = p.cells.flatMap((q) => [q.rect[1], q.rect[3]]);
    const [x0, x1, z0, z1] = [Math.min(...xs), Math.max(...xs), Math.min(...zs), Math.max(...zs)];
    for (let i = 0; i < 23; i++)
      for (let j = 0; j < 19; j++) {
        const x = x0 + ((x1 - x0) * (i + Math.SQRT1_2)) / 23;
        const z = z0 + ((z1 - z0) * (j + 0.5 / Math.PI)) / 19;
        const inside = p.cells.filter((q) => x > q.rect[0] && x < q.rect[2] && z > q.rect[1] && z < q.rect[3]);
        expect(inside.length, `point ${x}, ${z}`).toBe(1);
      }
    return c;
  };

  it('kd-tree, grid and quadtree on the flat scene: references counted by brute force; straddlers exist', () => {
    const tris = trianglesFromAbove(flat);
    const kd = check(buildKdTree2D(tris, 1), tris);
    const grid = check(buildGrid2D(tris), tris);
    const quad = check(buildQuadtree2D(tris, 1), tris);
    for (const c of [kd, grid, quad]) {
      expect(c.refs).toBeGreaterThan(24);
      expect(c.straddlers).toBeGreaterThan(0);
    }
  });

  it('kd-tree, grid and quadtree on random triangles: references counted by brute force', () => {
    const v = fc.integer({ min: -64, max: 64 }).map((k) => k / 16);
    fc.assert(
      fc.property(fc.array(fc.tuple(v, v, v, v, v, v), { minLength: 1, maxLength: 25 }), (ts) => {
        const good = ts.filter((t) => (t[2] - t[0]) * (t[5] - t[1]) - (t[4] - t[0]) * (t[3] - t[1]) !== 0);
        if (good.length === 0) return;
        const tris = Float64Array.from(good.flat());
        check(buildKdTree2D(tris, 1), tris);
        check(buildGrid2D(tris), tris);
        check(buildQuadtree2D(tris, 2, 4), tris);
      }),
      { numRuns: 40 },
    );
  });

  it('BVH sibling overlap: each triangle in one leaf; overlapping pairs recounted from the node buffer', () => {
    const bvh = buildBVH(flat, { strategy: 'sah-binned', bins: 16, maxLeafSize: 1 });
    const n = bvh.nodeCount;
    const bounds = new Float32Array(6 * n);
    const left = new Int32Array(n).fill(-1);
    const right = new Int32Array(n).fill(-1);
    const depth = new Int32Array(n);
    const count = new Int32Array(n);
    for (let i = 0; i < n; i++) {
      bounds.set(bvh.f32.subarray(8 * i, 8 * i + 6), 6 * i);
      const meta = bvh.u32[8 * i + 7];
      if (meta < 4) {
        left[i] = i + 1;
        right[i] = bvh.u32[8 * i + 6];
      } else count[i] = meta >>> 2;
    }
    const o = bvhOverlap2D(bounds, left, right, depth, count);
    expect(o.refs).toBe(24);
    expect(new Set(bvh.primIndices).size).toBe(24);
    let want = 0;
    for (let i = 0; i < n; i++) {
      if (left[i] < 0) continue;
      const a = left[i];
      const b = right[i];
      const ov = (lo: number) =>
        Math.min(bvh.f32[8 * a + lo + 3], bvh.f32[8 * b + lo + 3]) - Math.max(bvh.f32[8 * a + lo], bvh.f32[8 * b + lo]);
      if (ov(0) > 0 && ov(2) > 0) want++;
    }
    expect(o.pairs).toBe(23);
    expect(o.overlapping).toBe(want);
  });
});
