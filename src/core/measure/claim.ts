/** The article's claim "SAH trees trace 1.5-2x faster than median ones", checked against measured rows. */
import type { MeasureRow } from './types';

/** Both results of the article's claim "SAH trees trace 1.5-2x faster than median ones", as measured here. */
export function sahOverMedian(
  rows: MeasureRow[],
): { sah: MeasureRow; median: MeasureRow; incoherent: number; camera: number; boxTests: number } | null {
  const median = rows.find((r) => r.kind === 'build' && r.strategy === 'median' && r.knobs.includes('strategy'));
  const sah =
    rows.find((r) => r.kind === 'build' && r.strategy === 'sah-sweep' && r.knobs.includes('strategy')) ??
    rows.find((r) => r.kind === 'build' && r.strategy === 'sah-binned' && r.knobs.includes('strategy'));
  if (!median || !sah) return null;
  return {
    sah,
    median,
    incoherent: sah.mraysIncoherent / median.mraysIncoherent,
    camera: sah.mraysCamera / median.mraysCamera,
    boxTests: median.boxTestsPerRay / sah.boxTestsPerRay,
  };
}

/**
 * Leaf-size rows that built one and the same tree (equal nodes, bytes and SAH cost): the limit above the largest
 * leaf the builder made is never reached, because an SAH builder makes a leaf only where that is cheaper than its
 * best split, whatever the limit allows. Returns each group of two or more, smallest limit first, with the largest
 * leaf measured in it.
 */
export function sameLeafTrees(
  rows: MeasureRow[],
): { leafSizes: number[]; rows: MeasureRow[]; largestLeaf: number | null }[] {
  const leafRows = rows
    .filter((r) => r.kind === 'build' && r.knobs.includes('leaf'))
    .sort((a, b) => a.leafSize - b.leafSize);
  const groups = new Map<string, MeasureRow[]>();
  for (const r of leafRows) {
    const key = `${r.strategy}/${r.bins}/${r.engine}/${r.nodes}/${r.bytes}/${r.sahCost}`;
    const g = groups.get(key);
    if (g) g.push(r);
    else groups.set(key, [r]);
  }
  return [...groups.values()]
    .filter((g) => g.length > 1)
    .map((g) => ({ leafSizes: g.map((r) => r.leafSize), rows: g, largestLeaf: g[g.length - 1].largestLeaf }));
}
