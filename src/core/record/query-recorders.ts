/**
 * Hooks the collision, culling and nearest-point queries call at each decision when a recorder is given (one null
 * check per node when none is: the fast path pays nothing else). Node ids are node indices of the tree they name;
 * prims are input-order triangle indices. The worker can implement them with its struct-of-arrays event writer; the
 * tests implement them with plain arrays to check the decisions against independent oracles.
 */

/** Collision (collide.ts): BVH A against BVH B under a transform. */
export interface CollideRecorder {
  /** A pair of boxes was tested; overlap false means the pair was pruned (its boxes are apart). */
  pairTested(nodeA: number, nodeB: number, overlap: boolean): void;
  /** An overlapping pair of which at least one is inner was split: side 0 = A's node, 1 = B's node. */
  pairSplit(nodeA: number, nodeB: number, side: number): void;
  /** Two overlapping leaves: their triangle pairs are tested next. */
  leafPair(nodeA: number, nodeB: number): void;
  trianglePairTested(primA: number, primB: number, hit: boolean): void;
  done(pairs: number, boxPairTests: number, trianglePairTests: number, earlyOut: boolean): void;
}

export const CULL_INSIDE = 0;
export const CULL_OUTSIDE = 1;
export const CULL_STRADDLING = 2;

/** Frustum culling (cull.ts). */
export interface CullRecorder {
  /**
   * A node's box was classified: CULL_INSIDE (accepted with its whole subtree, children untested), CULL_OUTSIDE
   * (rejected: wholly on the outer side of `plane`), CULL_STRADDLING (its children are tested). `triangles` is the
   * number of triangles under the node (accepted or skipped at once).
   */
  nodeClassified(node: number, parent: number, verdict: number, plane: number, triangles: number): void;
  /** At a straddling leaf each triangle's own box is classified; visible = not outside any plane. */
  triangleTested(node: number, prim: number, visible: boolean, plane: number): void;
  done(visible: number, nodesClassified: number, trianglesTested: number): void;
}

/** Nearest point / range (nearest.ts). `radius` is the current search radius (Infinity before the first hit). */
export interface NearestRecorder {
  /** A box's distance from the query point was compared with the radius; within = not farther than it. */
  boxTested(node: number, parent: number, distance: number, radius: number, within: boolean): void;
  /**
   * A subtree is skipped: its box is farther than the radius, either when tested or when popped after the radius
   * shrank. `triangles` = triangles under it.
   */
  pruned(node: number, distance: number, radius: number, triangles: number): void;
  leafEntered(node: number, first: number, count: number): void;
  triangleTested(node: number, prim: number, distance: number): void;
  /** A closer triangle was found: the radius shrinks to its distance (nearest only; a range query's stays fixed). */
  radiusShrunk(prim: number, radius: number, x: number, y: number, z: number): void;
  done(prim: number, distance: number, boxTests: number, triangleTests: number, found: number): void;
}
