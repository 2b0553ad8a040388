/**
 * The batched box lines draw exactly the boxes the filter asks for (depth range, leaves only, a node mask), by
 * rewriting the index buffer: each drawn box contributes its 12 edges over its own 8 corners.
 */
import { describe, expect, it } from 'vitest';
import { buildBVH, isLeaf } from '../../src/core';
import { icosphere } from '../../src/core/testing';
import { BoxLines } from '../../src/view/box-lines';
import { topologyOf } from '../../src/view/tree-topology';
import { boxSetOf } from '../../src/worker/boxes';

const bvh = buildBVH(icosphere(3), { strategy: 'median', maxLeafSize: 2 });
const boxes = boxSetOf(bvh);
const topo = topologyOf(boxes);

/** Node ids whose boxes the index buffer draws, recovered from the drawn corner indices. */
function drawnNodes(lines: BoxLines): Set<number> {
  const g = lines.object.geometry;
  const index = g.getIndex()!.array as Uint32Array;
  const out = new Set<number>();
  for (let k = 0; k < g.drawRange.count; k += 24) out.add(boxes.nodeIds[Math.floor(index[k] / 8)]);
  return out;
}

describe('BoxLines', () => {
  it('draws every box by default and a depth range on request', () => {
    const lines = new BoxLines(boxes);
    expect(lines.visibleCount()).toBe(bvh.nodeCount);
    lines.setDepthRange(1, 3);
    const drawn = drawnNodes(lines);
    expect(lines.visibleCount()).toBe(drawn.size);
    for (let i = 0; i < bvh.nodeCount; i++) {
      expect(drawn.has(i)).toBe(topo.depth[i] >= 1 && topo.depth[i] <= 3);
    }
  });

  it('draws only leaves, or only masked nodes, within the depth range', () => {
    const lines = new BoxLines(boxes);
    lines.setFilter({ minDepth: 0, maxDepth: 99, leavesOnly: true, only: null });
    let leaves = 0;
    for (let i = 0; i < bvh.nodeCount; i++) if (isLeaf(bvh.u32, i)) leaves++;
    expect(lines.visibleCount()).toBe(leaves);
    for (const n of drawnNodes(lines)) expect(isLeaf(bvh.u32, n)).toBe(true);

    const only = new Uint8Array(bvh.nodeCount);
    for (let i = 0; i < bvh.nodeCount; i += 3) only[i] = 1;
    lines.setFilter({ minDepth: 2, maxDepth: 99, leavesOnly: false, only });
    const drawn = drawnNodes(lines);
    for (let i = 0; i < bvh.nodeCount; i++) expect(drawn.has(i)).toBe(only[i] === 1 && topo.depth[i] >= 2);
  });

  it('connects each box’s own 8 corners with 12 edges', () => {
    const lines = new BoxLines(boxes);
    const index = lines.object.geometry.getIndex()!.array as Uint32Array;
    for (let b = 0; b < 5; b++) {
      const used = new Set<number>();
      for (let e = 0; e < 24; e++) used.add(index[b * 24 + e] - 8 * Math.floor(index[b * 24] / 8));
      expect([...used].sort((x, y) => x - y)).toEqual([0, 1, 2, 3, 4, 5, 6, 7]);
    }
  });
});
