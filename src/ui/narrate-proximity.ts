/**
 * Plain-language sentences for the proximity queries' step events (src/app/proximity-events.ts), for the narration
 * under the view and the scrubber's aria-valuetext, as narrate.ts is for a ray and a build. Pure (no DOM).
 */
import type { ProximityEvent } from '../app/proximity-events';
import { formatT } from './narrate';

const fmt = new Intl.NumberFormat('en-US');
const PLANES = ['left', 'right', 'bottom', 'top', 'near', 'far'];
const tris = (n: number) => `${fmt.format(n)} triangle${n === 1 ? '' : 's'}`;

/** The frustum plane's name (planes come from a camera in the order left, right, bottom, top, near, far). */
export function planeName(plane: number): string {
  return PLANES[plane] ?? `plane ${plane}`;
}

export function describeProximityEvent(e: ProximityEvent): string {
  switch (e.kind) {
    case 'pair-tested':
      return e.overlap
        ? `Boxes of A's node ${e.nodeA} and B's node ${e.nodeB} overlap: their children may touch, so the pair is kept.`
        : `Boxes of A's node ${e.nodeA} and B's node ${e.nodeB} are apart: nothing under them can touch, so the pair is pruned.`;
    case 'pair-split':
      return e.side === 'A'
        ? `Split the pair on A's side (its box is the larger): A's two children are tested against B's node ${e.nodeB}.`
        : `Split the pair on B's side (its box is the larger): B's two children are tested against A's node ${e.nodeA}.`;
    case 'leaf-pair':
      return `Two overlapping leaves (A's node ${e.nodeA}, B's node ${e.nodeB}): test their triangles pair by pair.`;
    case 'triangle-pair-tested':
      return e.hit
        ? `Triangle ${e.primA} of A and triangle ${e.primB} of B intersect: a contact.`
        : `Triangle ${e.primA} of A and triangle ${e.primB} of B do not touch.`;
    case 'collide-done':
      return `Done: ${fmt.format(e.pairs)} intersecting triangle pair${e.pairs === 1 ? '' : 's'} after ${fmt.format(e.boxPairTests)} box-pair tests and ${fmt.format(e.trianglePairTests)} triangle-pair tests${e.earlyOut ? ' (stopped at the first)' : ''}.`;
    case 'node-classified':
      if (e.verdict === 'inside')
        return `Node ${e.node}'s box is wholly inside the frustum: accept its ${tris(e.triangles)} without testing its children.`;
      if (e.verdict === 'outside')
        return `Node ${e.node}'s box is wholly outside the ${planeName(e.plane)} plane: reject its ${tris(e.triangles)} in one test.`;
      return `Node ${e.node}'s box straddles the frustum's boundary: test its children.`;
    case 'cull-triangle-tested':
      return e.visible
        ? `Triangle ${e.prim}'s own box meets the frustum: it is drawn.`
        : `Triangle ${e.prim}'s own box is outside the ${planeName(e.plane)} plane: it is not drawn.`;
    case 'cull-done':
      return `Done: ${tris(e.visible)} to draw, after ${fmt.format(e.nodesClassified)} box tests and ${fmt.format(e.trianglesTested)} triangle-box tests.`;
    case 'near-box-tested':
      return e.within
        ? `Node ${e.node}'s box is ${formatT(e.distance)} away, within the search radius ${formatT(e.radius)}: it may hold a closer point.`
        : `Node ${e.node}'s box is ${formatT(e.distance)} away, farther than the search radius ${formatT(e.radius)}.`;
    case 'near-pruned':
      return `Prune node ${e.node}: its box is ${formatT(e.distance)} away, beyond the radius ${formatT(e.radius)}, so its ${tris(e.trianglesSkipped)} are skipped.`;
    case 'near-leaf-entered':
      return e.count === 1
        ? `Leaf ${e.node}: measure the distance to its one triangle.`
        : `Leaf ${e.node}: measure the distance to each of its ${tris(e.count)}.`;
    case 'near-triangle-tested':
      return `Triangle ${e.prim} is ${formatT(e.distance)} from the probe.`;
    case 'radius-shrunk':
      return `Closer: triangle ${e.prim} at ${formatT(e.radius)}. The search sphere shrinks to that radius.`;
    case 'near-done':
      return e.found > 0
        ? `Done: the closest point is on triangle ${e.prim}, ${formatT(e.distance)} from the probe, after ${fmt.format(e.boxTests)} box tests and ${fmt.format(e.triangleTests)} triangle tests.`
        : `Done: no triangle within the search radius.`;
  }
}
