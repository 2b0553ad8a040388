/**
 * The hooks an instrumented traversal calls as it works (the build side is BuildRecorder in ../types.ts, called by
 * the builders themselves). Pure interface: the worker implements it with a struct-of-arrays event writer
 * (src/worker/event-codec.ts); tests implement it with plain arrays. See src/app/events.ts for the meaning and order.
 */

export const PRUNE_MISSED = 0;
export const PRUNE_BEYOND_CLOSEST_HIT = 1;

export interface TraversalRecorder {
  /** parent = the inner node whose child boxes are tested (-1 for the root); tEnter/tExit NaN on a miss. */
  boxTested(node: number, parent: number, hit: boolean, tEnter: number, tExit: number): void;
  childOrder(node: number, first: number, second: number): void;
  pushed(node: number, stackDepth: number): void;
  popped(node: number, stackDepth: number): void;
  /** reason: PRUNE_MISSED or PRUNE_BEYOND_CLOSEST_HIT. */
  pruned(node: number, reason: number, trianglesSkipped: number): void;
  nodeEntered(node: number, stackDepth: number): void;
  leafEntered(node: number, first: number, count: number): void;
  /** prim = input-order triangle index; t NaN on a miss. */
  triangleTested(node: number, prim: number, hit: boolean, t: number): void;
  closestHitImproved(prim: number, t: number, u: number, v: number): void;
  done(
    hit: boolean,
    prim: number,
    t: number,
    u: number,
    v: number,
    anyHit: boolean,
    boxTests: number,
    triangleTests: number,
    nodesVisited: number,
  ): void;
}
