/**
 * The tree view's topology is recovered from the depth-ordered BoxSet alone; it must agree with the node format
 * (left child = i + 1, right child in word 6, leaves) for every builder on random meshes.
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { buildBVH, isLeaf, rightChild, type Mesh, type Strategy } from '../../src/core';
import { pathTo, topologyFromBoxes, topologyOf, type TreeTopology } from '../../src/view/tree-topology';
import { boxSetOf } from '../../src/worker/boxes';

function randomMesh(seed: number, n: number): Mesh {
  let s = seed >>> 0 || 1;
  const rnd = () => ((s = (s * 1664525 + 1013904223) >>> 0) / 2 ** 32) * 10 - 5;
  const positions = new Float32Array(n * 9);
  for (let i = 0; i < n; i++) {
    const cx = rnd();
    const cy = rnd();
    const cz = rnd();
    for (let v = 0; v < 3; v++) {
      positions[9 * i + 3 * v] = cx + rnd() * 0.1;
      positions[9 * i + 3 * v + 1] = cy + rnd() * 0.1;
      positions[9 * i + 3 * v + 2] = cz + rnd() * 0.1;
    }
  }
  return { positions, indices: null };
}

const STRATEGIES: Strategy[] = ['median', 'sah-binned', 'sah-sweep', 'lbvh'];

describe('topologyOf', () => {
  it('matches the node format for every builder', () => {
    fc.assert(
      fc.property(
        fc.integer({ min: 1, max: 2 ** 31 - 1 }),
        fc.integer({ min: 1, max: 300 }),
        fc.constantFrom(...STRATEGIES),
        fc.integer({ min: 1, max: 6 }),
        (seed, n, strategy, maxLeafSize) => {
          const bvh = buildBVH(randomMesh(seed, n), { strategy, maxLeafSize });
          // Both ways: the worker's (read from the nodes) and the page's fallback (from the box list alone).
          const set = boxSetOf(bvh);
          const fromBoxes = topologyFromBoxes(set);
          const topo: TreeTopology = topologyOf(set);
          for (const k of ['depth', 'parent', 'left', 'right', 'leafCount', 'boxOf'] as const) {
            expect(Array.from(fromBoxes[k])).toEqual(Array.from(topo[k]));
          }
          for (let b = 0; b < bvh.nodeCount; b++) expect(topo.boxOf[set.nodeIds[b]]).toBe(b);
          expect(topo.nodeCount).toBe(bvh.nodeCount);
          let leaves = 0;
          for (let i = 0; i < bvh.nodeCount; i++) {
            if (isLeaf(bvh.u32, i)) {
              leaves++;
              expect(topo.left[i]).toBe(-1);
              expect(topo.leafCount[i]).toBe(1);
            } else {
              expect(topo.left[i]).toBe(i + 1);
              expect(topo.right[i]).toBe(rightChild(bvh.u32, i));
              expect(topo.parent[i + 1]).toBe(i);
              expect(topo.parent[rightChild(bvh.u32, i)]).toBe(i);
              expect(topo.depth[i + 1]).toBe(topo.depth[i] + 1);
              expect(topo.leafCount[i]).toBe(topo.leafCount[i + 1] + topo.leafCount[topo.right[i]]);
              // A subtree is the contiguous id range i .. i + 2 * leaves - 2 (depth-first layout, binary tree).
              expect(topo.right[i]).toBeLessThan(i + 2 * topo.leafCount[i] - 1);
            }
          }
          expect(topo.parent[0]).toBe(-1);
          expect(topo.leafCount[0]).toBe(leaves);
          const last = bvh.nodeCount - 1;
          const path = pathTo(topo, last);
          expect(path[0]).toBe(0);
          expect(path[path.length - 1]).toBe(last);
          expect(path.length).toBe(topo.depth[last] + 1);
        },
      ),
      { numRuns: 60 },
    );
  });

  it('handles a single-leaf tree', () => {
    const topo = topologyOf(boxSetOf(buildBVH(randomMesh(3, 1), { maxLeafSize: 4 })));
    expect(topo.nodeCount).toBe(1);
    expect(topo.maxDepth).toBe(0);
    expect(topo.leafCount[0]).toBe(1);
  });

  it('rejects a box list whose inner node lacks children, naming the node', () => {
    const boxes = boxSetOf(buildBVH(randomMesh(5, 40), { maxLeafSize: 2 }));
    const broken = { ...boxes, isLeaf: boxes.isLeaf.slice() };
    const lastLevel = broken.depthStart[broken.depthStart.length - 2];
    broken.isLeaf[lastLevel] = 0; // a deepest-level node claims to be inner
    const id = broken.nodeIds[lastLevel];
    // Its "left child" (the next id) is not one level deeper, or there is no next id at all.
    expect(() => topologyFromBoxes(broken)).toThrow(
      new RegExp(`node ${id + 1} is listed at depth \\d+, but its parent ${id}|inner node ${id} has no right child`),
    );
  });

  it('rejects a box list that is not one tree (a leaf flag flipped to inner high up), naming a node', () => {
    const boxes = boxSetOf(buildBVH(randomMesh(6, 40), { maxLeafSize: 2 }));
    const broken = { ...boxes, isLeaf: boxes.isLeaf.slice() };
    const firstLeaf = broken.isLeaf.indexOf(1);
    broken.isLeaf[firstLeaf] = 0;
    expect(() => topologyFromBoxes(broken)).toThrow(/node \d+/);
  });
});
