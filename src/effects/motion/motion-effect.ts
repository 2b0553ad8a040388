/**
 * The motion effect's page module (src/effects/types.ts): each frame moves the drawn mesh and its boxes to what the
 * simulation (motion-sim.ts) sent, and the panel holds the refit / rebuild policy (a threshold slider on the quality
 * ratio, or always refit / always rebuild) and a live chart over frames of the quality ratio, refit and rebuild ms,
 * and box tests per ray of the fixed ray set, rebuild moments marked. Every number is this run's measurement.
 * Observable Plot draws the chart (loaded with this module only, so only moving scenes fetch it).
 */
import * as Plot from '@observablehq/plot';
import { DEFAULT_MOTION_THRESHOLD, MOTION_THRESHOLD_RANGE, type AppState, type MotionPolicy } from '../../app/state';
import type { BoxSet, TreeStats } from '../../worker/protocol';
import type { EffectContext, EffectFrameData, EffectModule, EffectParams, EffectView } from '../types';
import { plotWordsAsHtml } from '../../ui/plot-words';
import { el } from '../../ui/dom';

interface FrameRow {
  frame: number;
  quality: number;
  refitMs: number;
  rebuildMs: number;
  boxTestsPerRay: number;
  rebuilt: boolean;
}

/** Frames kept in the chart. */
const HISTORY = 240;
/** The chart is redrawn every this many frames (an SVG redraw per frame would cost more than the simulation). */
const CHART_EVERY = 10;

class MotionView implements EffectView {
  readonly section = el('div', { class: 'motion-effect', 'data-testid': 'motion-effect' });
  private readonly policy = el('select', { 'data-testid': 'motion-policy', id: 'motion-policy' });
  private readonly threshold = el('input', {
    type: 'range',
    min: String(MOTION_THRESHOLD_RANGE[0]),
    max: String(MOTION_THRESHOLD_RANGE[1]),
    step: '0.01',
    value: String(DEFAULT_MOTION_THRESHOLD),
    id: 'motion-threshold',
    'data-testid': 'motion-threshold',
  });
  private readonly thresholdOut = el('output', { for: 'motion-threshold' });
  private readonly readouts = el('dl', { class: 'motion-readouts', 'data-testid': 'motion-readouts' });
  private readonly chart = el('div', { class: 'motion-chart', 'data-testid': 'motion-chart' });
  private rows: FrameRow[] = [];
  private last: FrameRow | null = null;
  private rebuilds = 0;
  private lastRebuildMs = NaN;
  private framesSeen = 0;

  constructor(private readonly ctx: EffectContext) {
    for (const [value, label] of [
      ['threshold', 'Rebuild when the quality ratio exceeds the threshold'],
      ['refit', 'Always refit (never rebuild)'],
      ['rebuild', 'Always rebuild'],
    ]) {
      const o = el('option', { value }, label);
      this.policy.append(o);
    }
    const policyLabel = el('label', { for: 'motion-policy' }, 'Refit or rebuild');
    const thrLabel = el('label', { for: 'motion-threshold' }, 'Threshold (SAH cost / cost at the last rebuild)');
    this.threshold.setAttribute('aria-describedby', 'motion-threshold-out');
    this.thresholdOut.id = 'motion-threshold-out';
    // The controls only change the app state; stateChanged() shows it and the runner sends the params.
    this.policy.addEventListener('change', () => ctx.store.set({ motionPolicy: this.policy.value as MotionPolicy }));
    this.threshold.addEventListener('input', () => ctx.store.set({ motionThreshold: Number(this.threshold.value) }));
    this.stateChanged(ctx.store.get());
    this.section.append(
      el('h3', {}, 'Refit vs rebuild'),
      policyLabel,
      this.policy,
      thrLabel,
      this.threshold,
      this.thresholdOut,
      this.readouts,
      this.chart,
    );
  }

  params(s: Readonly<AppState>): EffectParams {
    return { policy: s.motionPolicy, threshold: s.motionThreshold };
  }

  stateChanged(s: Readonly<AppState>): void {
    if (this.policy.value !== s.motionPolicy) this.policy.value = s.motionPolicy;
    if (Number(this.threshold.value) !== s.motionThreshold) this.threshold.value = String(s.motionThreshold);
    this.thresholdOut.textContent = s.motionThreshold.toFixed(2);
    this.threshold.disabled = s.motionPolicy !== 'threshold';
  }

  frame(data: EffectFrameData, frame: number): void {
    const d = data as {
      positions: Float32Array;
      boxes: BoxSet | null;
      bounds: Float32Array | null;
      rebuilt: boolean;
      rebuilds: number;
      quality: number;
      qualityAfter: number;
      refitMs: number;
      rebuildMs: number;
      lastRebuildMs: number;
      boxTestsPerRay: number;
      stats: TreeStats | null;
    };
    this.ctx.view.setPositions(d.positions);
    // A rebuild (or the first frame) brings a whole tree; a refit only new bounds for the boxes on screen.
    if (d.boxes && d.stats) this.ctx.replaceTree(d.boxes, d.stats);
    else if (d.bounds) this.ctx.view.updateBoxBounds(d.bounds);
    this.rebuilds = d.rebuilds;
    this.lastRebuildMs = d.lastRebuildMs;
    this.framesSeen++;
    const row: FrameRow = {
      frame,
      quality: Number.isNaN(d.quality) ? d.qualityAfter : d.quality,
      refitMs: d.refitMs,
      rebuildMs: d.rebuildMs,
      boxTestsPerRay: d.boxTestsPerRay,
      rebuilt: d.rebuilt,
    };
    this.last = row;
    this.rows.push(row);
    if (this.rows.length > HISTORY) this.rows.splice(0, this.rows.length - HISTORY);
    this.showReadouts();
    if (this.framesSeen % CHART_EVERY === 1) this.drawChart();
  }

  private showReadouts(): void {
    const r = this.last;
    if (!r) return;
    const f = (x: number, digits: number) => (Number.isFinite(x) ? x.toFixed(digits) : '–');
    const items: [string, string][] = [
      ['Quality ratio (refit)', f(r.quality, 3)],
      ['Refit', `${f(r.refitMs, 2)} ms`],
      ['Last rebuild', `${f(this.lastRebuildMs, 2)} ms`],
      ['Rebuilds', String(this.rebuilds)],
      ['Box tests per ray', f(r.boxTestsPerRay, 1)],
    ];
    this.readouts.replaceChildren(...items.flatMap(([k, v]) => [el('dt', {}, k), el('dd', {}, v)]));
  }

  private drawChart(): void {
    const rows = this.rows;
    const rebuildFrames = rows.filter((r) => r.rebuilt).map((r) => r.frame);
    const width = Math.max(240, Math.min(360, this.chart.clientWidth || 320));
    const panel = (y: keyof FrameRow, label: string, extra: Plot.Markish[] = []) =>
      Plot.plot({
        width,
        height: 90,
        marginLeft: 44,
        x: { label: 'frame' },
        y: { label, grid: true, zero: y !== 'quality' },
        marks: [
          Plot.ruleX(rebuildFrames, { stroke: '#d9822b', strokeOpacity: 0.6 }),
          Plot.line(
            rows.filter((r) => Number.isFinite(r[y] as number)),
            { x: 'frame', y, stroke: '#2b6cb0' },
          ),
          ...extra,
        ],
      });
    const thr = Number(this.threshold.value);
    const times = Plot.plot({
      width,
      height: 90,
      marginLeft: 44,
      x: { label: 'frame' },
      y: { label: 'ms', grid: true, zero: true },
      color: { legend: false },
      marks: [
        Plot.ruleX(rebuildFrames, { stroke: '#d9822b', strokeOpacity: 0.6 }),
        Plot.line(
          rows.filter((r) => Number.isFinite(r.refitMs)),
          { x: 'frame', y: 'refitMs', stroke: '#2b6cb0' },
        ),
        Plot.dot(
          rows.filter((r) => Number.isFinite(r.rebuildMs)),
          { x: 'frame', y: 'rebuildMs', fill: '#d9822b', r: 2 },
        ),
      ],
    });
    const caption = el(
      'p',
      { class: 'motion-chart-caption' },
      'Orange rules: rebuilds. Times: refit (line) and rebuild (dots), this run. Box tests per ray of 64 fixed rays.',
    );
    this.chart.replaceChildren(
      panel(
        'quality',
        'quality ratio',
        this.policy.value === 'threshold' ? [Plot.ruleY([thr], { strokeDasharray: '4 3' })] : [],
      ),
      times,
      panel('boxTestsPerRay', 'box tests / ray'),
      caption,
    );
    plotWordsAsHtml(this.chart);
  }

  narration(): string {
    const r = this.last;
    if (!r) return 'The mesh moves: each frame the tree is refitted, or rebuilt when the policy says so.';
    return r.rebuilt
      ? `Frame ${r.frame}: rebuilt the tree (quality ratio had reached ${Number.isFinite(r.quality) ? r.quality.toFixed(2) : '–'}).`
      : `Frame ${r.frame}: refitted in ${r.refitMs.toFixed(2)} ms; the boxes cost ${r.quality.toFixed(2)}x what a fresh build would.`;
  }

  snapshot(): Record<string, unknown> {
    return {
      rebuilds: this.rebuilds,
      policy: this.policy.value,
      threshold: Number(this.threshold.value),
      quality: this.last?.quality ?? null,
      boxTestsPerRay: this.last?.boxTestsPerRay ?? null,
      chartFrames: this.rows.length,
    };
  }

  dispose(): void {
    this.section.remove();
  }
}

export const motionEffect: EffectModule = {
  id: 'motion',
  simulation: 'motion',
  createView: (ctx) => new MotionView(ctx),
};
