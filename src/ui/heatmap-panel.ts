/**
 * The heatmap controls and readouts: which cost to show (box tests or triangle tests per camera ray), the legend
 * of the false-colour scale, and the frame's totals against brute force.
 */
import { rampGradientCss } from '../view/colormap';
import type { HeatmapTotals } from '../core/heatmap';
import { el, fmtInt, fmtRatio } from './dom';

export type HeatmapMetric = 'boxTests' | 'triangleTests';

export class HeatmapPanel {
  readonly root: HTMLElement;
  readonly metric: HTMLSelectElement;
  readonly legend: HTMLElement;
  private readonly maxLabel: HTMLElement;
  private readonly midLabel: HTMLElement;
  private readonly title: HTMLElement;
  private readonly totals: HTMLElement;
  private readonly status: HTMLElement;
  private readonly hint = el('div', { class: 'hint' });

  constructor(onMetric: (m: HeatmapMetric) => void) {
    this.root = el('section', { class: 'heatmap-panel', 'aria-label': 'Cost heatmap' });
    this.metric = el('select', { id: 'heatmap-metric', 'data-testid': 'heatmap-metric' });
    this.metric.append(
      el('option', { value: 'boxTests' }, 'Box tests per pixel'),
      el('option', { value: 'triangleTests' }, 'Triangle tests per pixel'),
    );
    this.metric.addEventListener('change', () => onMetric(this.metric.value as HeatmapMetric));
    const label = el('label', { for: 'heatmap-metric', class: 'inline' }, 'Show ');
    this.legend = el('div', { class: 'legend', 'data-testid': 'heatmap-legend', role: 'img' });
    this.title = el('div', { class: 'legend-title' });
    const bar = el('div', { class: 'legend-bar' });
    bar.style.background = rampGradientCss();
    const ticks = el('div', { class: 'legend-ticks' });
    this.midLabel = el('span');
    this.maxLabel = el('span', { 'data-testid': 'heatmap-max' });
    ticks.append(el('span', {}, '0'), this.midLabel, this.maxLabel);
    this.legend.append(this.title, bar, ticks, this.hint);
    this.totals = el('dl', { class: 'stats', 'data-testid': 'heatmap-totals' });
    this.status = el('p', { class: 'hint', 'data-testid': 'heatmap-status' });
    const row = el('div', { class: 'button-row' });
    row.append(label, this.metric);
    this.root.append(row, this.legend, this.status, el('h2', {}, 'This frame'), this.totals);
  }

  setStatus(text: string): void {
    this.status.textContent = text;
  }

  showLegend(metric: HeatmapMetric, max: number): void {
    const what = metric === 'boxTests' ? 'box tests' : 'triangle tests';
    this.title.textContent = `${what[0].toUpperCase()}${what.slice(1)} per camera ray`;
    this.maxLabel.textContent = fmtInt(max);
    this.hint.textContent =
      metric === 'boxTests'
        ? 'Uncoloured: the ray misses the root box (1 box test, nothing else).'
        : 'Uncoloured: the ray tests no triangle at all.';
    this.midLabel.textContent = fmtInt(Math.round(max / 2));
    this.legend.setAttribute('aria-label', `Colour scale: dark = few ${what}, light = ${fmtInt(max)} ${what}`);
  }

  showTotals(t: HeatmapTotals): void {
    const rows: [string, string][] = [
      ['Camera rays', fmtInt(t.rays)],
      ['Rays that hit', fmtInt(t.hits)],
      ['Box tests', `${fmtInt(t.boxTests)} (${(t.boxTests / Math.max(1, t.rays)).toFixed(1)} per ray)`],
      ['Triangle tests', `${fmtInt(t.triangleTests)} (${(t.triangleTests / Math.max(1, t.rays)).toFixed(1)} per ray)`],
      ['Brute force', `${fmtInt(t.rays * t.triangles)} triangle tests`],
      ['Saved', `${fmtRatio(t.rays * t.triangles, t.triangleTests)} fewer triangle tests`],
    ];
    this.totals.replaceChildren(...rows.flatMap(([k, v]) => [el('dt', {}, k), el('dd', {}, v)]));
  }
}
