/**
 * Heatmap mode: one camera ray per (coarse) pixel, traced in the worker on the tree on screen, coloured by how many
 * box or triangle tests it cost (the state's `heatMetric`). Recomputed when the camera stops moving; nothing is
 * traced while the mode is not shown.
 */
import type { HeatmapRequest, HeatmapResult } from '../../core/heatmap';
import type { AppState, HeatMetric } from '../../app/state';
import type { SceneEffect } from '../../scenes/registry';
import { paintCounts } from '../../view/colormap';
import { CANCELLED, SUPERSEDED } from '../../worker/client';
import { HeatmapPanel } from '../heatmap-panel';
import type { DrawFrame, ModeContext, ModeController } from './registry';
import { registerMode } from './registry';

/** Heatmap pixels are this many CSS pixels wide (a coarse image keeps a frame fast on every mesh). */
const HEAT_PIXEL = 3;

export class HeatmapMode implements ModeController {
  readonly section: HTMLElement;
  private readonly panel: HeatmapPanel;
  private heat: { result: HeatmapResult; metric: HeatMetric; max: number; request: HeatmapRequest } | null = null;
  private timer = 0;
  private gen = 0;
  /** Ends the pending-work slot of the scheduled computation (replaced or dropped). */
  private release: () => void = () => {};

  constructor(private readonly ctx: ModeContext) {
    this.panel = new HeatmapPanel((metric) => ctx.store.set({ heatMetric: metric }));
    this.section = this.panel.root;
    ctx.view.onCamera((moving) => {
      if (!ctx.active()) return;
      if (moving && ctx.view.heatmapShown) ctx.view.setHeatmap(null);
      if (!moving) this.schedule(150);
    });
  }

  allowed(effects: ReadonlySet<SceneEffect>): boolean {
    return effects.has('rays');
  }

  enter(): void {
    this.schedule(0);
  }

  leave(): void {
    window.clearTimeout(this.timer);
    this.release();
    this.gen++;
  }

  clear(): void {
    this.ctx.view.setHeatmap(null);
  }

  sceneReady(): void {
    this.heat = null;
    this.ctx.view.setHeatmap(null);
    if (this.ctx.active()) this.schedule(0);
  }

  stateChanged(s: Readonly<AppState>, prev: Readonly<AppState>): void {
    this.panel.metric.value = s.heatMetric;
    if (s.heatMetric !== prev.heatMetric && this.heat) this.show(this.heat.result, s.heatMetric, this.heat.request);
  }

  private schedule(delayMs: number): void {
    window.clearTimeout(this.timer);
    this.release();
    if (!this.ctx.active() || !this.ctx.tree()) return;
    // Counted as pending work from now, so an embed command waits for the image it caused.
    let done = () => {};
    this.ctx.work.track(new Promise<void>((resolve) => (done = resolve)));
    this.release = done;
    this.timer = window.setTimeout(() => void this.compute().finally(done), delayMs);
  }

  private async compute(): Promise<void> {
    const { width, height } = this.ctx.view.cssSize();
    const w = Math.max(1, Math.round(width / HEAT_PIXEL));
    const h = Math.max(1, Math.round(height / HEAT_PIXEL));
    const gen = ++this.gen;
    this.panel.setStatus(`Tracing ${(w * h).toLocaleString('en-US')} camera rays…`);
    try {
      const request: HeatmapRequest = { width: w, height: h, ...this.ctx.view.cameraRays() };
      const result = await this.ctx.session.heatmap(request);
      if (gen !== this.gen || !this.ctx.active()) return;
      this.panel.setStatus('');
      this.show(result, this.ctx.store.get().heatMetric, request);
    } catch (err) {
      const m = err instanceof Error ? err.message : String(err);
      if (m !== SUPERSEDED && m !== CANCELLED) this.panel.setStatus(`The heatmap failed: ${m}`);
    }
  }

  private show(result: HeatmapResult, metric: HeatMetric, request: HeatmapRequest): void {
    const counts = metric === 'boxTests' ? result.boxTests : result.triangleTests;
    let max = 0;
    for (let k = 0; k < counts.length; k++) if (counts[k] > max) max = counts[k];
    // Pixels whose ray only tested the root box and missed it read as "nothing here".
    const shown = metric === 'boxTests' ? counts.map((c) => (c <= 1 ? 0 : c)) : counts;
    const rgba = new Uint8ClampedArray(result.width * result.height * 4);
    paintCounts(shown, max, rgba);
    this.heat = { result, metric, max, request };
    this.ctx.view.setHeatmap({ width: result.width, height: result.height, rgba });
    this.panel.showLegend(metric, max);
    this.panel.showTotals(result.totals);
    this.ctx.redraw();
    document.body.dataset.heatmap = 'ready';
  }

  draw(f: DrawFrame): number {
    if (!this.heat) {
      f.narration =
        'Each pixel is one camera ray, coloured by how many tests it cost. Turn the camera to see another view.';
      return -1;
    }
    const t = this.heat.result.totals;
    f.narration = `One ray per pixel: ${(t.boxTests / Math.max(1, t.rays)).toFixed(1)} box tests and ${(
      t.triangleTests / Math.max(1, t.rays)
    ).toFixed(1)} triangle tests per ray on average, against ${t.triangles.toLocaleString('en-US')} for brute force.`;
    return -1;
  }

  snapshot(): Record<string, unknown> {
    const h = this.heat;
    return {
      heatmap: h
        ? { width: h.result.width, height: h.result.height, max: h.max, metric: h.metric, request: h.request }
        : null,
    };
  }
}

registerMode({ id: 'heatmap', label: 'Cost heatmap', needs: 'rays', order: 30, create: (ctx) => new HeatmapMode(ctx) });
