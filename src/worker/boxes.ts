/**
 * Turns a tree (core node format) into the box list the view draws, so the view never needs to know the node layout.
 * The list is in draw order, prepared here (in the worker) so the page does no per-box work:
 *   depth-major (every depth-0 box, then depth 1, ...), and within one depth the inner nodes first, then the leaves,
 *   each group in node-id order.
 * So the boxes of a depth range [a, b] are the one contiguous range [depthStart[a], depthStart[b + 1]), and the
 * leaves of depth d are the contiguous range [leafStart[d], depthStart[d + 1]): a depth slider or the leaves-only
 * switch changes which instance ranges are drawn, never the data (src/view/box-lines.ts).
 */
import { NODE_WORDS, isLeaf, rightChild } from '../core/format';
import type { BVH } from '../core/types';
import type { BoxSet, BoxTopology } from './protocol';

export function boxSetOf(bvh: BVH): BoxSet {
  const n = bvh.nodeCount;
  const u32 = bvh.u32;
  const depth = new Uint32Array(n);
  let maxDepth = 0;
  // Depth-first layout: a parent precedes its children, so one forward pass assigns depths.
  for (let i = 0; i < n; i++) {
    if (!isLeaf(u32, i)) {
      const d = depth[i] + 1;
      depth[i + 1] = d;
      depth[rightChild(u32, i)] = d;
      if (d > maxDepth) maxDepth = d;
    }
  }
  const levels = n === 0 ? 0 : maxDepth + 1;
  // Counts per depth: inner nodes and leaves; then the starts of both groups.
  const innerCount = new Uint32Array(levels);
  const leafCount = new Uint32Array(levels);
  for (let i = 0; i < n; i++) {
    if (isLeaf(u32, i)) leafCount[depth[i]]++;
    else innerCount[depth[i]]++;
  }
  const depthStart = new Uint32Array(levels + 1);
  const leafStart = new Uint32Array(levels);
  for (let d = 0; d < levels; d++) {
    leafStart[d] = depthStart[d] + innerCount[d];
    depthStart[d + 1] = leafStart[d] + leafCount[d];
  }
  const innerCursor = depthStart.slice(0, Math.max(levels, 1));
  const leafCursor = leafStart.slice();
  const bounds = new Float32Array(n * 6);
  const nodeIds = new Uint32Array(n);
  const leaf = new Uint8Array(n);
  const f32 = bvh.f32;
  for (let i = 0; i < n; i++) {
    const isL = isLeaf(u32, i);
    const k = isL ? leafCursor[depth[i]]++ : innerCursor[depth[i]]++;
    nodeIds[k] = i;
    leaf[k] = isL ? 1 : 0;
    const o = i * NODE_WORDS;
    const b = k * 6;
    bounds[b] = f32[o];
    bounds[b + 1] = f32[o + 1];
    bounds[b + 2] = f32[o + 2];
    bounds[b + 3] = f32[o + 3];
    bounds[b + 4] = f32[o + 4];
    bounds[b + 5] = f32[o + 5];
  }
  return { bounds, nodeIds, depthStart, leafStart, isLeaf: leaf, topology: topologyOfTree(bvh, depth, nodeIds) };
}

/** The tree's shape per node id, read from the node format (the page's tree view needs it; it never reads nodes). */
function topologyOfTree(bvh: BVH, depth: Uint32Array, nodeIds: Uint32Array): BoxTopology {
  const n = bvh.nodeCount;
  const u32 = bvh.u32;
  const parent = new Int32Array(n).fill(-1);
  const left = new Int32Array(n).fill(-1);
  const right = new Int32Array(n).fill(-1);
  const leafCount = new Int32Array(n);
  const boxOf = new Int32Array(n);
  for (let i = 0; i < n; i++) {
    if (isLeaf(u32, i)) continue;
    const r = rightChild(u32, i);
    left[i] = i + 1;
    right[i] = r;
    parent[i + 1] = i;
    parent[r] = i;
  }
  // Children have larger ids than their parent (depth-first), so a backward pass sums the leaves.
  for (let i = n - 1; i >= 0; i--) leafCount[i] = left[i] < 0 ? 1 : leafCount[left[i]] + leafCount[right[i]];
  for (let b = 0; b < n; b++) boxOf[nodeIds[b]] = b;
  return { depth: new Int32Array(depth.buffer, depth.byteOffset, n), parent, left, right, leafCount, boxOf };
}
