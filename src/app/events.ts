/**
 * Step events: the decoded, typed record of what a build or a ray traversal did, step by step.
 * The worker emits them compactly (struct-of-arrays typed arrays, see worker/event-codec.ts) and the page
 * decodes them into these objects. The view, the tree view, the narration and the timeline all read these;
 * none of them reads the core.
 *
 * Changes since the first draft (kinds and field names of the draft are unchanged):
 * - added TraversalEvent 'node-entered' (an INNER node becomes the current node; leaves get 'leaf-entered'),
 *   so nodesVisited = number of node-entered + leaf-entered events, and the current node never has to be guessed;
 * - 'box-tested' gained `parent` (the inner node whose children are tested; -1 for the root test);
 * - 'done' gained `anyHit` (true for a shadow-ray query) and u, v of the hit;
 * - 'build-done' gained `triangles`.
 * Event order of one inner node in a traversal:
 *   node-entered, box-tested (left), box-tested (right), then either
 *   child-order + pushed(second)                      both hit, or
 *   pruned(missed child, 'missed')                    one hit (the hit child is entered next), or
 *   pruned(left), pruned(right), popped...            none hit.
 * A popped node whose entry t is beyond the closest hit so far is followed by pruned('beyond-closest-hit').
 */

/** Why a subtree was skipped. */
export type PruneReason = 'missed' | 'beyond-closest-hit';

export type TraversalEvent =
  /** The ray was tested against a node's box. tEnter/tExit are the slab interval (NaN on a miss). */
  | { kind: 'box-tested'; node: number; parent: number; hit: boolean; tEnter: number; tExit: number }
  /** Both children were hit; `first` is visited first (nearer entry), `second` is pushed. */
  | { kind: 'child-order'; node: number; first: number; second: number }
  | { kind: 'pushed'; node: number; stackDepth: number }
  | { kind: 'popped'; node: number; stackDepth: number }
  /** A subtree was skipped without visiting it, with the number of triangles it holds. */
  | { kind: 'pruned'; node: number; reason: PruneReason; trianglesSkipped: number }
  /** An inner node becomes the current node (it is visited). */
  | { kind: 'node-entered'; node: number; stackDepth: number }
  | { kind: 'leaf-entered'; node: number; first: number; count: number }
  /** One ray/triangle test. `prim` is the input-order triangle index; t is NaN on a miss. */
  | { kind: 'triangle-tested'; node: number; prim: number; hit: boolean; t: number }
  | { kind: 'closest-hit-improved'; prim: number; t: number; u: number; v: number }
  /** The traversal finished; totals equal the fast path's counters for the same ray. */
  | {
      kind: 'done';
      hit: boolean;
      prim: number;
      t: number;
      u: number;
      v: number;
      anyHit: boolean;
      boxTests: number;
      triangleTests: number;
      nodesVisited: number;
    };

export type SplitKindName = 'sah' | 'median' | 'morton' | 'fallback-median';

export type BuildEvent =
  | {
      kind: 'node-created';
      node: number;
      parent: number;
      depth: number;
      bounds: [number, number, number, number, number, number];
      first: number;
      count: number;
    }
  /** SAH candidates at a node on one axis: positions along the axis and their costs. */
  | { kind: 'split-candidates'; node: number; axis: number; positions: Float64Array; costs: Float64Array }
  | {
      kind: 'split-chosen';
      node: number;
      axis: number;
      position: number;
      cost: number;
      leafCost: number;
      split: SplitKindName;
    }
  | { kind: 'leaf-made'; node: number; first: number; count: number; depth: number }
  | { kind: 'build-done'; nodes: number; leaves: number; maxDepth: number; sahCost: number; triangles: number };

export type StepEvent = TraversalEvent | BuildEvent;
export type StepEventKind = StepEvent['kind'];
