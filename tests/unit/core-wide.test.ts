/**
 * The wide BVH (src/core/wide.ts) and the two teaching variants the pitfalls lesson measures, against brute force:
 *  - collapseWide + wideClosestHit answer every ray exactly as brute force does (t, u, v to the bit), for widths
 *    2, 4 and 8 and every builder; every binary leaf lands in exactly one slot; the node count and depth are what
 *    the collapse rule allows; the bytes are the documented layout's;
 *  - the median builder's coincidentFallback: false leaves a node of coincident centroids as one leaf (hand-computed
 *    on an all-coincident fan and on a mixed mesh), answers still equal brute force, and other builders refuse it;
 *  - the recorded traversal's unpaddedBoxes never reports a hit brute force would not report and loses some hits
 *    aimed at box edges, while the default (padded) traversal loses none.
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { buildBVH, bruteForceClosestHit, closestHit, computeMetrics, type Mesh } from '../../src/core/index';
import { CountingRecorder } from '../../src/core/record/counting';
import { recordTraversal, textbookSlabTest } from '../../src/core/record/traverse';
import { PreparedRay, prepareRay } from '../../src/core/query/ray';
import { collapseWide, wideClosestHit, WIDE_SLOT_BYTES } from '../../src/core/wide';
import { teachingMesh } from '../../src/scenes/teaching';
import { edgeAimedRays } from '../../src/lessons/measure-pitfalls';
import { expectSameClosest, meshArb, newHit, rayArb, STRATEGIES } from './core-helpers';

const caseArb = meshArb.chain((mesh) =>
  fc.record({
    mesh: fc.constant(mesh),
    rays: fc.array(rayArb(mesh), { minLength: 1, maxLength: 16 }),
    leaf: fc.integer({ min: 1, max: 4 }),
    width: fc.constantFrom(2, 4, 8),
  }),
);

describe('wide BVH', () => {
  for (const strategy of STRATEGIES) {
    it(`${strategy}: wide closest hit equals brute force (widths 2, 4, 8)`, () => {
      fc.assert(
        fc.property(caseArb, ({ mesh, rays, leaf, width }) => {
          const bvh = buildBVH(mesh, { strategy, maxLeafSize: leaf });
          const wide = collapseWide(bvh, width);
          const h = newHit();
          const g = newHit();
          for (const ray of rays) {
            const counters = { boxTests: 0, triangleTests: 0, nodeFetches: 0 };
            expect(wideClosestHit(wide, bvh, mesh, ray, h, counters)).toBe(bruteForceClosestHit(mesh, ray, g));
            expectSameClosest(h, g);
            expect(counters.nodeFetches).toBeLessThanOrEqual(wide.nodeCount);
          }
        }),
        { numRuns: 60, seed: 2323 },
      );
    });
  }

  it('every leaf lands in one slot; node counts, depth and bytes follow the collapse rule', () => {
    const bunnyLike = teachingMesh('scattered', 7);
    for (const mesh of [bunnyLike, teachingMesh('shared-edges', 7), teachingMesh('slivers', 7)]) {
      const bvh = buildBVH(mesh, { strategy: 'sah-binned', maxLeafSize: 2 });
      const m = computeMetrics(bvh);
      const inner = m.nodes - m.leaves;
      for (const width of [2, 4, 8]) {
        const w = collapseWide(bvh, width);
        // Each leaf slot's first primitive, once each, covering every binary leaf.
        const firsts: number[] = [];
        for (let s = 0; s < w.nodeCount * width; s++) if (w.count[s] > 0) firsts.push(w.ref[s]);
        const binaryFirsts: number[] = [];
        for (let i = 0; i < bvh.nodeCount; i++) if (bvh.u32[8 * i + 7] >= 4) binaryFirsts.push(bvh.u32[8 * i + 6]);
        expect(firsts.sort((a, b) => a - b)).toEqual(binaryFirsts.sort((a, b) => a - b));
        expect(w.leaves).toBe(m.leaves);
        // Every wide node stands for 1..width-1 binary inner nodes, each binary inner node in exactly one.
        expect(w.nodeCount).toBeGreaterThanOrEqual(Math.ceil(inner / (width - 1)));
        expect(w.nodeCount).toBeLessThanOrEqual(inner);
        if (width === 2) {
          expect(w.nodeCount).toBe(inner);
          expect(w.maxDepth).toBe(m.maxDepth);
        }
        expect(w.maxDepth).toBeLessThanOrEqual(m.maxDepth);
        // At least log_width of the leaves deep.
        expect(w.maxDepth).toBeGreaterThanOrEqual(Math.ceil(Math.log(m.leaves) / Math.log(width) - 1e-9));
        expect(w.bytes).toBe(w.nodeCount * width * WIDE_SLOT_BYTES);
      }
    }
  });

  it('a root leaf collapses to no node and still answers', () => {
    const mesh = teachingMesh('scattered', 7);
    const bvh = buildBVH(mesh, { strategy: 'median', maxLeafSize: 200 });
    const w = collapseWide(bvh, 4);
    expect(w.nodeCount).toBe(0);
    expect(w.rootLeaf).toEqual({ first: 0, count: 80 });
    const ray = { ox: 0, oy: 0, oz: 3, dx: 0.01, dy: 0.02, dz: -1, tMin: 0, tMax: Infinity };
    const h = newHit();
    const g = newHit();
    expect(wideClosestHit(w, bvh, mesh, ray, h)).toBe(bruteForceClosestHit(mesh, ray, g));
    expectSameClosest(h, g);
    expect(() => collapseWide(bvh, 9)).toThrow(/width must be 2..8/);
  });
});

describe('the coincident-centroid fallback', () => {
  it('without it the fan is one leaf of all 32 triangles (depth 0); with it a balanced tree of depth 4', () => {
    // All 32 centroids of the fan are exactly the origin (teaching.ts): nothing separates them.
    const fan = teachingMesh('centroid-fan', 7);
    const before = buildBVH(fan, { strategy: 'median', maxLeafSize: 2, coincidentFallback: false });
    expect(before.nodeCount).toBe(1);
    expect(before.u32[7] >>> 2).toBe(32);
    const after = buildBVH(fan, { strategy: 'median', maxLeafSize: 2 });
    // Rule 6: split by index, half and half: 32 / 2 = 16 leaves of 2, depth log2(16) = 4.
    expect(computeMetrics(after).maxDepth).toBe(4);
    expect(computeMetrics(after).leaves).toBe(16);
  });

  it('a mixed mesh: only coincident centroids stay together; answers equal brute force', () => {
    const fan = teachingMesh('centroid-fan', 7);
    const other = teachingMesh('scattered', 7);
    // The fan moved to x = 3 (exact: the fan's coordinates are f32 values within 1), and the scattered objects.
    const positions = new Float32Array(fan.positions.length + other.positions.length);
    for (let i = 0; i < fan.positions.length; i++) positions[i] = fan.positions[i] + (i % 3 === 0 ? 3 : 0);
    positions.set(other.positions, fan.positions.length);
    const nv = fan.positions.length / 3;
    const indices = new Uint32Array(fan.indices!.length + other.indices!.length);
    indices.set(fan.indices!);
    for (let i = 0; i < other.indices!.length; i++) indices[fan.indices!.length + i] = other.indices![i] + nv;
    const mesh: Mesh = { positions, indices };
    const bvh = buildBVH(mesh, { strategy: 'median', maxLeafSize: 2, coincidentFallback: false });
    // Leaves over the size limit hold only fan triangles (indices 0..31, one centroid): the median's total order
    // (centroid, index) may cut the group where the median falls inside it, but what is left of it stays whole.
    let oversized = 0;
    for (let i = 0; i < bvh.nodeCount; i++) {
      const meta = bvh.u32[8 * i + 7];
      if (meta < 4 || meta >>> 2 <= 2) continue;
      const first = bvh.u32[8 * i + 6];
      for (let k = first; k < first + (meta >>> 2); k++) expect(bvh.primIndices[k]).toBeLessThan(32);
      oversized += meta >>> 2;
    }
    expect(oversized).toBeGreaterThan(2);
    expect(oversized).toBeLessThanOrEqual(32);
    const h = newHit();
    const g = newHit();
    for (let k = 0; k < 200; k++) {
      const a = (k * 2.399) % (2 * Math.PI);
      const ray = {
        ox: 1 + 4 * Math.cos(a),
        oy: 4 * Math.sin(a),
        oz: 2,
        dx: -Math.cos(a) + 0.3,
        dy: -Math.sin(a),
        dz: -0.5,
        tMin: 0,
        tMax: Infinity,
      };
      recordTraversal(bvh, mesh, ray, h, new CountingRecorder());
      bruteForceClosestHit(mesh, ray, g);
      expectSameClosest(h, g);
    }
  });

  it('property: without the fallback, random meshes with repeated triangles still answer as brute force', () => {
    // Repeating triangles makes groups of coincident centroids (the case the fallback exists for) inside otherwise
    // random meshes; the page's tree for that state is this build, answered by the fast query and the recording.
    const withRepeats = meshArb.chain((mesh) =>
      fc
        .record({
          mesh: fc.array(fc.nat(mesh.indices!.length / 3 - 1), { minLength: 1, maxLength: 12 }).map((picks) => {
            const idx = Array.from(mesh.indices!);
            for (const t of picks) for (let r = 0; r < 3; r++) idx.push(...idx.slice(3 * t, 3 * t + 3));
            return { positions: mesh.positions, indices: new Uint32Array(idx) } as Mesh;
          }),
          leaf: fc.integer({ min: 1, max: 3 }),
        })
        .chain(({ mesh: m, leaf }) =>
          fc.record({
            mesh: fc.constant(m),
            leaf: fc.constant(leaf),
            rays: fc.array(rayArb(m), { minLength: 1, maxLength: 12 }),
          }),
        ),
    );
    fc.assert(
      fc.property(withRepeats, ({ mesh, leaf, rays }) => {
        const bvh = buildBVH(mesh, { strategy: 'median', maxLeafSize: leaf, coincidentFallback: false });
        const h = newHit();
        const g = newHit();
        const r = newHit();
        for (const ray of rays) {
          bruteForceClosestHit(mesh, ray, g);
          closestHit(bvh, mesh, ray, h);
          expectSameClosest(h, g);
          recordTraversal(bvh, mesh, ray, r, new CountingRecorder());
          expectSameClosest(r, g);
        }
      }),
      { numRuns: 150 },
    );
  });

  it('only the median builder has the variant', () => {
    const fan = teachingMesh('centroid-fan', 7);
    expect(() => buildBVH(fan, { strategy: 'sah-binned', coincidentFallback: false })).toThrow(/median builder only/);
  });
});

describe('the unpadded slab test (teaching variant)', () => {
  it("is the article's hitAABB: a hand-computed box", () => {
    const pr = new PreparedRay();
    const box = new Float32Array([0, 0, 0, 1, 1, 1, 0, 0]);
    prepareRay(pr, -1, 0.5, 0.5, 1, 0, 0, 0, Infinity);
    expect(textbookSlabTest(pr, box, 0, Infinity)).toBe(1);
    prepareRay(pr, -1, 1.5, 0.5, 1, 0, 0, 0, Infinity);
    expect(textbookSlabTest(pr, box, 0, Infinity)).toBe(Infinity);
    // Grazing the edge x = 1, y = 1 from outside: it leaves the x slab at t = 1 just as it enters the y slab, and
    // "tMax <= tMin" calls it a miss.
    prepareRay(pr, 0, 2, 0.5, 1, -1, 0, 0, Infinity);
    expect(textbookSlabTest(pr, box, 0, Infinity)).toBe(Infinity);
    // A flat box (a triangle in the plane y = 0): entry = exit in y, a miss, for any ray.
    const flat = new Float32Array([0, 0, 0, 1, 0, 1, 0, 0]);
    prepareRay(pr, 0.5, 1, 0.5, 0, -1, 0, 0, Infinity);
    expect(textbookSlabTest(pr, flat, 0, Infinity)).toBe(Infinity);
  });

  it('never invents a hit, and loses rays aimed at the shared edges of the sheet that the padded test keeps', () => {
    const mesh = teachingMesh('shared-edges', 7);
    const bvh = buildBVH(mesh, { strategy: 'sah-binned', maxLeafSize: 1 });
    const rays = edgeAimedRays(mesh);
    expect(rays.length).toBeGreaterThan(1000);
    const rec = new CountingRecorder();
    const h = newHit();
    const g = newHit();
    let lost = 0;
    for (const ray of rays) {
      bruteForceClosestHit(mesh, ray, g);
      // Brute force (no boxes at all) hits every one of them, at the aimed point or before it.
      expect(g.prim).toBeGreaterThanOrEqual(0);
      expect(g.t).toBeLessThanOrEqual(1 + 1e-9);
      recordTraversal(bvh, mesh, ray, h, rec, { unpaddedBoxes: true });
      if (h.prim >= 0) expect(h.t).toBeGreaterThanOrEqual(g.t);
      if (h.prim !== g.prim) lost++;
      recordTraversal(bvh, mesh, ray, h, rec);
      expectSameClosest(h, g);
    }
    expect(lost).toBeGreaterThan(0);
  });
});
