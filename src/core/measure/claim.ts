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
