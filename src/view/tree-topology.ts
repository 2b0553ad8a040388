/**
 * The tree's shape (parent, children, depth, leaves under each node) recovered from the BoxSet, so the tree view and
 * the 3D view can share node ids without the page ever reading the node format.
 *
 * Why this works: the node layout is depth-first (a node's left child is the next id, its right child follows the
 * left subtree), so the leaf flags in node-id order alone fix the tree: walking the ids in order, a node after an
 * inner node is that node's left child, and a node after a leaf is the right child of the nearest inner node still
 * waiting for one. The box list's depths are then checked against the depths that walk implies. The order of the
 * boxes within a depth does not matter. Pure data: no DOM, no three.js.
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

/** The worker's topology when the box set carries one (no per-node work here), else worked out from the boxes. */
export function topologyOf(boxes: BoxSet): TreeTopology {
  const t = boxes.topology;
  const n = boxes.nodeIds.length;
  if (t && t.depth.length === n) return { nodeCount: n, ...t, maxDepth: Math.max(0, boxes.depthStart.length - 2) };
  return topologyFromBoxes(boxes);
}

/** The topology from the box list alone (leaf flags in node-id order, see above). */
export function topologyFromBoxes(boxes: BoxSet): TreeTopology {
  const n = boxes.nodeIds.length;
  const levels = boxes.depthStart.length - 1;
  const depth = new Int32Array(n);
  const parent = new Int32Array(n).fill(-1);
  const left = new Int32Array(n).fill(-1);
  const right = new Int32Array(n).fill(-1);
  const leafCount = new Int32Array(n);
  const boxOf = new Int32Array(n).fill(-1);
  const leaf = new Uint8Array(n);
  for (let d = 0; d < levels; d++) {
    for (let b = boxes.depthStart[d]; b < boxes.depthStart[d + 1]; b++) {
      const id = boxes.nodeIds[b];
      if (id >= n) throw new Error(`box ${b} names node ${id}, but the tree has ${n} nodes`);
      if (boxOf[id] >= 0) throw new Error(`node ${id} appears twice in the box list`);
      boxOf[id] = b;
      depth[id] = d;
      leaf[id] = boxes.isLeaf[b];
    }
  }
  // Inner nodes still waiting for their right child, innermost on top.
  const waiting = new Int32Array(Math.max(1, levels));
  let top = 0;
  for (let id = 0; id < n; id++) {
    if (id > 0) {
      let p: number;
      if (leaf[id - 1] === 0) {
        p = id - 1;
        left[p] = id;
      } else {
        if (top === 0) throw new Error(`node ${id} follows the last leaf of the tree: the box list is not one tree`);
        p = waiting[--top];
        right[p] = id;
      }
      parent[id] = p;
      if (depth[id] !== depth[p] + 1) {
        throw new Error(`node ${id} is listed at depth ${depth[id]}, but its parent ${p} is at depth ${depth[p]}`);
      }
    }
    if (leaf[id] === 0) {
      if (top >= waiting.length) throw new Error(`inner node ${id} is deeper than the box list's ${levels} levels`);
      waiting[top++] = id;
    }
  }
  if (top > 0) throw new Error(`inner node ${waiting[top - 1]} has no right child in the box list`);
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
