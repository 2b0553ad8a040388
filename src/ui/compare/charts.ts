/**
 * The comparison's two charts, drawn with Observable Plot (this module is imported only when the comparison mode
 * opens, so the page pays for Plot only there): the Pareto chart of build time against trace cost (or SAH cost),
 * frontier drawn, and "total time for N rays" (build + N x per-ray cost, log axes) with the crossovers marked.
 * Hover sets the figure's value (Plot's pointer interaction) and a click picks the hovered configuration.
 */
import * as Plot from '@observablehq/plot';
import type { MeasureRow } from '../../core/measure/types';
import { lowerEnvelope, paretoFrontier, rayBudgets, totalMs, type CostLine } from './analysis';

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

const KNOB_NAMES: Record<string, string> = {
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

const STYLE = { background: 'transparent', color: '#d7dae0', fontSize: '11px', overflow: 'visible' };

function wire(
  fig: (SVGSVGElement | HTMLElement) & Plot.Plot,
  events: ChartEvents,
  idOf: (v: unknown) => string | null,
) {
  fig.addEventListener('input', () => events.onHover(idOf(fig.value)));
  fig.addEventListener('click', () => {
    const id = idOf(fig.value);
    if (id) events.onPick(id);
  });
  fig.setAttribute('aria-hidden', 'true');
  return fig;
}

export function paretoChart(
  points: ParetoPoint[],
  xKey: BuildAxis,
  yKey: TraceAxis,
  width: number,
  events: ChartEvents,
): Element {
  const frontier = points.filter((p) => p.frontier).sort((a, b) => a.x - b.x);
  const fig = Plot.plot({
    width,
    height: 260,
    marginLeft: 48,
    style: STYLE,
    x: { type: 'log', label: AXIS_LABELS[xKey] + ' →', grid: true },
    y: { label: '↑ ' + AXIS_LABELS[yKey], grid: true, zero: false },
    color: { legend: true, domain: Object.values(KNOB_NAMES) },
    marks: [
      Plot.line(frontier, { x: 'x', y: 'y', stroke: '#f2c14e', strokeWidth: 2, curve: 'step-after' }),
      Plot.dot(points, {
        x: 'x',
        y: 'y',
        fill: 'knob',
        r: 5,
        stroke: (p: ParetoPoint) => (p.frontier ? '#f2c14e' : '#0f1115'),
        strokeWidth: 1.5,
        ariaLabel: 'configurations',
      }),
      Plot.tip(
        points,
        Plot.pointer({
          x: 'x',
          y: 'y',
          title: (p: ParetoPoint) =>
            `${p.label}\n${AXIS_LABELS[xKey]}: ${p.x.toPrecision(3)}\n${AXIS_LABELS[yKey]}: ${p.y.toPrecision(3)}${p.frontier ? '\non the frontier' : ''}`,
        }),
      ),
    ],
  });
  return wire(fig, events, (v) => (v ? (v as ParetoPoint).id : null));
}

export interface TotalPoint {
  id: string;
  label: string;
  rays: number;
  ms: number;
}

export function totalTimeChart(lines: CostLine[], width: number, events: ChartEvents): Element {
  const budgets = rayBudgets(1, 1e8, 8);
  const data: TotalPoint[] = [];
  for (const l of lines) for (const n of budgets) data.push({ id: l.id, label: l.label, rays: n, ms: totalMs(l, n) });
  const { crossovers } = lowerEnvelope(lines);
  const fig = Plot.plot({
    width,
    height: 260,
    marginLeft: 56,
    style: STYLE,
    x: { type: 'log', label: 'rays traced (N) →', grid: true, domain: [1, 1e8] },
    y: { type: 'log', label: '↑ total ms = build + N × per-ray', grid: true },
    color: { legend: true },
    marks: [
      Plot.line(data, { x: 'rays', y: 'ms', z: 'id', stroke: 'label', strokeWidth: 1.5 }),
      Plot.dot(crossovers, { x: 'rays', y: 'totalMs', r: 4, fill: '#f2c14e', ariaLabel: 'crossovers' }),
      Plot.text(crossovers, {
        x: 'rays',
        y: 'totalMs',
        text: (c: (typeof crossovers)[number]) => `${fmtRays(c.rays)}`,
        dy: -10,
        fill: '#f2c14e',
      }),
      Plot.tip(
        data,
        Plot.pointer({
          x: 'rays',
          y: 'ms',
          title: (d: TotalPoint) => `${d.label}\n${fmtRays(d.rays)} rays: ${d.ms.toPrecision(3)} ms`,
        }),
      ),
    ],
  });
  return wire(fig, events, (v) => (v ? (v as TotalPoint).id : null));
}

export function fmtRays(n: number): string {
  if (n >= 1e6) return `${(n / 1e6).toPrecision(3)}M`;
  if (n >= 1e3) return `${(n / 1e3).toPrecision(3)}k`;
  return n.toPrecision(3);
}
