/**
 * The build controls and the split chart: pick a strategy, record the build, and see for the node being split
 * either the SAH cost of every candidate plane along each axis evaluated (the chosen minimum marked), or, for a
 * median split, where the median falls along the axis. Axes differ by line style as well as colour.
 */
import type { BuildStepState, BuildTimeline } from '../app/build-timeline';
import type { Strategy } from '../core/types';
import { el } from './dom';
import { formatT, SAH_COST_MEANING, STRATEGY_NAMES } from './narrate';

export interface BuildPanelCallbacks {
  onRecord(strategy: Strategy): void;
}

const SVG = 'http://www.w3.org/2000/svg';
const AXES = ['x', 'y', 'z'];
const AXIS_STYLE = [
  { color: '#e69f00', dash: '' },
  { color: '#56b4e9', dash: '5 3' },
  { color: '#009e73', dash: '1.5 2.5' },
];
const W = 280;
const H = 130;
const PAD = { l: 40, r: 8, t: 10, b: 22 };

/** Cost axis labels: 3 significant digits, so the chart's narrow margin always fits them. */
function costLabel(v: number): string {
  return Math.abs(v) >= 1000 ? `${(v / 1000).toPrecision(3)}k` : v.toPrecision(3);
}

const STRATEGIES = Object.entries(STRATEGY_NAMES) as [Strategy, string][];

function svg<K extends keyof SVGElementTagNameMap>(tag: K, attrs: Record<string, string | number>) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  return e;
}

export class BuildPanel {
  readonly root: HTMLElement;
  readonly strategy: HTMLSelectElement;
  readonly recordButton: HTMLButtonElement;
  private readonly chart: SVGSVGElement;
  /** The chart's words (axis ends, costs, axis names): HTML over the SVG, on an opaque ground, so their contrast
   * is the page's own (text inside an SVG has no background a checker can determine). */
  private readonly chartLabels: HTMLElement;
  private readonly caption: HTMLElement;
  private readonly counts: HTMLElement;

  constructor(callbacks: BuildPanelCallbacks) {
    this.root = el('section', { class: 'build-panel', 'aria-label': 'Build' });
    this.strategy = el('select', { id: 'build-strategy', 'data-testid': 'build-strategy' });
    for (const [v, label] of STRATEGIES) this.strategy.append(el('option', { value: v }, label));
    const label = el('label', { for: 'build-strategy', class: 'inline' }, 'Strategy ');
    this.recordButton = el(
      'button',
      { type: 'button', class: 'primary', 'data-testid': 'build-record' },
      'Watch the build',
    );
    this.recordButton.addEventListener('click', () => callbacks.onRecord(this.strategy.value as Strategy));
    this.chart = svg('svg', {
      viewBox: `0 0 ${W} ${H}`,
      role: 'img',
      class: 'split-chart',
      'data-testid': 'build-chart',
    });
    this.chartLabels = el('div', { class: 'chart-labels', 'aria-hidden': 'true' });
    const chartWrap = el('div', { class: 'split-chart-wrap' });
    chartWrap.append(this.chart, this.chartLabels);
    this.caption = el('p', { class: 'chart-caption', 'data-testid': 'build-chart-caption' });
    this.counts = el('p', { class: 'build-counts', 'data-testid': 'build-counts' });
    const row = el('div', { class: 'button-row' });
    row.append(label, this.strategy);
    this.root.append(
      row,
      this.recordButton,
      el('h2', {}, 'Split of the current node'),
      chartWrap,
      this.caption,
      this.counts,
    );
    this.clear();
  }

  clear(): void {
    this.chart.replaceChildren();
    this.chartLabels.replaceChildren();
    this.chart.setAttribute('aria-label', 'No split yet');
    this.caption.textContent = 'Press “Watch the build” to record how the tree is built, node by node.';
    this.counts.textContent = '';
  }

  show(s: BuildStepState, tl: BuildTimeline): void {
    const count = (n: number, one: string, many: string) => `${n.toLocaleString('en-US')} ${n === 1 ? one : many}`;
    this.counts.textContent = `${count(s.nodesCreated, 'node', 'nodes')}, ${count(s.leaves, 'leaf', 'leaves')} so far`;
    this.chart.replaceChildren();
    this.chartLabels.replaceChildren();
    const nodes = tl.nodesUpTo(s.step);
    const split = tl.lastSplitOf(s);
    const cands = tl.candidatesOf(s);
    // A node not yet evaluated has nothing to plot: keep showing the last split made (usually its parent's).
    const node =
      cands.length === 0 && split && (s.currentNode < 0 || split.node !== s.currentNode) ? split.node : s.currentNode;
    const order = node >= 0 ? nodes.orderOf(node) : -1;
    if (order < 0) {
      this.caption.textContent = s.done >= 0 ? 'The build is done.' : 'No node yet.';
      this.chart.setAttribute('aria-label', this.caption.textContent);
      return;
    }
    const b = nodes.bounds(order);
    const lo = (axis: number) => b[axis];
    const hi = (axis: number) => b[3 + axis];
    const xOf = (axis: number, p: number) => {
      const span = hi(axis) - lo(axis);
      const f = span > 0 ? (p - lo(axis)) / span : 0.5;
      return PAD.l + Math.min(1, Math.max(0, f)) * (W - PAD.l - PAD.r);
    };
    const splitHere = split && split.node === node ? split : null;
    // Frame and x axis (the node's extent along the axis, 0 to 1).
    this.chart.append(
      svg('line', { x1: PAD.l, y1: H - PAD.b, x2: W - PAD.r, y2: H - PAD.b, class: 'axis' }),
      svg('line', { x1: PAD.l, y1: PAD.t, x2: PAD.l, y2: H - PAD.b, class: 'axis' }),
    );
    // (x, y) is the text's anchor point and baseline in chart units, as an SVG <text> would take them.
    const text = (x: number, y: number, t: string, anchor = 'middle', color = '') => {
      const e = el('span', { class: `chart-text anchor-${anchor}` }, t);
      e.style.left = `${((100 * x) / W).toFixed(2)}%`;
      e.style.top = `${((100 * y) / H).toFixed(2)}%`;
      if (color) e.style.color = color;
      this.chartLabels.append(e);
    };
    text(PAD.l, H - 6, 'min', 'start');
    text(W - PAD.r, H - 6, 'max', 'end');
    if (cands.length > 0) {
      let cMin = Infinity;
      let cMax = -Infinity;
      for (const c of cands) {
        for (const v of c.costs) {
          if (Number.isFinite(v)) {
            cMin = Math.min(cMin, v);
            cMax = Math.max(cMax, v);
          }
        }
      }
      if (!(cMax > cMin)) cMax = cMin + 1;
      const yOf = (v: number) => PAD.t + (1 - (v - cMin) / (cMax - cMin)) * (H - PAD.t - PAD.b);
      text(PAD.l - 4, PAD.t + 8, costLabel(cMax), 'end');
      text(PAD.l - 4, H - PAD.b, costLabel(cMin), 'end');
      for (const c of cands) {
        const st = AXIS_STYLE[c.axis] ?? AXIS_STYLE[0];
        const pts: string[] = [];
        for (let i = 0; i < c.positions.length; i++) {
          if (Number.isFinite(c.costs[i]))
            pts.push(`${xOf(c.axis, c.positions[i]).toFixed(1)},${yOf(c.costs[i]).toFixed(1)}`);
        }
        this.chart.append(
          svg('polyline', {
            points: pts.join(' '),
            fill: 'none',
            stroke: st.color,
            'stroke-width': 1.6,
            'stroke-dasharray': st.dash,
          }),
        );
        text(W - PAD.r - 2, PAD.t + 10 + 11 * c.axis, AXES[c.axis], 'end', st.color);
      }
      if (splitHere && Number.isFinite(splitHere.cost)) {
        const x = xOf(splitHere.axis, splitHere.position);
        const y = yOf(splitHere.cost);
        this.chart.append(
          svg('path', {
            d: `M${x - 5},${y - 10} L${x + 5},${y - 10} L${x},${y - 2} Z`,
            class: 'chosen-mark',
            'data-testid': 'build-chosen',
          }),
        );
      }
      const best = splitHere
        ? `chosen: ${AXES[splitHere.axis]} = ${formatT(splitHere.position)}, cost ${splitHere.cost.toFixed(2)} (as a leaf: ${splitHere.leafCost.toFixed(2)}).`
        : 'choosing the cheapest…';
      const axes = cands.map((c) => AXES[c.axis]).join(', ');
      this.caption.textContent = `${cands.reduce((n, c) => n + c.positions.length, 0)} candidate planes along ${axes} at node ${node}; ${best} ${SAH_COST_MEANING}.`;
    } else if (splitHere && !Number.isFinite(splitHere.position)) {
      // An LBVH split is chosen by a bit of the Morton codes, not at a plane position: nothing to mark on the axis.
      this.caption.textContent = `Node ${node} is split along ${AXES[splitHere.axis]} where its sorted Morton codes first differ (${splitHere.split}).`;
    } else if (splitHere) {
      const x = xOf(splitHere.axis, splitHere.position);
      this.chart.append(
        svg('line', { x1: x, y1: PAD.t, x2: x, y2: H - PAD.b, class: 'median-mark', 'data-testid': 'build-median' }),
      );
      text(x, PAD.t + 10, `${splitHere.split === 'sah' ? 'split' : 'median'} (${AXES[splitHere.axis]})`);
      this.caption.textContent =
        splitHere.split === 'median' || splitHere.split === 'fallback-median'
          ? `Node ${node} is split at the median of its triangle centres along ${AXES[splitHere.axis]} (${formatT(splitHere.position)}): half the triangles on each side.`
          : `Node ${node} is split along ${AXES[splitHere.axis]} at ${formatT(splitHere.position)} (${splitHere.split}).`;
    } else {
      this.caption.textContent = `Node ${node}: ${nodes.primCount(order).toLocaleString('en-US')} triangles.`;
    }
    this.chart.setAttribute('aria-label', this.caption.textContent);
  }
}
