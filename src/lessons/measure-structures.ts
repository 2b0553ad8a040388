/**
 * The "BVH vs other structures" lesson's measurements (lessons worker): the scene on screen seen from above, split
 * by a kd-tree, a uniform grid and a quadtree (structures2d.ts), with each structure's references, straddlers and
 * empty cells, against the BVH on screen: one reference per triangle, and the sibling pairs whose boxes overlap.
 */
import type { BVH, Mesh } from '../core/types';
import type { Facts } from './facts';
import {
  buildGrid2D,
  buildKdTree2D,
  buildQuadtree2D,
  bvhOverlap2D,
  overlapArea,
  partitionCounts,
  type Partition,
} from './structures2d';

const STRUCTURES_MAX = 4096;

/** x, z of every vertex, 6 numbers per triangle. */
export function trianglesFromAbove(mesh: Mesh): Float64Array {
  const n = mesh.indices ? mesh.indices.length / 3 : mesh.positions.length / 9;
  const out = new Float64Array(6 * n);
  for (let t = 0; t < n; t++)
    for (let k = 0; k < 3; k++) {
      const v = mesh.indices ? mesh.indices[3 * t + k] : 3 * t + k;
      out[6 * t + 2 * k] = mesh.positions[3 * v];
      out[6 * t + 2 * k + 1] = mesh.positions[3 * v + 2];
    }
  return out;
}

export function structureFacts(mesh: Mesh, bvh: BVH, f: Facts): void {
  const tris = trianglesFromAbove(mesh);
  const n = tris.length / 6;
  if (n === 0 || n > STRUCTURES_MAX || !f.tree) return;
  const kd = buildKdTree2D(tris, 1);
  const grid = buildGrid2D(tris);
  const quad = buildQuadtree2D(tris, 1);
  const put = (p: Partition, prefix: 'kd' | 'grid' | 'quad') => {
    const c = partitionCounts(p, n);
    f[`${prefix}Refs`] = c.refs;
    f[`${prefix}Cells`] = c.cells;
    f[`${prefix}Empty`] = c.emptyCells;
    f[`${prefix}Straddlers`] = c.straddlers;
    f[`${prefix}MaxCells`] = c.maxCellsPerTri;
    f[`${prefix}RefsPerTri`] = c.refs / n;
    // Space partitions never overlap: counted, not assumed (pairs of leaf cells sharing area).
    let overlapping = 0;
    for (let i = 0; i < p.cells.length; i++)
      for (let j = i + 1; j < p.cells.length; j++) if (overlapArea(p.cells[i].rect, p.cells[j].rect) > 0) overlapping++;
    f[`${prefix}OverlapPairs`] = overlapping;
    return c.perTri;
  };
  const per = { kd: put(kd, 'kd'), grid: put(grid, 'grid'), quad: put(quad, 'quad') };
  const t = f.tree;
  const o = bvhOverlap2D(t.bounds, t.left, t.right, t.depth, t.count);
  f.bvhRefs = o.refs;
  const leavesOf = new Uint32Array(n);
  for (let i = 0; i < bvh.primIndices.length; i++) leavesOf[bvh.primIndices[i]]++;
  f.bvhStraddlers = leavesOf.filter((k) => k > 1).length;
  f.bvhSiblingPairs = o.pairs;
  f.bvhOverlapPairs = o.overlapping;
  f.bvhOverlapPct = o.overlapPct;
  const slim = (p: Partition) => ({
    cells: p.cells.map((c) => ({ rect: c.rect, count: c.tris.length })),
    lines: p.lines,
  });
  f.structures = { kd: slim(kd), grid: slim(grid), quad: slim(quad), perTri: per, overlaps: o.rects };
}
