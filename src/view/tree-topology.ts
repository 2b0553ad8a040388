/**
 * The tree's shape (parent, children, depth, leaves under each node) recovered from the depth-ordered BoxSet, so the
 * tree view and the 3D view can share node ids without the page ever reading the node format.
 *
 * Why this works: boxSetOf lists each depth's nodes in node-id order, and the layout is depth-first, so the
 * children of the inner nodes of depth d appear at depth d + 1 in the same order as their parents, two by two
 * (left then right). Pure data: no DOM, no three.js.
 */
import type { BoxSet } from '../worker/protocol';

export interface TreeTopology {
  nodeCount: number;
  /** Per node id. */
  depth: Int32Array;
  parent: Int32Array;
  /** -1 for leaves. */
  left: Int32Array;
  right: Int32Array;
  /** Leaves in the subtree (1 for a leaf). */
  leafCount: Int32Array;
  /** Node id -> index in the BoxSet's arrays. */
  boxOf: Int32Array;
  maxDepth: number;
}

export function topologyOf(boxes: BoxSet): TreeTopology {
  const n = boxes.nodeIds.length;
  const levels = boxes.depthStart.length - 1;
  const depth = new Int32Array(n);
  const parent = new Int32Array(n).fill(-1);
  const left = new Int32Array(n).fill(-1);
  const right = new Int32Array(n).fill(-1);
  const leafCount = new Int32Array(n);
  const boxOf = new Int32Array(n).fill(-1);
  for (let d = 0; d < levels; d++) {
    let child = d + 1 < levels ? boxes.depthStart[d + 1] : n;
    for (let b = boxes.depthStart[d]; b < boxes.depthStart[d + 1]; b++) {
      const id = boxes.nodeIds[b];
      if (id >= n) throw new Error(`box ${b} names node ${id}, but the tree has ${n} nodes`);
      boxOf[id] = b;
      depth[id] = d;
      if (boxes.isLeaf[b] === 1) continue;
      if (d + 1 >= levels || child + 1 >= boxes.depthStart[d + 2]) {
        throw new Error(`inner node ${id} at depth ${d} has no children in the box list`);
      }
      const l = boxes.nodeIds[child];
      const r = boxes.nodeIds[child + 1];
      if (l !== id + 1) throw new Error(`inner node ${id}: expected its left child ${id + 1} next, found ${l}`);
      left[id] = l;
      right[id] = r;
      parent[l] = id;
      parent[r] = id;
      child += 2;
    }
  }
  // Children have larger ids than their parent (depth-first), so a backward pass sums the leaves.
  for (let id = n - 1; id >= 0; id--) leafCount[id] = left[id] < 0 ? 1 : leafCount[left[id]] + leafCount[right[id]];
  return { nodeCount: n, depth, parent, left, right, leafCount, boxOf, maxDepth: Math.max(0, levels - 1) };
}

/** Ancestors of `node` from the root down to the node itself. */
export function pathTo(topo: TreeTopology, node: number): number[] {
  const path: number[] = [];
  for (let k = node; k >= 0; k = topo.parent[k]) path.push(k);
  return path.reverse();
}
