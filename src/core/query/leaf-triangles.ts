/** The leaf-ordered triangle copy (BVH.leafTriangles) every non-ray query reads; made on first use, like the rays'. */
import { gatherLeafTriangles } from '../build/common';
import type { BVH, Mesh } from '../types';

export function leafTrianglesOf(bvh: BVH, mesh: Mesh): Float32Array {
  let tris = bvh.leafTriangles;
  if (tris === undefined || tris.length !== 9 * bvh.primIndices.length) {
    tris = gatherLeafTriangles(mesh, bvh.primIndices, new Float32Array(9 * bvh.primIndices.length));
    bvh.leafTriangles = tris;
  }
  return tris;
}

/** Number of triangles under each node, computed bottom-up (children follow parents in the depth-first layout). */
export function trianglesUnder(bvh: BVH, out: Uint32Array): Uint32Array {
  const u32 = bvh.u32;
  for (let i = bvh.nodeCount - 1; i >= 0; i--) {
    const meta = u32[8 * i + 7];
    out[i] = meta >= 4 ? meta >>> 2 : out[i + 1] + out[u32[8 * i + 6]];
  }
  return out;
}
