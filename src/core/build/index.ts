/** buildBVH: validates the mesh, resolves options and dispatches to the chosen builder. */
import { sahCost } from '../metrics';
import type { BuildOptions, BVH, Mesh } from '../types';
import { validateMesh } from '../validate';
import { resolveOptions } from './common';
import { buildMedian } from './median';
import { buildSahBinned } from './sah-binned';
import { buildSahSweep } from './sah-sweep';
import { buildLbvh } from './lbvh';

export function buildBVH(mesh: Mesh, options?: BuildOptions): BVH {
  validateMesh(mesh);
  const opts = resolveOptions(options);
  let bvh: BVH;
  switch (opts.strategy) {
    case 'median':
      bvh = buildMedian(mesh, opts);
      break;
    case 'sah-sweep':
      bvh = buildSahSweep(mesh, opts);
      break;
    case 'lbvh':
      bvh = buildLbvh(mesh, opts);
      break;
    case 'sah-binned':
    default:
      bvh = buildSahBinned(mesh, opts);
  }
  bvh.buildSahCost = sahCost(bvh);
  return bvh;
}
