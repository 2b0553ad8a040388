/**
 * What the panel's tree stats say, row by row, from the TreeStats of the tree on screen: every figure is one the
 * worker measured on that tree (the bytes are its buffers' byteLength), never a constant of the format.
 *
 * The article claims "about 2n − 1 nodes" for n primitives. That is exact for one triangle per leaf (a binary tree
 * with n leaves has n − 1 inner nodes); with up to L triangles per leaf there are fewer leaves than triangles, and
 * the tree has 2 · leaves − 1 nodes. The rows show the claim against the tree, with that one-line why. A TLAS's n
 * counts instances, not triangles (TreeStats.primitives), and its labels say so.
 */
import type { TreeStats } from '../worker/protocol';
import { fmtInt } from './dom';
import { STRATEGY_NAMES } from './narrate';

export type StatKey =
  | 'triangles'
  | 'nodes'
  | 'twoNMinusOne'
  | 'leaves'
  | 'maxDepth'
  | 'sahCost'
  | 'bytes'
  | 'bytesNodes'
  | 'bytesIndex'
  | 'bytesLeafTriangles'
  | 'bytesTraversal'
  | 'buildMs'
  | 'strategy'
  | 'rays'
  | 'engineNotice';

export const STAT_LABELS: [StatKey, string][] = [
  ['triangles', 'Triangles (n)'],
  ['nodes', 'Nodes'],
  ['twoNMinusOne', '2n − 1'],
  ['leaves', 'Leaves'],
  ['maxDepth', 'Depth'],
  ['sahCost', 'SAH cost'],
  ['bytes', 'Tree bytes'],
  ['bytesNodes', '· nodes'],
  ['bytesIndex', '· triangle index'],
  ['bytesLeafTriangles', '· leaf triangle copy'],
  ['bytesTraversal', '· traversal entries'],
  ['buildMs', 'Build time'],
  ['strategy', 'Strategy'],
  ['rays', 'Rays answered by'],
  ['engineNotice', 'Engine note'],
];

const CORE_NAME = { ts: 'TypeScript', wasm: 'WASM' } as const;

/** What a tree's n counts: a TLAS's leaves hold instances, every other tree's triangles. */
function primitiveWord(s: TreeStats): { one: string; many: string } {
  return s.primitives === 'instances' ? { one: 'instance', many: 'instances' } : { one: 'triangle', many: 'triangles' };
}

/** Each row's label for this tree (the counted primitive named: triangles, or a TLAS's instances). */
export function statLabels(s: TreeStats): Record<StatKey, string> {
  const out = Object.fromEntries(STAT_LABELS) as Record<StatKey, string>;
  const w = primitiveWord(s);
  out.triangles = `${w.many[0].toUpperCase()}${w.many.slice(1)} (n)`;
  out.bytesIndex = `· ${w.one} index`;
  return out;
}

/** The text of every row ('' hides the row: an engine note only when there is one). */
export function statTexts(s: TreeStats): Record<StatKey, string> {
  const n = s.triangles;
  const two = 2 * n - 1;
  const b = s.bytesByPart;
  const w = primitiveWord(s);
  const perTriangle = (bytes: number, count: number) =>
    count > 0 ? ` (${(bytes / count).toFixed(1)} B / ${w.one})` : '';
  const tlas = s.primitives === 'instances';
  const leafNote =
    s.leaves === n
      ? `one ${w.one} per leaf: nodes = 2n − 1 exactly`
      : `leaves of up to ${s.maxLeafSize} ${w.many} (${(n / Math.max(1, s.leaves)).toFixed(2)} on average) make fewer leaves than ${w.many}, so nodes = 2 · leaves − 1 = ${fmtInt(2 * s.leaves - 1)}; exact at leaf size 1`;
  return {
    triangles: fmtInt(n),
    nodes: fmtInt(s.nodes),
    twoNMinusOne:
      n > 0
        ? `${fmtInt(two)}: nodes ${s.nodes === two ? '=' : `are ${((100 * s.nodes) / two).toFixed(1)}% of`} 2n − 1 (${leafNote})`
        : '–',
    leaves: fmtInt(s.leaves),
    maxDepth: String(s.maxDepth),
    sahCost: s.sahCost.toFixed(2),
    bytes: `${fmtInt(s.bytes)}${perTriangle(s.bytes, n)}`,
    bytesNodes: `${fmtInt(b.nodes)}${s.nodes > 0 ? ` (${(b.nodes / s.nodes).toFixed(1)} B / node)` : ''}`,
    bytesIndex: `${fmtInt(b.index)}${perTriangle(b.index, n)}`,
    // A TLAS has no triangle copy or traversal entries of its own (its instances' BLASes do): no rows for them.
    bytesLeafTriangles: tlas ? '' : `${fmtInt(b.leafTriangles)}${perTriangle(b.leafTriangles, n)}`,
    bytesTraversal: tlas
      ? ''
      : b.traversal > 0
        ? `${fmtInt(b.traversal)} (${CORE_NAME[s.rays]})`
        : 'not laid out yet (made by the first query)',
    buildMs: `${s.buildMs.toFixed(1)} ms (${s.engine})`,
    // The name the build picker, the narration and the status line use, never the id.
    strategy: STRATEGY_NAMES[s.strategy] ?? s.strategy,
    rays: s.rays,
    engineNotice: s.engineNotice ?? '',
  };
}
