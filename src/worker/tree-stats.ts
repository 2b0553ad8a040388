/**
 * The one place a built tree becomes the page's TreeStats (the worker's scene, the moving scenes' rebuilt trees, the
 * instance scene's TLAS), so every panel counts bytes and shape the same way.
 */
import { computeMetrics } from '../core/metrics';
import type { BVH } from '../core/types';
import type { EngineName, TreeStats } from './protocol';

export interface TreeStatsOptions {
  buildMs: number;
  /** The core that built the tree. */
  engine: EngineName;
  /** The core that answers its rays (the builder's when absent). */
  rays?: EngineName;
  engineNotice?: string | null;
  /** Bytes of the traversal entries the ray core laid out for this tree (0: none made). */
  traversalBytes?: number;
  /** 'instances': a TLAS, whose leaves hold instances (no leaf triangle copy is counted). */
  primitives?: TreeStats['primitives'];
}

export function treeStatsOf(bvh: BVH, o: TreeStatsOptions): TreeStats {
  const m = computeMetrics(bvh);
  const instances = o.primitives === 'instances';
  const bytesByPart = {
    nodes: bvh.buffer.byteLength,
    index: bvh.primIndices.byteLength,
    leafTriangles: !instances && bvh.leafTriangles ? bvh.leafTriangles.byteLength : 0,
    traversal: o.traversalBytes ?? 0,
  };
  return {
    ...(instances ? { primitives: 'instances' as const } : {}),
    triangles: m.triangles,
    nodes: m.nodes,
    leaves: m.leaves,
    maxDepth: m.maxDepth,
    meanLeafDepth: m.meanLeafDepth,
    sahCost: m.sahCost,
    bytes: bytesByPart.nodes + bytesByPart.index + bytesByPart.leafTriangles + bytesByPart.traversal,
    bytesByPart,
    maxLeafSize: bvh.maxLeafSize,
    buildMs: o.buildMs,
    strategy: bvh.strategy,
    engine: o.engine,
    rays: o.rays ?? o.engine,
    engineNotice: o.engineNotice ?? null,
  };
}
