/**
 * Step events of the proximity queries (collision, frustum culling, nearest point), decoded: what the player, the
 * tree view and the narration read, as they read TraversalEvent for a ray. Node ids are node indices of the tree
 * named (A or B for collision); prims are input-order triangle indices. The worker encodes them compactly
 * (src/worker/proximity-events.ts) from the core's recorders (src/core/record/query-recorders.ts).
 */

export type CullVerdict = 'inside' | 'outside' | 'straddling';

export type ProximityEvent =
  /** Collision: a pair of boxes was tested; overlap false = the pair was pruned (boxes apart). */
  | { kind: 'pair-tested'; nodeA: number; nodeB: number; overlap: boolean }
  /** Collision: an overlapping pair was split; side 'A' or 'B' is the node whose children are tested next. */
  | { kind: 'pair-split'; nodeA: number; nodeB: number; side: 'A' | 'B' }
  | { kind: 'leaf-pair'; nodeA: number; nodeB: number }
  | { kind: 'triangle-pair-tested'; primA: number; primB: number; hit: boolean }
  | { kind: 'collide-done'; pairs: number; boxPairTests: number; trianglePairTests: number; earlyOut: boolean }
  /** Culling: a node's box classified; inside = accepted with its subtree, outside = rejected by `plane`. */
  | { kind: 'node-classified'; node: number; parent: number; verdict: CullVerdict; plane: number; triangles: number }
  | { kind: 'cull-triangle-tested'; node: number; prim: number; visible: boolean; plane: number }
  | { kind: 'cull-done'; visible: number; nodesClassified: number; trianglesTested: number }
  /** Nearest: a box's distance compared with the search radius. */
  | { kind: 'near-box-tested'; node: number; parent: number; distance: number; radius: number; within: boolean }
  /** Nearest: a subtree skipped because its box is farther than the radius. */
  | { kind: 'near-pruned'; node: number; distance: number; radius: number; trianglesSkipped: number }
  | { kind: 'near-leaf-entered'; node: number; first: number; count: number }
  | { kind: 'near-triangle-tested'; node: number; prim: number; distance: number }
  /** Nearest: a closer triangle; the radius shrinks to `radius`, the closest point so far is (x, y, z). */
  | { kind: 'radius-shrunk'; prim: number; radius: number; x: number; y: number; z: number }
  | { kind: 'near-done'; prim: number; distance: number; boxTests: number; triangleTests: number; found: number };
