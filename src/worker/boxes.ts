/**
 * Turns a tree (core node format) into the depth-ordered box list the view draws, so the view never
 * needs to know the node layout.
 */
import { NODE_WORDS, isLeaf, rightChild } from '../core/format';
import type { BVH } from '../core/types';
import type { BoxSet } from './protocol';

export function boxSetOf(bvh: BVH): BoxSet {
  const n = bvh.nodeCount;
  const depth = new Uint32Array(n);
  let maxDepth = 0;
  // Depth-first layout: a parent precedes its children, so one forward pass assigns depths.
  for (let i = 0; i < n; i++) {
    if (!isLeaf(bvh.u32, i)) {
      const d = depth[i] + 1;
      depth[i + 1] = d;
      depth[rightChild(bvh.u32, i)] = d;
      if (d > maxDepth) maxDepth = d;
    }
  }
  const levels = n === 0 ? 0 : maxDepth + 1;
  const depthStart = new Uint32Array(levels + 1);
  for (let i = 0; i < n; i++) depthStart[depth[i] + 1]++;
  for (let d = 0; d < levels; d++) depthStart[d + 1] += depthStart[d];
  const cursor = depthStart.slice(0, Math.max(levels, 1));
  const bounds = new Float32Array(n * 6);
  const nodeIds = new Uint32Array(n);
  const leaf = new Uint8Array(n);
  for (let i = 0; i < n; i++) {
    const k = cursor[depth[i]]++;
    nodeIds[k] = i;
    leaf[k] = isLeaf(bvh.u32, i) ? 1 : 0;
    for (let w = 0; w < 6; w++) bounds[k * 6 + w] = bvh.f32[i * NODE_WORDS + w];
  }
  return { bounds, nodeIds, depthStart, isLeaf: leaf };
}
