/**
 * Plain-language sentences for step events: what the traversal or the build just did and why, for the narration
 * line under the view and the scrubber's aria-valuetext. Pure functions of the event (no DOM).
 */
import type { BuildEvent, TraversalEvent } from '../app/events';
import type { Strategy } from '../core/types';

/** The strategies' names for people (the build picker, the narration, the status line). */
export const STRATEGY_NAMES: Readonly<Record<Strategy, string>> = {
  'sah-binned': 'SAH, binned',
  'sah-sweep': 'SAH, full sweep',
  median: 'Median split',
  lbvh: 'LBVH (Morton codes)',
};

/** What the SAH cost numbers mean, in one sentence (the build chart, the narration). */
export const SAH_COST_MEANING =
  'SAH cost: the expected box and triangle tests for a ray that enters the node, each side’s triangles weighted by its share of the node’s surface area';

const fmt = new Intl.NumberFormat('en-US');
const AXES = ['x', 'y', 'z'];

export function formatT(t: number): string {
  if (!Number.isFinite(t)) return '∞';
  const a = Math.abs(t);
  return a !== 0 && (a < 1e-3 || a >= 1e4) ? t.toExponential(2) : t.toFixed(3);
}

/** "pruned: 12,345 triangles skipped (missed)" — the label shown on a pruned subtree. */
export function prunedLabel(trianglesSkipped: number, reason: 'missed' | 'beyond-closest-hit'): string {
  const what = trianglesSkipped === 1 ? 'triangle' : 'triangles';
  return `pruned: ${fmt.format(trianglesSkipped)} ${what} skipped (${reason === 'missed' ? 'missed' : 'beyond closest hit'})`;
}

export function describeTraversalEvent(e: TraversalEvent): string {
  switch (e.kind) {
    case 'box-tested':
      return e.hit
        ? `Test box of node ${e.node}: hit — the ray is inside it from t = ${formatT(e.tEnter)} to ${formatT(e.tExit)}.`
        : `Test box of node ${e.node}: miss — the ray passes beside it, so nothing inside can be hit.`;
    case 'child-order':
      return `Both children hit: visit the nearer one, node ${e.first}, first; node ${e.second} waits on the stack.`;
    case 'pushed':
      return `Push node ${e.node} on the stack (depth ${e.stackDepth}).`;
    case 'popped':
      return `Pop node ${e.node} from the stack (depth now ${e.stackDepth}).`;
    case 'pruned':
      return e.reason === 'missed'
        ? `Skip node ${e.node}: its box was missed, so its ${fmt.format(e.trianglesSkipped)} triangles are never tested.`
        : `Skip node ${e.node}: its box starts beyond the closest hit found so far, so its ${fmt.format(
            e.trianglesSkipped,
          )} triangles cannot be nearer.`;
    case 'node-entered':
      return `Visit inner node ${e.node}: test the boxes of its two children.`;
    case 'leaf-entered':
      return `Visit leaf ${e.node}: test its ${e.count} triangle${e.count === 1 ? '' : 's'} one by one.`;
    case 'triangle-tested':
      return e.hit
        ? `Test triangle ${e.prim}: hit at t = ${formatT(e.t)} along the ray.`
        : `Test triangle ${e.prim}: miss.`;
    case 'closest-hit-improved':
      return `New closest hit: triangle ${e.prim} at t = ${formatT(e.t)}; boxes beyond it can now be skipped.`;
    case 'done':
      return e.hit
        ? `Done: closest hit is triangle ${e.prim} at t = ${formatT(e.t)}, after ${fmt.format(e.boxTests)} box tests and ${fmt.format(e.triangleTests)} triangle tests.`
        : `Done: the ray hits nothing, after ${fmt.format(e.boxTests)} box tests and ${fmt.format(e.triangleTests)} triangle tests.`;
  }
}

export function describeBuildEvent(e: BuildEvent): string {
  switch (e.kind) {
    case 'node-created':
      return `Create node ${e.node} at depth ${e.depth} around ${fmt.format(e.count)} triangle${e.count === 1 ? '' : 's'}.`;
    case 'split-candidates':
      return `Evaluate ${e.positions.length} candidate planes along ${AXES[e.axis] ?? '?'} with the surface area heuristic (SAH): for each, the expected tests of a ray entering the node.`;
    case 'split-chosen':
      return e.split === 'median' || e.split === 'fallback-median'
        ? `Split node ${e.node} at the ${e.split === 'fallback-median' ? 'fallback ' : ''}median along ${AXES[e.axis]} (${formatT(e.position)}).`
        : `Split node ${e.node} along ${AXES[e.axis]} at ${formatT(e.position)}: SAH cost ${e.cost.toFixed(2)} expected tests per ray, against ${e.leafCost.toFixed(2)} as a leaf.`;
    case 'leaf-made':
      return `Node ${e.node} becomes a leaf with ${e.count} triangle${e.count === 1 ? '' : 's'}.`;
    case 'build-done':
      return `Build done: ${fmt.format(e.nodes)} nodes, ${fmt.format(e.leaves)} leaves, depth ${e.maxDepth}, SAH cost ${e.sahCost.toFixed(2)} (expected tests per ray that hits the root).`;
  }
}
