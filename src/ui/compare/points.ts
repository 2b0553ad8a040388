/**
 * The data of the comparison's charts, apart from the drawing (so the tables and the page load no chart code): the
 * Pareto points with their frontier flag, the total-time lines, axis labels and the ray-count format.
 */
import type { MeasureRow } from '../../core/measure/types';
import { paretoFrontier, type CostLine } from './analysis';

export type BuildAxis = 'buildMsCold' | 'buildMsWarm';
export type TraceAxis = 'usPerRay' | 'sahCost';

export interface ChartEvents {
  /** The configuration under the pointer, or null. */
  onHover(id: string | null): void;
  onPick(id: string): void;
}

export interface ParetoPoint {
  id: string;
  label: string;
  knob: string;
  x: number;
  y: number;
  frontier: boolean;
}

export const KNOB_NAMES: Record<string, string> = {
  strategy: 'strategy',
  leaf: 'leaf size',
  triangle: 'triangle test',
  engine: 'engine',
};

export const AXIS_LABELS: Record<BuildAxis | TraceAxis, string> = {
  buildMsCold: 'build ms, cold (first build in a fresh engine)',
  buildMsWarm: 'build ms, warm (median of repeats)',
  usPerRay: 'trace µs per incoherent ray',
  sahCost: 'SAH cost',
};

/**
 * The Pareto chart's points: the configurations that build a tree of the mesh on screen (refit and rebuild after
 * the deformation trace another mesh, so they stay in the table only).
 */
export function paretoPoints(rows: readonly MeasureRow[], xKey: BuildAxis, yKey: TraceAxis): ParetoPoint[] {
  const pts = rows
    .filter((r) => r.kind === 'build')
    .map((r) => ({
      id: r.id,
      label: r.label,
      knob: KNOB_NAMES[r.knobs[0]] ?? r.knobs[0],
      x: r[xKey],
      y: r[yKey],
      frontier: false,
    }));
  const front = new Set(paretoFrontier(pts).map((p) => p.id));
  for (const p of pts) p.frontier = front.has(p.id);
  return pts;
}

/** The lines of the total-time chart: the strategy knob's configurations. */
export function costLines(rows: readonly MeasureRow[], xKey: BuildAxis): CostLine[] {
  return rows
    .filter((r) => r.kind === 'build' && r.knobs.includes('strategy'))
    .map((r) => ({ id: r.id, label: r.label, buildMs: r[xKey], msPerRay: r.usPerRay / 1000 }));
}

export function fmtRays(n: number): string {
  if (n >= 1e6) return `${(n / 1e6).toPrecision(3)}M`;
  if (n >= 1e3) return `${(n / 1e3).toPrecision(3)}k`;
  return n.toPrecision(3);
}
