/**
 * three-mesh-bvh (the reference JS BVH for three.js) as a benchmark baseline: build with its SAH or
 * CENTER strategy, cast the same rays with `raycastFirst`, and compute ITS tree's SAH cost with OUR
 * formula (core sahCost) by converting its node buffer to our format, so costs are comparable.
 *
 * three-mesh-bvh's node layout (src/core/utils/nodeBufferUtils.js, 0.9.x): 32 bytes per node,
 * depth-first with the left child right after its parent, floats 0..5 = bounds (min xyz, max xyz);
 * leaf: u32 word 6 = first triangle, u16 halfword 14 = count, u16 halfword 15 = 0xFFFF;
 * inner: u32 word 6 = right child offset RELATIVE to the node (in nodes), u32 word 7 = split axis.
 */
import { BufferAttribute, BufferGeometry, DoubleSide, Ray, Vector3 } from 'three';
import { CENTER, MeshBVH, SAH } from 'three-mesh-bvh';
import { sahCost } from '../core/index';
import { NODE_WORDS, writeInner, writeLeaf } from '../core/format';
import type { BVH, Mesh } from '../core/types';

export type ThreeStrategy = 'SAH' | 'CENTER';

const LEAF_FLAG = 0xffff;

/** A fresh indexed BufferGeometry of the mesh (three-mesh-bvh reorders the index of what it is given). */
export function meshGeometry(mesh: Mesh): BufferGeometry {
  const geometry = new BufferGeometry();
  geometry.setAttribute('position', new BufferAttribute(mesh.positions.slice(), 3));
  let index: Uint32Array;
  if (mesh.indices) index = mesh.indices.slice();
  else {
    index = new Uint32Array(mesh.positions.length / 3);
    for (let i = 0; i < index.length; i++) index[i] = i;
  }
  geometry.setIndex(new BufferAttribute(index, 1));
  return geometry;
}

export function buildThreeBvh(geometry: BufferGeometry, strategy: ThreeStrategy, leafSize: number): MeshBVH {
  return new MeshBVH(geometry, { strategy: strategy === 'SAH' ? SAH : CENTER, targetLeafSize: leafSize });
}

/** three-mesh-bvh's first root converted to our node format (for our metrics). */
export function toOurFormat(bvh: MeshBVH, triangleCount: number): BVH {
  const roots = (bvh as unknown as { _roots: ArrayBuffer[] })._roots;
  if (roots.length !== 1) throw new Error(`three-mesh-bvh built ${roots.length} roots; expected 1`);
  const src = roots[0];
  const nodeCount = src.byteLength / 32;
  const f32In = new Float32Array(src);
  const u32In = new Uint32Array(src);
  const u16In = new Uint16Array(src);
  const buffer = new ArrayBuffer(src.byteLength);
  const f32 = new Float32Array(buffer);
  const u32 = new Uint32Array(buffer);
  for (let i = 0; i < nodeCount; i++) {
    const o = i * NODE_WORDS;
    for (let k = 0; k < 6; k++) f32[o + k] = f32In[o + k];
    if (u16In[2 * o + 15] === LEAF_FLAG) writeLeaf(u32, i, u32In[o + 6], u16In[2 * o + 14]);
    else writeInner(u32, i, i + u32In[o + 6], u32In[o + 7]);
  }
  const primIndices = new Uint32Array(triangleCount);
  for (let i = 0; i < triangleCount; i++) primIndices[i] = i;
  return {
    buffer,
    f32,
    u32,
    nodeCount,
    primIndices,
    triangleCount,
    strategy: 'median',
    maxLeafSize: 0,
    costTraversal: 1,
    costTriangle: 1,
  };
}

/** SAH cost of a three-mesh-bvh tree by our formula, with our default costs (traversal 1, triangle 1). */
export function threeSahCost(bvh: MeshBVH, triangleCount: number, costTraversal = 1, costTriangle = 1): number {
  const ours = toOurFormat(bvh, triangleCount);
  ours.costTraversal = costTraversal;
  ours.costTriangle = costTriangle;
  return sahCost(ours);
}

const ray = new Ray(new Vector3(), new Vector3());

/** Closest hits with raycastFirst (double-sided, like our core). outT = distance (= t for unit directions). */
export function traceThree(bvh: MeshBVH, rays: Float64Array, outT: Float64Array): number {
  const n = rays.length / 6;
  let hits = 0;
  for (let i = 0; i < n; i++) {
    const r = 6 * i;
    ray.origin.set(rays[r], rays[r + 1], rays[r + 2]);
    ray.direction.set(rays[r + 3], rays[r + 4], rays[r + 5]);
    const hit = bvh.raycastFirst(ray, DoubleSide, 0, Infinity);
    if (hit) {
      outT[i] = hit.distance;
      hits++;
    } else outT[i] = Infinity;
  }
  return hits;
}
