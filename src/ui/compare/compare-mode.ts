/**
 * The comparison mode: what accuracy costs in time, measured on the mesh on screen. Runs the worker's 'compare' job
 * (src/core/measure: the same code as `bvhlab compare` and `npm run bench:accuracy`) with a progress bar, an ETA
 * and a cancel button; shows the rows as they arrive, the article's "SAH 1.5-2x faster than median" claim with the
 * ratio measured here, a Pareto chart and a "total time for N rays" chart (Observable Plot, loaded when the mode
 * first opens), the tables behind both charts, and JSON / CSV exports. Clicking a point or a row's button opens that
 * tree in the ray or heatmap mode. The host (the app) provides the worker, the camera and the way to open a tree.
 */
import './compare.css';
import type { HeatmapRequest } from '../../core/heatmap';
import { sahOverMedian, sameLeafTrees } from '../../core/measure/claim';
import { PRESET_NOTE, PRESETS, proposedPreset } from '../../core/measure/plan';
import type { MeasureProgress, MeasureRow, Preset } from '../../core/measure/types';
import type { CompareListener, CompareStop } from '../../worker/client';
import type { CompareRequest, CompareSummary, EngineChoice } from '../../worker/protocol';
import { el } from '../dom';
import { plotWordsAsHtml } from '../plot-words';
import { lowerEnvelope } from './analysis';
import type { BuildAxis, TraceAxis } from './points';
import { baseName, download, exportCsv, exportJson } from './export';
import { paretoTable, rowLine, rowsTable, totalTimeTable, type RowActions } from './table';

export interface CompareHost {
  compare(req: CompareRequest, listener: CompareListener): Promise<{ summary: CompareSummary }>;
  cancelCompare(): Promise<CompareStop>;
  /** Camera rays of the current view, `width` x `height` of them. */
  camera(width: number, height: number): HeatmapRequest;
  engine(): EngineChoice;
  /** The scene id on screen ('file:<name>' for a file) and its triangle count. */
  scene(): { id: string; triangles: number };
  openTree(row: MeasureRow, mode: 'ray' | 'heatmap'): void;
  showLeak(row: MeasureRow): void;
}

const range = (lo: number, hi: number): string => (lo === hi ? String(hi) : `${lo} to ${hi}`);

type Charts = typeof import('./charts');

export class CompareMode {
  readonly root: HTMLElement;
  private readonly runBtn: HTMLButtonElement;
  private readonly cancelBtn: HTMLButtonElement;
  private readonly preset: HTMLSelectElement;
  private readonly presetNote: HTMLElement;
  private readonly progress: HTMLProgressElement;
  private readonly eta: HTMLElement;
  private readonly status: HTMLElement;
  private readonly claim: HTMLElement;
  private readonly leafNote: HTMLElement;
  private readonly hoverLine: HTMLElement;
  private readonly tableBody: HTMLTableSectionElement;
  private readonly table: HTMLTableElement;
  /** Said instead of the table before a run: a table of headers without data cells reads as broken. */
  private readonly tableEmpty: HTMLElement;
  private readonly charts: HTMLElement;
  private readonly paretoBox: HTMLElement;
  private readonly totalBox: HTMLElement;
  private readonly paretoData: HTMLElement;
  private readonly totalData: HTMLElement;
  private readonly xAxis: HTMLSelectElement;
  private readonly yAxis: HTMLSelectElement;
  private readonly exportJsonBtn: HTMLButtonElement;
  private readonly exportCsvBtn: HTMLButtonElement;
  private rows: MeasureRow[] = [];
  private summary: CompareSummary | null = null;
  private sceneId = '';
  private running = false;
  private runId = 0;
  private plot: Promise<Charts> | null = null;
  private chartTimer = 0;
  private readonly actions: RowActions;

  constructor(private readonly host: CompareHost) {
    this.root = el('section', {
      class: 'compare',
      'data-testid': 'compare',
      'aria-label': 'Comparison of every quality knob',
    });
    this.actions = {
      open: (row, mode) => host.openTree(row, mode),
      showLeak: (row) => host.showLeak(row),
      hover: (id) => this.hover(id),
    };
    const intro = el(
      'p',
      { class: 'compare-intro' },
      'What accuracy costs in time: every quality knob measured on this mesh, in the worker. Each time is a median of ' +
        'repeats with its range; the cold build is the first one in a fresh engine.',
    );
    const controls = el('div', { class: 'compare-controls' });
    this.preset = el('select', { 'data-testid': 'compare-preset', id: 'compare-preset' });
    for (const p of ['default', 'quick'] as Preset[])
      this.preset.append(el('option', { value: p }, p === 'default' ? 'Default' : 'Quick (less precise)'));
    const presetLabel = el('label', { for: 'compare-preset' }, 'Preset ');
    this.presetNote = el('span', { class: 'compare-note', 'data-testid': 'compare-preset-note' });
    this.preset.addEventListener('change', () => this.showPresetNote());
    this.runBtn = el('button', { type: 'button', 'data-testid': 'compare-run' }, 'Measure');
    this.runBtn.addEventListener('click', () => void this.run());
    this.cancelBtn = el('button', { type: 'button', 'data-testid': 'compare-cancel' }, 'Cancel');
    this.cancelBtn.disabled = true;
    this.cancelBtn.addEventListener('click', () => void this.cancel());
    this.exportJsonBtn = el('button', { type: 'button', 'data-testid': 'compare-export-json' }, 'Export JSON');
    this.exportCsvBtn = el('button', { type: 'button', 'data-testid': 'compare-export-csv' }, 'Export CSV');
    this.exportJsonBtn.addEventListener('click', () =>
      download(`${baseName(this.sceneId)}.json`, exportJson(this.sceneId, this.summary, this.rows), 'application/json'),
    );
    this.exportCsvBtn.addEventListener('click', () =>
      download(`${baseName(this.sceneId)}.csv`, exportCsv(this.rows), 'text/csv'),
    );
    controls.append(presetLabel, this.preset, this.runBtn, this.cancelBtn, this.exportJsonBtn, this.exportCsvBtn);
    this.progress = el('progress', {
      max: '1',
      'data-testid': 'compare-progress',
      'aria-label': 'Comparison progress',
    });
    this.progress.value = 0;
    this.eta = el('span', { class: 'compare-eta', 'data-testid': 'compare-eta' });
    this.status = el('p', { class: 'compare-status', role: 'status', 'data-testid': 'compare-status' });
    const progressLine = el('div', { class: 'compare-progress' });
    progressLine.append(this.progress, this.eta);
    this.claim = el('p', { class: 'compare-claim', 'data-testid': 'compare-claim' });
    this.leafNote = el('p', { class: 'compare-note', 'data-testid': 'compare-leaf-note' });

    this.charts = el('div', { class: 'compare-charts' });
    const axes = el('div', { class: 'compare-axes' });
    this.xAxis = el('select', { id: 'compare-x', 'data-testid': 'compare-x' });
    this.xAxis.append(
      el('option', { value: 'buildMsCold' }, 'cold build'),
      el('option', { value: 'buildMsWarm' }, 'warm build'),
    );
    this.yAxis = el('select', { id: 'compare-y', 'data-testid': 'compare-y' });
    this.yAxis.append(
      el('option', { value: 'usPerRay' }, 'trace time per ray'),
      el('option', { value: 'sahCost' }, 'SAH cost'),
    );
    for (const s of [this.xAxis, this.yAxis]) s.addEventListener('change', () => this.scheduleCharts(0));
    axes.append(
      el('label', { for: 'compare-x' }, 'Build time: '),
      this.xAxis,
      el('label', { for: 'compare-y' }, ' against '),
      this.yAxis,
    );
    const pareto = el('figure', { class: 'compare-figure', 'data-testid': 'compare-pareto' });
    this.paretoBox = el('div', { class: 'compare-plot' });
    this.paretoData = el('div');
    const pd = el('details');
    pd.append(el('summary', {}, 'Table behind the Pareto chart'), this.paretoData);
    pareto.append(
      el(
        'figcaption',
        {},
        'Build time against trace cost: the frontier joins the configurations nothing beats on both.',
      ),
      this.paretoBox,
      pd,
    );
    const totalFig = el('figure', { class: 'compare-figure', 'data-testid': 'compare-total' });
    this.totalBox = el('div', { class: 'compare-plot' });
    this.totalData = el('div');
    const td = el('details');
    td.append(el('summary', {}, 'Table behind the total-time chart'), this.totalData);
    totalFig.append(
      el(
        'figcaption',
        {},
        'Total time for N rays (build + N × per-ray cost): which strategy wins for which ray budget.',
      ),
      this.totalBox,
      td,
    );
    this.hoverLine = el('p', { class: 'compare-hover', 'data-testid': 'compare-hover', 'aria-live': 'polite' });
    this.charts.append(axes, pareto, totalFig);

    const t = rowsTable(this.actions);
    this.tableBody = t.body;
    this.table = t.root;
    this.tableEmpty = el(
      'p',
      { class: 'compare-note', 'data-testid': 'compare-table-empty' },
      'No measurements yet: press “Measure” to fill the table, one row per configuration, as each is measured.',
    );
    // Never scrolls sideways: where the panel is too narrow for every column, each configuration is a card of
    // labelled values (compare.css), still the same table to a screen reader.
    const tableWrap = el('div', { class: 'compare-table-wrap' });
    tableWrap.append(this.tableEmpty, t.root, this.leafNote);
    this.root.append(
      intro,
      controls,
      this.presetNote,
      progressLine,
      this.status,
      this.claim,
      this.charts,
      this.hoverLine,
      tableWrap,
    );
    this.showPresetNote();
    this.showTable();
    this.updateButtons();
  }

  /** The mode opened: load Plot (once) and draw what is measured. */
  opened(): void {
    this.loadPlot();
    this.scheduleCharts(0);
  }

  /** A new scene is on screen: earlier results belong to the old mesh; big meshes get the quick preset proposed. */
  sceneChanged(): void {
    if (this.running) void this.cancel();
    this.reset();
    const tris = this.host.scene().triangles;
    this.preset.value = proposedPreset(tris);
    this.showPresetNote();
  }

  private reset(): void {
    this.rows = [];
    this.summary = null;
    this.tableBody.replaceChildren();
    this.showTable();
    this.progress.value = 0;
    this.eta.textContent = '';
    this.claim.textContent = '';
    this.leafNote.textContent = '';
    this.status.textContent = '';
    this.hoverLine.textContent = '';
    delete this.root.dataset.state;
    delete this.root.dataset.stopped;
    this.scheduleCharts(0);
    this.updateButtons();
  }

  get isRunning(): boolean {
    return this.running;
  }

  /** Rows measured so far (tests read them through the page's hooks). */
  get measured(): readonly MeasureRow[] {
    return this.rows;
  }

  private showTable(): void {
    const empty = this.tableBody.rows.length === 0;
    this.table.hidden = empty;
    this.tableEmpty.hidden = !empty;
  }

  private showPresetNote(): void {
    this.presetNote.textContent = PRESET_NOTE[this.preset.value as Preset];
  }

  private loadPlot(): Promise<Charts> {
    if (!this.plot) this.plot = import('./charts');
    return this.plot;
  }

  private updateButtons(): void {
    this.runBtn.disabled = this.running;
    this.cancelBtn.disabled = !this.running;
    this.preset.disabled = this.running;
    this.exportJsonBtn.disabled = this.exportCsvBtn.disabled = this.running || this.rows.length === 0;
  }

  async run(): Promise<void> {
    if (this.running) return;
    const scene = this.host.scene();
    this.reset();
    const preset = this.preset.value as Preset;
    this.sceneId = scene.id;
    this.running = true;
    const id = ++this.runId;
    this.updateButtons();
    this.root.dataset.state = 'running';
    this.status.textContent = `Measuring ${scene.triangles.toLocaleString('en-US')} triangles (${preset} preset)…`;
    const listener: CompareListener = {
      onProgress: (p) => id === this.runId && this.showProgress(p),
      onRow: (row) => {
        if (id !== this.runId) return;
        this.rows.push(row);
        this.tableBody.append(rowLine(row, this.actions));
        this.showTable();
        this.showClaim();
        this.showLeafNote();
        // The charts are drawn when the run ends, not as rows stream in: drawing them takes the main thread (and a
        // core) from the worker that is timing; the table shows each row as it arrives.
      },
    };
    try {
      const done = await this.host.compare(
        {
          preset,
          camera: this.host.camera(PRESETS[preset].cameraWidth, PRESETS[preset].cameraHeight),
          engine: this.host.engine(),
        },
        listener,
      );
      if (id !== this.runId) return;
      this.summary = done.summary;
      const s = done.summary;
      this.progress.value = 1;
      this.eta.textContent = '';
      this.status.textContent =
        `Measured ${this.rows.length} configurations in ${(s.elapsedMs / 1000).toFixed(1)} s on the ${s.engine.toUpperCase()} engine` +
        `${s.otherEngine ? ` (and ${s.otherEngine.toUpperCase()} for the engine knob)` : ''}: ${s.rayCounts.camera.toLocaleString('en-US')} camera and ` +
        `${s.rayCounts.incoherent.toLocaleString('en-US')} incoherent rays, ${s.rayCounts.leak.toLocaleString('en-US')} edge/vertex and ` +
        `${s.rayCounts.miss.toLocaleString('en-US')} across-edge rays; per configuration a cold build, ` +
        `${range(s.minRepeats, s.repeats)} warm builds and ${range(s.minTraceRepeats, s.traceRepeats)} trace passes` +
        `${s.budgetMs !== null ? ` (as many as a ${(s.budgetMs / 1000).toFixed(1)} s budget allowed, down to one warm build where a build outlasted its share: the counts are in the table)` : ''}.`;
      this.root.dataset.state = 'done';
    } catch (err) {
      if (id !== this.runId) return;
      const m = err instanceof Error ? err.message : String(err);
      this.root.dataset.state = 'stopped';
      this.status.textContent =
        m === 'cancelled' || m === 'superseded'
          ? `Stopped after ${this.rows.length} configurations.`
          : `The comparison failed: ${m}`;
    } finally {
      if (id === this.runId) {
        this.running = false;
        this.updateButtons();
        this.scheduleCharts(0);
      }
    }
  }

  async cancel(): Promise<CompareStop> {
    if (!this.running) return 'idle';
    this.status.textContent = 'Stopping…';
    const how = await this.host.cancelCompare();
    this.root.dataset.stopped = how;
    return how;
  }

  private showProgress(p: MeasureProgress): void {
    this.progress.value = p.fraction;
    this.progress.dataset.fraction = p.fraction.toFixed(4);
    this.eta.textContent =
      p.etaMs === null ? p.label : `${p.label}: about ${Math.max(1, Math.round(p.etaMs / 1000))} s left`;
  }

  private showClaim(): void {
    const c = sahOverMedian(this.rows);
    if (!c) return;
    const verdict = c.incoherent >= 1.5 && c.incoherent <= 2 ? 'within' : c.incoherent > 2 ? 'above' : 'below';
    this.claim.textContent =
      `The article says SAH trees trace 1.5–2× faster than median ones. Measured here: ${c.sah.label} traces ` +
      `${c.incoherent.toFixed(2)}× the incoherent rays per second of ${c.median.label} and ${c.camera.toFixed(2)}× ` +
      `the camera rays (${c.boxTests.toFixed(2)}× fewer box tests per ray): ${verdict} the claimed range on this mesh.`;
    this.claim.dataset.ratio = c.incoherent.toFixed(4);
  }

  /**
   * Leaf-size rows that built the same tree: said next to them, with the largest leaf measured, since a limit that
   * changes nothing looks like a bug otherwise.
   */
  private showLeafNote(): void {
    const groups = sameLeafTrees(this.rows);
    for (const tr of this.tableBody.rows) delete tr.dataset.sameTree;
    this.leafNote.textContent = groups
      .map((g) => {
        const [first] = g.rows;
        for (const r of g.rows.slice(1)) {
          const tr = [...this.tableBody.rows].find((x) => x.dataset.id === r.id);
          if (tr) tr.dataset.sameTree = first.id;
        }
        const sizes = g.leafSizes.join(', ').replace(/, (\d+)$/, ' and $1');
        const largest = g.largestLeaf === null ? 'a few' : String(g.largestLeaf);
        return (
          `Leaf sizes ${sizes} built the same tree (${first.nodes.toLocaleString('en-US')} nodes, SAH ` +
          `${first.sahCost.toFixed(2)}): its largest leaf holds ${largest} triangles although ` +
          `${g.leafSizes[g.leafSizes.length - 1]} were allowed. Not a bug: the leaf size is an upper limit, and ` +
          `${first.strategy === 'sah-binned' || first.strategy === 'sah-sweep' ? 'the SAH builder' : 'the builder'} ` +
          'makes a leaf only where one costs less than its best split (a leaf of n triangles costs n; a split costs 1 ' +
          "for the box test plus each child's triangles weighted by its share of the area, with traversal and " +
          `triangle costs both 1), which on this mesh never happens above ${largest} triangles.`
        );
      })
      .join(' ');
  }

  private hover(id: string | null): void {
    for (const tr of this.tableBody.rows) tr.classList.toggle('hovered', tr.dataset.id === id);
    const r = id ? this.rows.find((x) => x.id === id) : null;
    this.hoverLine.textContent = r
      ? `${r.label}: build ${r.buildMsCold.toFixed(2)} ms cold, ${r.buildMsWarm.toFixed(2)} ms warm; SAH ${r.sahCost.toFixed(2)}; ` +
        `${r.boxTestsPerRay.toFixed(1)} box and ${r.triangleTestsPerRay.toFixed(1)} triangle tests per ray; ` +
        `${r.mraysCamera.toFixed(2)} / ${r.mraysIncoherent.toFixed(2)} Mrays/s (camera / incoherent). Click to open it.`
      : '';
  }

  private pick(id: string): void {
    const r = this.rows.find((x) => x.id === id);
    if (r && r.kind === 'build') this.host.openTree(r, 'ray');
  }

  private scheduleCharts(delayMs: number): void {
    if (this.chartTimer) return;
    this.chartTimer = window.setTimeout(() => {
      this.chartTimer = 0;
      void this.drawCharts();
    }, delayMs);
  }

  private async drawCharts(): Promise<void> {
    if (this.root.hidden || this.root.closest('[hidden]')) return;
    const charts = await this.loadPlot();
    const xKey = this.xAxis.value as BuildAxis;
    const yKey = this.yAxis.value as TraceAxis;
    const width = Math.max(280, Math.min(520, (this.charts.clientWidth || 600) / 2 - 12));
    const events = { onHover: (id: string | null) => this.hover(id), onPick: (id: string) => this.pick(id) };
    const rows = this.rows;
    const points = charts.paretoPoints(rows, xKey, yKey);
    const lines = charts.costLines(rows, xKey);
    const env = lowerEnvelope(lines);
    this.paretoBox.replaceChildren(
      rows.length ? charts.paretoChart(points, xKey, yKey, width, events) : el('p', {}, 'No measurements yet.'),
    );
    this.totalBox.replaceChildren(
      lines.length ? charts.totalTimeChart(lines, width, events) : el('p', {}, 'No measurements yet.'),
    );
    for (const box of [this.paretoBox, this.totalBox]) plotWordsAsHtml(box.firstElementChild!);
    this.paretoData.replaceChildren(paretoTable(points, xKey, yKey));
    this.totalData.replaceChildren(totalTimeTable(lines, env.pieces, env.crossovers));
    this.root.dataset.charted = String(rows.length);
  }
}
