/**
 * The instanced box lines and the worker's draw order: a depth range and the leaves-only filter are contiguous
 * instance ranges of the box list, and the ranges drawn hold exactly the nodes the filter asks for. The oracle is an
 * independent walk of the node format (recursion from the root: depth and leaf of every node), not the box list.
 */
import fc from 'fast-check';
import * as THREE from 'three';
import { describe, expect, it } from 'vitest';
import { buildBVH, isLeaf, rightChild, NODE_WORDS, type BVH, type Strategy } from '../../src/core';
import { icosphere } from '../../src/core/testing';
import { refit } from '../../src/core/refit';
import { BoxLines } from '../../src/view/box-lines';
import { boxSetOf } from '../../src/worker/boxes';

/** Depth and leaf flag of every node, by recursion over the node format. */
function walk(bvh: BVH): { depth: number[]; leaf: boolean[] } {
  const depth: number[] = new Array(bvh.nodeCount).fill(-1);
  const leaf: boolean[] = new Array(bvh.nodeCount).fill(false);
  const visit = (node: number, d: number) => {
    depth[node] = d;
    leaf[node] = isLeaf(bvh.u32, node);
    if (!leaf[node]) {
      visit(node + 1, d + 1);
      visit(rightChild(bvh.u32, node), d + 1);
    }
  };
  if (bvh.nodeCount > 0) visit(0, 0);
  return { depth, leaf };
}

/** Node ids the oracle says a filter shows. */
function expected(bvh: BVH, min: number, max: number, leavesOnly: boolean): number[] {
  const { depth, leaf } = walk(bvh);
  const out: number[] = [];
  for (let i = 0; i < bvh.nodeCount; i++)
    if (depth[i] >= min && depth[i] <= max && (!leavesOnly || leaf[i])) out.push(i);
  return out;
}

const sorted = (a: number[]) => [...a].sort((x, y) => x - y);

function randomMesh(seed: number, n: number) {
  let s = seed >>> 0 || 1;
  const rnd = () => ((s = (s * 1664525 + 1013904223) >>> 0) / 2 ** 32) * 10 - 5;
  const positions = new Float32Array(n * 9);
  for (let i = 0; i < n; i++) {
    const c = [rnd(), rnd(), rnd()];
    for (let v = 0; v < 9; v++) positions[9 * i + v] = c[v % 3] + rnd() * 0.1;
  }
  return { positions, indices: null };
}

describe('boxSetOf draw order', () => {
  it('puts each depth in one range, inner nodes before leaves, with every node once and its own bounds', () => {
    fc.assert(
      fc.property(
        fc.integer({ min: 1, max: 2 ** 31 - 1 }),
        fc.integer({ min: 1, max: 200 }),
        fc.constantFrom<Strategy>('median', 'sah-binned', 'sah-sweep', 'lbvh'),
        fc.integer({ min: 1, max: 5 }),
        (seed, n, strategy, maxLeafSize) => {
          const bvh = buildBVH(randomMesh(seed, n), { strategy, maxLeafSize });
          const set = boxSetOf(bvh);
          const { depth, leaf } = walk(bvh);
          const levels = Math.max(...depth) + 1;
          expect(set.depthStart.length).toBe(levels + 1);
          expect(set.depthStart[levels]).toBe(bvh.nodeCount);
          for (let d = 0; d < levels; d++) {
            const inner = set.nodeIds.slice(set.depthStart[d], set.leafStart[d]);
            const leaves = set.nodeIds.slice(set.leafStart[d], set.depthStart[d + 1]);
            const innerWant: number[] = [];
            const leafWant: number[] = [];
            for (let i = 0; i < bvh.nodeCount; i++) if (depth[i] === d) (leaf[i] ? leafWant : innerWant).push(i);
            expect(sorted(Array.from(inner))).toEqual(innerWant);
            expect(sorted(Array.from(leaves))).toEqual(leafWant);
          }
          for (let b = 0; b < bvh.nodeCount; b++) {
            const id = set.nodeIds[b];
            expect(set.isLeaf[b]).toBe(leaf[id] ? 1 : 0);
            for (let w = 0; w < 6; w++) expect(set.bounds[6 * b + w]).toBe(bvh.f32[id * NODE_WORDS + w]);
          }
        },
      ),
      { numRuns: 60 },
    );
  });
});

describe('BoxLines', () => {
  const bvh = buildBVH(icosphere(3), { strategy: 'median', maxLeafSize: 2 });
  const boxes = boxSetOf(bvh);
  const maxDepth = Math.max(...walk(bvh).depth);

  it('draws every box by default, and a depth range as one instance range per level of the full buffer', () => {
    const lines = new BoxLines(boxes);
    expect(lines.visibleCount()).toBe(bvh.nodeCount);
    expect(sorted(lines.drawnNodeIds())).toEqual(expected(bvh, 0, 99, false));
    for (const [a, b] of [
      [1, 3],
      [0, 0],
      [2, maxDepth],
      [maxDepth, maxDepth],
    ]) {
      lines.setDepthRange(a, b);
      expect(sorted(lines.drawnNodeIds())).toEqual(expected(bvh, a, b, false));
      const ranges = lines.drawnRanges();
      expect(ranges.every((r) => r.buffer === 'all')).toBe(true);
      // Consecutive levels are consecutive ranges: the depth range is one contiguous instance range overall.
      for (let k = 1; k < ranges.length; k++) expect(ranges[k].start).toBe(ranges[k - 1].start + ranges[k - 1].count);
      expect(lines.visibleCount()).toBe(expected(bvh, a, b, false).length);
    }
  });

  it('leaves only: per level the tail range of that level, exactly the leaves', () => {
    const lines = new BoxLines(boxes);
    lines.setFilter({ minDepth: 0, maxDepth: 99, leavesOnly: true, only: null });
    expect(sorted(lines.drawnNodeIds())).toEqual(expected(bvh, 0, 99, true));
    lines.setFilter({ minDepth: 3, maxDepth: 5, leavesOnly: true, only: null });
    expect(sorted(lines.drawnNodeIds())).toEqual(expected(bvh, 3, 5, true));
    for (const r of lines.drawnRanges()) expect(r.start + r.count).toBe(boxes.depthStart[r.depth + 1]);
  });

  it('a node mask draws the masked nodes in range, from the compact buffer', () => {
    const lines = new BoxLines(boxes);
    const only = new Uint8Array(bvh.nodeCount);
    for (let i = 0; i < bvh.nodeCount; i += 3) only[i] = 1;
    lines.setFilter({ minDepth: 2, maxDepth: 99, leavesOnly: false, only });
    const want = expected(bvh, 2, 99, false).filter((i) => only[i] === 1);
    expect(sorted(lines.drawnNodeIds())).toEqual(want);
    expect(lines.visibleCount()).toBe(want.length);
    expect(lines.drawnRanges().every((r) => r.buffer === 'subset')).toBe(true);
    // The compact buffer holds the masked boxes' own bounds, in drawn order.
    const drawn = lines.drawnNodeIds();
    const visible = lines.object.children.find((o) => o.visible) as THREE.LineSegments;
    const min = visible.geometry.getAttribute('boxMin') as THREE.InterleavedBufferAttribute;
    const data = min.data.array as Float32Array;
    for (let k = 0; k < drawn.length; k++) {
      for (let w = 0; w < 6; w++) expect(data[6 * k + w]).toBe(bvh.f32[drawn[k] * NODE_WORDS + w]);
    }
  });

  it('draws each wanted range from the chunks that hold it: attribute offsets into views of the one box list', () => {
    for (const chunk of [5, 7, 1000]) {
      const lines = new BoxLines(boxes, chunk);
      for (const leavesOnly of [false, true]) {
        lines.setFilter({ minDepth: 2, maxDepth: 5, leavesOnly, only: null });
        expect(lines.pump(Infinity)).toBe(false);
        // Every visible object draws instances [first, first + count) of a view into boxes.bounds.
        const drawn: number[] = [];
        for (const o of lines.object.children) {
          if (!o.visible) continue;
          const g = (o as THREE.LineSegments).geometry as THREE.InstancedBufferGeometry;
          const min = g.getAttribute('boxMin') as THREE.InterleavedBufferAttribute;
          const max = g.getAttribute('boxMax') as THREE.InterleavedBufferAttribute;
          const view = min.data.array as Float32Array;
          expect(view.buffer).toBe(boxes.bounds.buffer);
          expect(view.length).toBeLessThanOrEqual(6 * chunk);
          expect(max.offset).toBe(min.offset + 3);
          const first = view.byteOffset / 24 + min.offset / 6;
          for (let k = 0; k < g.instanceCount; k++) drawn.push(boxes.nodeIds[first + k]);
        }
        expect(sorted(drawn)).toEqual(expected(bvh, 2, 5, leavesOnly));
      }
    }
  });

  it('uploads new chunks within a byte budget per frame, always making progress', () => {
    const lines = new BoxLines(boxes, 4);
    lines.setDepthRange(0, 99);
    const budget = 4 * 24 * 3;
    const bytesOf = (o: THREE.Object3D) =>
      (
        ((o as THREE.LineSegments).geometry.getAttribute('boxMin') as THREE.InterleavedBufferAttribute).data
          .array as Float32Array
      ).byteLength;
    let seen = new Set<THREE.Object3D>();
    let more = true;
    while (more) {
      more = lines.pump(budget);
      const now = new Set(lines.object.children.filter((o) => o.visible));
      const fresh = [...now].filter((o) => !seen.has(o));
      expect(fresh.length).toBeGreaterThan(0);
      const bytes = fresh.reduce((s, o) => s + bytesOf(o), 0);
      expect(fresh.length === 1 || bytes <= budget).toBe(true);
      for (const o of seen) expect(now.has(o)).toBe(true);
      seen = now;
    }
    expect(sorted(lines.drawnNodeIds())).toEqual(expected(bvh, 0, 99, false));
  });

  it("takes a refitted tree's bounds in place: every drawn chunk shows them and is marked for re-upload", () => {
    const mesh = icosphere(2);
    const tree = buildBVH(mesh, { strategy: 'sah-binned', maxLeafSize: 2 });
    const set = boxSetOf(tree);
    const lines = new BoxLines(set, 5);
    lines.setDepthRange(0, 99);
    lines.pump(Infinity);
    // The refit's oracle: a box set made from scratch over the moved mesh with the same topology.
    const moved = { positions: mesh.positions.map((x, i) => x * (1 + (i % 3) * 0.5) + 2), indices: mesh.indices };
    const after = structuredClone(tree);
    refit(after, moved);
    const want = boxSetOf(after);
    expect(want.nodeIds).toEqual(set.nodeIds);
    const versions = lines.object.children.map(
      (o) =>
        ((o as THREE.LineSegments).geometry.getAttribute('boxMin') as THREE.InterleavedBufferAttribute | undefined)
          ?.data.version ?? -1,
    );
    expect(lines.setBounds(want.bounds.slice())).toBe(true);
    let checked = 0;
    lines.object.children.forEach((o, i) => {
      if (!o.visible) return;
      const min = (o as THREE.LineSegments).geometry.getAttribute('boxMin') as THREE.InterleavedBufferAttribute;
      const view = min.data.array as Float32Array;
      const first = view.byteOffset / 4;
      expect(Array.from(view)).toEqual(Array.from(want.bounds.subarray(first, first + view.length)));
      expect(min.data.version).toBeGreaterThan(versions[i]);
      checked++;
    });
    expect(checked).toBeGreaterThan(3);
    expect(lines.setBounds(new Float32Array(6))).toBe(false);
  });
});
