/**
 * The comparison's two charts, drawn with Observable Plot (this module is imported only when the comparison mode
 * opens, so the page pays for Plot only there): the Pareto chart of build time against trace cost (or SAH cost),
 * frontier drawn, and "total time for N rays" (build + N x per-ray cost, log axes) with the crossovers marked.
 * Hover sets the figure's value (Plot's pointer interaction) and a click picks the hovered configuration.
 */
import * as Plot from '@observablehq/plot';
import { lowerEnvelope, rayBudgets, totalMs, type CostLine } from './analysis';
import {
  AXIS_LABELS,
  fmtRays,
  KNOB_NAMES,
  type BuildAxis,
  type ChartEvents,
  type ParetoPoint,
  type TraceAxis,
} from './points';

export { costLines, paretoPoints } from './points';

const STYLE = { background: 'transparent', color: '#d7dae0', fontSize: '11px', overflow: 'visible' };

/**
 * Hover: Plot's pointer interaction sets the figure's value (the nearest datum) and dispatches 'input'. Click: the
 * pointer's value is updated after the click event (and its tip may lie over the marks), so a click picks the mark
 * element (`selector`) under or nearest the click, within 12 px, by its bound datum: an index into the data (or,
 * for a line, the indices of its series).
 */
function wire<T extends { id: string }>(
  fig: (SVGSVGElement | HTMLElement) & Plot.Plot,
  events: ChartEvents,
  selector: string,
  data: readonly T[],
) {
  fig.addEventListener('input', () => events.onHover(fig.value ? (fig.value as T).id : null));
  const datumOf = (node: Element): T | undefined => {
    const bound = (node as Element & { __data__?: number | number[] }).__data__;
    const index = Array.isArray(bound) ? bound[0] : bound;
    return typeof index === 'number' ? data[index] : undefined;
  };
  fig.addEventListener('click', (ev) => {
    const e = ev as MouseEvent;
    const nodes = [...fig.querySelectorAll(selector)];
    const hit = (e.target as Element).closest?.(selector);
    let picked: Element | undefined = hit && nodes.includes(hit) ? hit : undefined;
    if (!picked) {
      let best = 12;
      for (const node of nodes) {
        const r = node.getBoundingClientRect();
        const d = Math.hypot(e.clientX - (r.x + r.width / 2), e.clientY - (r.y + r.height / 2));
        if (r.width < 40 && d <= best) [best, picked] = [d, node];
      }
    }
    const datum = picked ? datumOf(picked) : undefined;
    if (datum) events.onPick(datum.id);
  });
  for (const node of fig.querySelectorAll(selector)) (node as SVGElement).style.cursor = 'pointer';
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
  return wire(fig, events, 'g[aria-label="dot"] circle', points);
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
      Plot.dot(crossovers, { x: 'rays', y: 'totalMs', r: 4, fill: '#f2c14e' }),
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
  return wire(fig, events, 'g[aria-label="line"] path', data);
}
