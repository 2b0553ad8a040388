/** Public types of the BVH core. Pure data: no DOM, no three.js. */

/** An indexed triangle mesh: 3 floats per vertex, 3 indices per triangle. */
export interface Mesh {
  positions: Float32Array;
  /** Triangle vertex indices; null means non-indexed (vertex 3i, 3i+1, 3i+2 form triangle i). */
  indices: Uint32Array | null;
}

export type Strategy = 'median' | 'sah-sweep' | 'sah-binned' | 'lbvh';
export type TriangleTest = 'watertight' | 'moller';

export interface BuildOptions {
  strategy?: Strategy;
  /** Bin count for sah-binned (2..256). */
  bins?: number;
  /** Maximum triangles per leaf (default 4). */
  maxLeafSize?: number;
  /** SAH traversal cost (default 1). */
  costTraversal?: number;
  /** SAH triangle cost (default 1). */
  costTriangle?: number;
  /** Called with a fraction 0..1 as the build progresses (optional, coarse). */
  onProgress?: (fraction: number) => void;
  /** Optional step recorder (see BuildRecorder); absent in the fast path. */
  recorder?: BuildRecorder | null;
  /**
   * Teaching variant (the article's pitfall "degenerate centroid-coincident splits"), median strategy only, TS core
   * only. Default true: a node whose centroids all coincide is split by triangle index (rule 6 of median.ts).
   * false: such a node becomes one leaf of all its triangles, what a builder that partitions by centroid value
   * ends with (every triangle falls on one side, so there is no split): the tree degenerates toward O(n).
   */
  coincidentFallback?: boolean;
}

/** A built tree in the flat format documented in format.ts. */
export interface BVH {
  /** nodeCount * 32 bytes; f32 and u32 views below share it. */
  buffer: ArrayBuffer;
  f32: Float32Array;
  u32: Uint32Array;
  nodeCount: number;
  /** Leaf-order permutation: primIndices[k] is the input triangle index of the k-th primitive. */
  primIndices: Uint32Array;
  triangleCount: number;
  strategy: Strategy;
  maxLeafSize: number;
  costTraversal: number;
  costTriangle: number;
  /**
   * Optional derived data for fast queries: the triangles' vertices copied in leaf order, 9 f32 per primitive
   * (v0, v1, v2 of triangle primIndices[k] at offset 9k). The first query on a tree makes it (so a build costs only
   * the tree); refit keeps it up to date. Memory: 36 bytes per triangle.
   */
  leafTriangles?: Float32Array;
  /** SAH cost (see sahCost) of the tree right after it was built; refit compares against it. */
  buildSahCost?: number;
  /** Depth of the deepest leaf (root = depth 0), as built. */
  maxDepth?: number;
}

/**
 * Optional hook a builder calls as it works, so the worker can record the build as step events.
 * Builders call it only when one is given (one null check per node: free when off).
 * `bounds` is [minX, minY, minZ, maxX, maxY, maxZ]; the array may be reused by the builder after the call.
 */
export interface BuildRecorder {
  nodeCreated(
    node: number,
    parent: number,
    depth: number,
    bounds: ArrayLike<number>,
    first: number,
    count: number,
  ): void;
  /** SAH only: candidate split positions on one axis and their SAH costs (n entries, capped by the builder). */
  splitCandidates(node: number, axis: number, positions: ArrayLike<number>, costs: ArrayLike<number>, n: number): void;
  /** The split made at `node`: axis, plane position, its cost and the cost of making the node a leaf instead. */
  splitChosen(node: number, axis: number, position: number, cost: number, leafCost: number, kind: SplitKind): void;
  leafMade(node: number, first: number, count: number, depth: number): void;
}
export type SplitKind = 'sah' | 'median' | 'morton' | 'fallback-median';
