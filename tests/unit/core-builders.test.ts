/**
 * Property-based tests of the builders and refit: structural invariants for every builder, 2n - 1 nodes at leaf
 * size 1, determinism, bounded depth on fans and coincident centroids, refit after random motion, the recorder
 * protocol, metrics.
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import {
  bruteForceClosestHit,
  buildBVH,
  closestHit,
  computeMetrics,
  refit,
  sahCost,
  type BuildRecorder,
  type Hit,
  type Mesh,
  type SplitKind,
} from '../../src/core/index';
import { checkInvariants, meshArb, rayArb, rng, STRATEGIES, treeDepth, triangleCount, vertexOf } from './core-helpers';

const SEED = 4242;

describe('builders: invariants', () => {
  for (const strategy of STRATEGIES) {
    it(`${strategy}: every triangle in exactly one leaf, children inside parents, leaf size respected`, () => {
      fc.assert(
        fc.property(meshArb, fc.integer({ min: 1, max: 8 }), fc.integer({ min: 2, max: 256 }), (mesh, leaf, bins) => {
          const bvh = buildBVH(mesh, { strategy, maxLeafSize: leaf, bins });
          checkInvariants(bvh, mesh);
          const m = computeMetrics(bvh);
          expect(m.leafSizeHistogram.length - 1).toBeLessThanOrEqual(leaf);
          expect(m.leafSizeHistogram.reduce((s, c, k) => s + c * k, 0)).toBe(triangleCount(mesh));
          expect(m.nodes).toBe(2 * m.leaves - 1);
        }),
        { seed: SEED, numRuns: 150 },
      );
    });

    it(`${strategy}: leaf size 1 gives exactly 2n - 1 nodes`, () => {
      fc.assert(
        fc.property(meshArb, (mesh) => {
          expect(buildBVH(mesh, { strategy, maxLeafSize: 1 }).nodeCount).toBe(2 * triangleCount(mesh) - 1);
        }),
        { seed: SEED + 1, numRuns: 100 },
      );
    });

    it(`${strategy}: deterministic (same mesh, same words)`, () => {
      fc.assert(
        fc.property(meshArb, (mesh) => {
          const a = buildBVH(mesh, { strategy });
          const b = buildBVH(mesh, { strategy });
          expect(Array.from(a.u32)).toEqual(Array.from(b.u32));
          expect(Array.from(a.primIndices)).toEqual(Array.from(b.primIndices));
        }),
        { seed: SEED + 2, numRuns: 40 },
      );
    });
  }

  it('median follows its mirror rules: left = first floor(n/2) by (centroid on widest axis, index)', () => {
    fc.assert(
      fc.property(meshArb, fc.integer({ min: 1, max: 3 }), (mesh, leaf) => {
        const bvh = buildBVH(mesh, { strategy: 'median', maxLeafSize: leaf });
        const centroid = (t: number, k: number): number => {
          const v = [0, 1, 2].map((i) => vertexOf(mesh, t, i)[k]);
          return 0.5 * (Math.min(...v) + Math.max(...v));
        };
        const trianglesUnder = (node: number): number[] => {
          const o = node * 8;
          const count = bvh.u32[o + 7] >>> 2;
          if (count > 0) return Array.from(bvh.primIndices.subarray(bvh.u32[o + 6], bvh.u32[o + 6] + count));
          return [...trianglesUnder(node + 1), ...trianglesUnder(bvh.u32[o + 6])];
        };
        for (let node = 0; node < bvh.nodeCount; node++) {
          const o = node * 8;
          const all = trianglesUnder(node);
          if (bvh.u32[o + 7] >>> 2 > 0) {
            expect(all.length).toBeLessThanOrEqual(leaf);
            continue;
          }
          expect(all.length).toBeGreaterThan(leaf);
          const ext = [0, 1, 2].map(
            (k) => Math.max(...all.map((t) => centroid(t, k))) - Math.min(...all.map((t) => centroid(t, k))),
          );
          const axis = ext[1] > ext[0] ? (ext[2] > ext[1] ? 2 : 1) : ext[2] > ext[0] ? 2 : 0;
          expect(bvh.u32[o + 7] & 3).toBe(axis);
          const sorted = [...all].sort((a, b) => centroid(a, axis) - centroid(b, axis) || a - b);
          const left = trianglesUnder(node + 1).sort((a, b) => a - b);
          expect(left).toEqual(sorted.slice(0, all.length >> 1).sort((a, b) => a - b));
        }
      }),
      { seed: SEED + 9, numRuns: 150 },
    );
  });

  it('median splits every inner node into floor(n/2) and ceil(n/2) triangles (balanced)', () => {
    const mesh = randomSoup(1000, 7);
    const bvh = buildBVH(mesh, { strategy: 'median', maxLeafSize: 1 });
    expect(treeDepth(bvh)).toBe(Math.ceil(Math.log2(1000)));
    expect(computeMetrics(bvh).maxDepth).toBe(Math.ceil(Math.log2(1000)));
  });

  it('SAH builders make leaves only when cheaper: a far-apart pair is split even with a big leaf size', () => {
    const positions = new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0, 100, 0, 0, 101, 0, 0, 100, 1, 0]);
    for (const strategy of ['sah-sweep', 'sah-binned'] as const) {
      expect(buildBVH({ positions, indices: null }, { strategy, maxLeafSize: 8 }).nodeCount).toBe(3);
      // Overlapping identical triangles: a split cannot help, one leaf.
      const same = new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0]);
      expect(buildBVH({ positions: same, indices: null }, { strategy, maxLeafSize: 8 }).nodeCount).toBe(1);
    }
  });

  it('sah-sweep is at least as good as sah-binned and median on random soups (SAH cost)', () => {
    for (let s = 1; s <= 3; s++) {
      const mesh = randomSoup(3000, s);
      const sweep = sahCost(buildBVH(mesh, { strategy: 'sah-sweep' }));
      expect(sweep).toBeLessThanOrEqual(sahCost(buildBVH(mesh, { strategy: 'sah-binned' })) * 1.001);
      expect(sweep).toBeLessThan(sahCost(buildBVH(mesh, { strategy: 'median' })));
    }
  });
});

describe('builders: degenerate input stays bounded', () => {
  it('a fan of coplanar triangles around one point', () => {
    const n = 4096;
    const pos: number[] = [0, 0, 0];
    for (let k = 0; k <= n; k++) pos.push(Math.cos((2 * Math.PI * k) / n), Math.sin((2 * Math.PI * k) / n), 0);
    const idx: number[] = [];
    for (let k = 0; k < n; k++) idx.push(0, 1 + k, 2 + k);
    const mesh: Mesh = { positions: new Float32Array(pos), indices: new Uint32Array(idx) };
    for (const strategy of STRATEGIES) {
      const bvh = buildBVH(mesh, { strategy, maxLeafSize: 1 });
      checkInvariants(bvh, mesh);
      expect(treeDepth(bvh)).toBeLessThanOrEqual(strategy === 'lbvh' ? 30 + 12 : 4 * 12);
    }
  });

  it('coincident centroids (the same triangle many times, and mirrored pairs) fall back to a median by index', () => {
    const n = 5000;
    const pos: number[] = [];
    for (let k = 0; k < n; k++) {
      if (k % 2 === 0) pos.push(-1, -1, 0, 1, -1, 0, 0, 1, 0);
      else pos.push(-1, 1, 0, 1, 1, 0, 0, -1, 0); // same bounds, so the same centroid
    }
    const mesh: Mesh = { positions: new Float32Array(pos), indices: null };
    for (const strategy of STRATEGIES) {
      const kinds = new Set<SplitKind>();
      const rec = recorder({ onSplit: (k) => kinds.add(k) });
      const bvh = buildBVH(mesh, { strategy, maxLeafSize: 1, recorder: rec });
      checkInvariants(bvh, mesh);
      expect(treeDepth(bvh)).toBe(Math.ceil(Math.log2(n)));
      expect([...kinds]).toEqual(['fallback-median']);
      // Leaf order is index order when everything ties.
      expect(Array.from(bvh.primIndices)).toEqual(Array.from({ length: n }, (_, i) => i));
    }
  });

  it('LBVH depth is bounded by 30 + log2(n) even for clustered points', () => {
    const r = rng(99);
    const pos: number[] = [];
    for (let k = 0; k < 3000; k++) {
      // Half the triangles in a tiny cluster next to one far outlier: many equal Morton codes.
      const s = k === 0 ? 1e6 : 1e-3;
      const x = r() * s,
        y = r() * s,
        z = r() * s;
      pos.push(x, y, z, x + 1e-4, y, z, x, y + 1e-4, z);
    }
    const mesh: Mesh = { positions: new Float32Array(pos), indices: null };
    const bvh = buildBVH(mesh, { strategy: 'lbvh', maxLeafSize: 1 });
    checkInvariants(bvh, mesh);
    expect(treeDepth(bvh)).toBeLessThanOrEqual(30 + Math.ceil(Math.log2(3000)));
  });

  it('a large mesh builds without recursion (no stack overflow) for every builder', () => {
    const mesh = randomSoup(100_000, 3);
    for (const strategy of STRATEGIES) {
      const bvh = buildBVH(mesh, { strategy });
      expect(bvh.nodeCount).toBeGreaterThan(0);
      expect(bvh.primIndices.length).toBe(100_000);
    }
  });
});

describe('refit', () => {
  it('after random vertex motion: invariants hold and hits equal a rebuild / brute force', () => {
    fc.assert(
      fc.property(
        meshArb.chain((mesh) =>
          fc.record({
            mesh: fc.constant(mesh),
            motion: fc.array(fc.double({ min: -3, max: 3, noNaN: true }), {
              minLength: mesh.positions.length,
              maxLength: mesh.positions.length,
            }),
            rays: fc.array(rayArb(mesh), { minLength: 1, maxLength: 12 }),
          }),
        ),
        fc.constantFrom(...STRATEGIES),
        ({ mesh, motion, rays }, strategy) => {
          const bvh = buildBVH(mesh, { strategy, maxLeafSize: 2 });
          const h: Hit = { t: 0, prim: 0, u: 0, v: 0 };
          closestHit(bvh, mesh, rays[0], h); // makes the leaf-ordered triangle copy, which refit must refresh
          const moved: Mesh = { positions: mesh.positions.map((x, i) => x + motion[i]), indices: mesh.indices };
          const r = refit(bvh, moved);
          checkInvariants(bvh, moved);
          expect(r.sahCost).toBeCloseTo(sahCost(bvh), 12);
          expect(r.qualityRatio).toBeCloseTo(r.buildSahCost > 0 ? r.sahCost / r.buildSahCost : 1, 12);
          const rebuilt = buildBVH(moved, { strategy, maxLeafSize: 2 });
          const g: Hit = { t: 0, prim: 0, u: 0, v: 0 };
          const k: Hit = { t: 0, prim: 0, u: 0, v: 0 };
          for (const ray of rays) {
            closestHit(bvh, moved, ray, h);
            closestHit(rebuilt, moved, ray, g);
            bruteForceClosestHit(moved, ray, k);
            expect(h).toEqual(k);
            expect(g).toEqual(k);
          }
        },
      ),
      { seed: SEED + 5, numRuns: 120 },
    );
  });

  it('quality ratio is 1 without motion and grows when triangles scatter', () => {
    const mesh = randomSoup(2000, 5);
    const bvh = buildBVH(mesh, { strategy: 'sah-binned' });
    const same = refit(bvh, mesh);
    expect(same.qualityRatio).toBe(1);
    expect(same.buildSahCost).toBe(sahCost(bvh));
    const r = rng(6);
    const moved: Mesh = { positions: mesh.positions.map((x) => x + (r() - 0.5) * 40), indices: mesh.indices };
    expect(refit(bvh, moved).qualityRatio).toBeGreaterThan(1.5);
  });

  it('rejects a mesh with a different triangle count or bad vertices', () => {
    const mesh = randomSoup(10, 1);
    const bvh = buildBVH(mesh);
    expect(() => refit(bvh, randomSoup(11, 1))).toThrow(/same triangles/);
    const bad = { positions: mesh.positions.slice(), indices: null };
    bad.positions[4] = NaN;
    expect(() => refit(bvh, bad)).toThrow(/vertex 1 has a NaN coordinate \(y\)/);
  });
});

describe('progress', () => {
  it('onProgress reports increasing fractions ending at 1, for every builder', () => {
    const mesh = randomSoup(5000, 12);
    for (const strategy of STRATEGIES) {
      const seen: number[] = [];
      buildBVH(mesh, { strategy, onProgress: (f) => seen.push(f) });
      expect(seen.length).toBeGreaterThan(2);
      expect(seen[seen.length - 1]).toBe(1);
      for (let i = 1; i < seen.length; i++) expect(seen[i]).toBeGreaterThanOrEqual(seen[i - 1]);
      expect(seen.every((f) => f > 0 && f <= 1)).toBe(true);
    }
  });
});

describe('recorder', () => {
  for (const strategy of STRATEGIES) {
    it(`${strategy}: one nodeCreated per node, one leafMade per leaf, one splitChosen per inner node`, () => {
      const mesh = randomSoup(700, 11);
      let created = 0;
      let leaves = 0;
      let splits = 0;
      let maxCandidates = 0;
      const parents: number[] = [];
      const rec = recorder({
        onNode: (node, parent) => {
          expect(node).toBe(created++);
          parents.push(parent);
        },
        onLeaf: () => leaves++,
        onSplit: () => splits++,
        onCandidates: (n) => (maxCandidates = Math.max(maxCandidates, n)),
      });
      const bvh = buildBVH(mesh, { strategy, recorder: rec });
      const plain = buildBVH(mesh, { strategy });
      expect(Array.from(bvh.u32)).toEqual(Array.from(plain.u32));
      const m = computeMetrics(bvh);
      expect(created).toBe(m.nodes);
      expect(leaves).toBe(m.leaves);
      expect(splits).toBe(m.nodes - m.leaves);
      expect(parents[0]).toBe(-1);
      if (strategy.startsWith('sah')) {
        expect(maxCandidates).toBeGreaterThan(0);
        expect(maxCandidates).toBeLessThanOrEqual(strategy === 'sah-sweep' ? 65 : 255);
      }
    });
  }
});

describe('metrics', () => {
  it('SAH cost of a hand-computed tree', () => {
    // Two unit right triangles far apart on x; leaf size 1: root box 0..11 x 0..1 x 0..0.
    const positions = new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0, 10, 0, 0, 11, 0, 0, 10, 1, 0]);
    const bvh = buildBVH({ positions, indices: null }, { strategy: 'median', maxLeafSize: 1 });
    // Half areas: root 11 * 1 = 11, each leaf 1 * 1 = 1. Cost = (1 * 11 + 1 * (1 + 1)) / 11.
    expect(sahCost(bvh)).toBeCloseTo(13 / 11, 14);
    const m = computeMetrics(bvh);
    expect(m).toMatchObject({
      triangles: 2,
      nodes: 3,
      leaves: 2,
      maxDepth: 1,
      meanLeafDepth: 1,
      leafSizeHistogram: [0, 2],
    });
    expect(m.bytes).toBe(3 * 32 + 2 * 4 + (bvh.leafTriangles ? bvh.leafTriangles.byteLength : 0));
    const costly = buildBVH(
      { positions, indices: null },
      { strategy: 'median', maxLeafSize: 1, costTraversal: 2, costTriangle: 3 },
    );
    expect(sahCost(costly)).toBeCloseTo((2 * 11 + 3 * 2) / 11, 14);
  });

  it('a tree whose root box has zero area (all on one point) has a finite cost', () => {
    const positions = new Float32Array(18).fill(1);
    const bvh = buildBVH({ positions, indices: null }, { strategy: 'median', maxLeafSize: 1 });
    expect(sahCost(bvh)).toBe(1 + 2);
  });
});

function randomSoup(n: number, seed: number): Mesh {
  const r = rng(seed);
  const pos = new Float32Array(9 * n);
  for (let t = 0; t < n; t++) {
    const cx = r() * 10,
      cy = r() * 10,
      cz = r() * 10;
    for (let k = 0; k < 9; k++) pos[9 * t + k] = [cx, cy, cz][k % 3] + (r() - 0.5) * 0.6;
  }
  return { positions: pos, indices: null };
}

function recorder(h: {
  onNode?: (node: number, parent: number) => void;
  onLeaf?: () => void;
  onSplit?: (kind: SplitKind) => void;
  onCandidates?: (n: number) => void;
}): BuildRecorder {
  return {
    nodeCreated: (node, parent) => h.onNode?.(node, parent),
    splitCandidates: (_node, _axis, _pos, _costs, n) => h.onCandidates?.(n),
    splitChosen: (_node, _axis, _pos, _cost, _leafCost, kind) => h.onSplit?.(kind),
    leafMade: () => h.onLeaf?.(),
  };
}
