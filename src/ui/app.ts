/**
 * The visualizer controller: lays out the page (3D view, narration, player and tree view in the main column; the
 * panel beside it) and turns the app state — the current scene's tree, the ray and its recorded traversal, a
 * recorded build, the heatmap — into what the view, the tree view and the readouts show. Data flows one way:
 * session (worker) -> timelines -> this controller -> view, tree view, panels; user input -> controller -> session.
 *
 * main.ts keeps the scene loading (gallery, file drop) and calls sceneReady() after each load.
 */
import type { BuildTimeline } from '../app/build-timeline';
import type { TraversalEvent, BuildEvent } from '../app/events';
import type { RayStepState } from '../app/ray-timeline';
import type { RecordedRay, Session } from '../app/session';
import { CANCELLED, SUPERSEDED } from '../worker/client';
import type { Strategy } from '../core/types';
import type { SceneEffect } from '../scenes/registry';
import { paintCounts } from '../view/colormap';
import type { HeatmapRequest, HeatmapResult } from '../core/heatmap';
import type { OverlayBox } from '../view/overlay-boxes';
import {
  BEYOND_COLOR,
  CURRENT_COLOR,
  HIT_COLOR,
  MISS_COLOR,
  PRUNED_COLOR,
  SELECT_COLOR,
  SPLIT_NODE_COLOR,
  VISITED_COLOR,
} from '../view/palette';
import type { Vec3 } from '../view/ray-layer';
import type { SceneView, ViewLabel } from '../view/scene-view';
import { topologyOf, type TreeTopology } from '../view/tree-topology';
import type { BoxSet, TreeStats, WireRay } from '../worker/protocol';
import { BuildPanel } from './build-panel';
import { el, isEditing } from './dom';
import { HeatmapPanel, type HeatmapMetric } from './heatmap-panel';
import { describeBuildEvent, describeTraversalEvent, prunedLabel } from './narrate';
import type { Panel } from './panel';
import { Player } from './player';
import { RayControls } from './ray-controls';
import { TracePanel } from './trace-panel';
import {
  MARK_ABSENT,
  MARK_PRUNED_BEYOND,
  MARK_PRUNED_MISSED,
  MARK_SKIPPED,
  MARK_STACK,
  MARK_VISITED,
  TreeView,
} from './tree-view';

export type Mode = 'ray' | 'build' | 'heatmap';

export interface VisualizerParts {
  /** #app: the page grid. */
  root: HTMLElement;
  header: HTMLElement;
  /** The element the SceneView draws into. */
  viewEl: HTMLElement;
  view: SceneView;
  panel: Panel;
  session: Session;
}

/** What the tests read through window.__bvhlab.app(). */
export interface VisualizerSnapshot {
  mode: Mode;
  cursor: number;
  length: number;
  playing: boolean;
  hoveredNode: number;
  selectedNode: number;
  ray: WireRay | null;
  recorded: boolean;
  heatmap: { width: number; height: number; max: number; metric: HeatmapMetric; request: HeatmapRequest } | null;
}

/** Heatmap pixels are this many CSS pixels wide (a coarse image keeps a frame fast on every mesh). */
const HEAT_PIXEL = 3;

export class Visualizer {
  readonly player: Player;
  readonly tree: TreeView;
  private readonly view: SceneView;
  private readonly panel: Panel;
  private readonly session: Session;
  private readonly narration: HTMLElement;
  private readonly selectionInfo: HTMLElement;
  private readonly rayControls: RayControls;
  private readonly trace: TracePanel;
  private readonly buildPanel: BuildPanel;
  private readonly heatPanel: HeatmapPanel;
  private readonly modeInputs = new Map<Mode, HTMLInputElement>();
  private readonly sections = new Map<Mode, HTMLElement>();
  private mode: Mode = 'ray';
  private boxes: BoxSet | null = null;
  private topo: TreeTopology | null = null;
  private triangles = 0;
  private defaultRay: WireRay | null = null;
  private ray: WireRay | null = null;
  /** A point the ray aims at, kept while the origin is dragged. */
  private aim: Vec3 | null = null;
  private rayTl: RecordedRay | null = null;
  private touched: Uint8Array | null = null;
  private build: { timeline: BuildTimeline; strategy: Strategy } | null = null;
  private createdMask: Uint8Array | null = null;
  private marks = new Uint8Array(0);
  private hoveredNode = -1;
  private selectedNode = -1;
  private heat: { result: HeatmapResult; metric: HeatmapMetric; max: number; request: HeatmapRequest } | null = null;
  private heatTimer = 0;
  private heatGen = 0;
  /** The effects the current scene declares: modes it does not call for are hidden and never run. */
  private effects: ReadonlySet<SceneEffect> = new Set<SceneEffect>(['build', 'rays']);

  constructor(parts: VisualizerParts) {
    this.view = parts.view;
    this.panel = parts.panel;
    this.session = parts.session;

    this.narration = el('p', { class: 'narration', role: 'status', 'data-testid': 'narration' });
    this.player = new Player({
      onSeek: () => this.update(),
      describe: (k) => this.describeStep(k),
    });
    this.tree = new TreeView({
      onHover: (node) => {
        this.hoveredNode = node;
        this.update();
      },
      onSelect: (node) => {
        this.selectedNode = node;
        this.update();
      },
    });
    this.selectionInfo = el('span', { class: 'selection-info', 'data-testid': 'selection-info' });
    this.tree.root.querySelector('.tree-head')?.append(this.selectionInfo);

    const stage = el('div', { class: 'stage' });
    stage.append(parts.viewEl, this.narration, this.player.root, this.tree.root);
    parts.root.replaceChildren(parts.header, stage, parts.panel.root);

    // Mode switch: three radios (native keyboard behaviour), each with its own section in the panel.
    const modes = el('fieldset', { class: 'modes' });
    modes.append(el('legend', {}, 'Show'));
    const modeLabels: [Mode, string][] = [
      ['ray', 'A ray'],
      ['build', 'The build'],
      ['heatmap', 'Cost heatmap'],
    ];
    for (const [m, label] of modeLabels) {
      const input = el('input', { type: 'radio', name: 'mode', value: m, id: `mode-${m}`, 'data-testid': `mode-${m}` });
      input.checked = m === this.mode;
      input.addEventListener('change', () => input.checked && this.setMode(m));
      const l = el('label', { for: `mode-${m}` });
      l.append(input, ` ${label}`);
      modes.append(l);
      this.modeInputs.set(m, input);
    }
    this.rayControls = new RayControls({
      onCast: (ray) => this.cast(ray),
      onReset: () => this.defaultRay && this.cast(this.defaultRay),
    });
    this.trace = new TracePanel();
    const raySection = el('div', { class: 'mode-section' });
    raySection.append(this.rayControls.root, this.trace.root);
    this.buildPanel = new BuildPanel({ onRecord: (s) => this.recordBuild(s) });
    this.heatPanel = new HeatmapPanel((metric) => {
      if (this.heat) this.showHeat(this.heat.result, metric, this.heat.request);
    });
    this.sections.set('ray', raySection);
    this.sections.set('build', this.buildPanel.root);
    this.sections.set('heatmap', this.heatPanel.root);
    parts.panel.modeSlot.append(modes, raySection, this.buildPanel.root, this.heatPanel.root);

    parts.panel.leavesOnly.addEventListener('change', () => this.applyBoxFilter());
    parts.panel.touchedOnly.addEventListener('change', () => this.applyBoxFilter());

    this.view.setIntents({
      onAim: (point) => this.aimAt(point),
      onOriginDrag: (origin, final) => this.dragOrigin(origin, final),
      onHoverBox: (box) => {
        this.hoveredNode = box >= 0 && this.boxes ? this.boxes.nodeIds[box] : -1;
        this.tree.setHovered(this.hoveredNode);
        this.update();
      },
      onSelectBox: (box) => {
        this.tree.select(box >= 0 && this.boxes ? this.boxes.nodeIds[box] : -1);
      },
    });
    this.view.onCamera((moving) => this.cameraChanged(moving));

    window.addEventListener('keydown', (e) => {
      if (e.defaultPrevented || isEditing(e.target, e.key)) return;
      if (this.player.handleKey(e)) e.preventDefault();
    });
    this.showMode();
    this.update();
  }

  // ---- scene ----

  /** A scene (or the user's file) is on screen: reset everything that belonged to the previous tree. */
  sceneReady(
    ready: { boxes: BoxSet; stats: TreeStats; positions: Float32Array; indices: Uint32Array },
    effects: readonly SceneEffect[] = ['build', 'rays'],
  ): void {
    this.setEffects(effects);
    this.player.setTimeline(null);
    this.boxes = ready.boxes;
    this.topo = topologyOf(ready.boxes);
    this.triangles = ready.stats.triangles;
    this.tree.setTopology(this.topo);
    this.marks = new Uint8Array(this.topo.nodeCount);
    this.rayTl = null;
    this.touched = null;
    this.build = null;
    this.createdMask = null;
    this.buildPanel.clear();
    this.hoveredNode = -1;
    this.selectedNode = -1;
    this.heat = null;
    this.view.setHeatmap(null);
    this.defaultRay = this.makeDefaultRay(this.aimTarget(ready.positions, ready.indices));
    this.ray = null;
    this.aim = null;
    this.rayControls.show(this.defaultRay);
    this.applyBoxFilter();
    this.showMode();
    this.update();
    if (this.mode === 'heatmap') this.scheduleHeat(0);
  }

  /**
   * What the default ray aims at: the centre of the triangle nearest the scene's centre, so it hits the mesh even
   * when the centre itself is empty space (a torus, scattered objects).
   */
  private aimTarget(positions: Float32Array, indices: Uint32Array): Vec3 {
    const c = this.view.center;
    let best: Vec3 = c;
    let bestD = Infinity;
    const n = indices.length / 3;
    for (let t = 0; t < n; t++) {
      let x = 0;
      let y = 0;
      let z = 0;
      for (let v = 0; v < 3; v++) {
        const i = 3 * indices[3 * t + v];
        x += positions[i];
        y += positions[i + 1];
        z += positions[i + 2];
      }
      x /= 3;
      y /= 3;
      z /= 3;
      const d = (x - c[0]) ** 2 + (y - c[1]) ** 2 + (z - c[2]) ** 2;
      if (d < bestD) {
        bestD = d;
        best = [x, y, z];
      }
    }
    return best;
  }

  /** A ray from the front left of the scene towards `target`: it crosses the view, so its path reads well. */
  private makeDefaultRay(target: Vec3): WireRay {
    const c = this.view.center;
    const r = this.view.radius;
    const look = this.view.viewDirection(); // from the camera into the scene
    const up: Vec3 = [0, 1, 0];
    // right = look x up
    let rx = look[1] * up[2] - look[2] * up[1];
    let ry = look[2] * up[0] - look[0] * up[2];
    let rz = look[0] * up[1] - look[1] * up[0];
    const rl = Math.hypot(rx, ry, rz) || 1;
    rx /= rl;
    ry /= rl;
    rz /= rl;
    const o: Vec3 = [
      c[0] - rx * 1.1 * r - look[0] * 0.4 * r,
      c[1] - ry * 1.1 * r - look[1] * 0.4 * r + 0.3 * r,
      c[2] - rz * 1.1 * r - look[2] * 0.4 * r,
    ];
    const round = (v: number) => Number(v.toPrecision(4));
    const ox = round(o[0]);
    const oy = round(o[1]);
    const oz = round(o[2]);
    let dx = target[0] - ox;
    let dy = target[1] - oy;
    let dz = target[2] - oz;
    const dl = Math.hypot(dx, dy, dz) || 1;
    dx = round(dx / dl);
    dy = round(dy / dl);
    dz = round(dz / dl);
    return { ox, oy, oz, dx, dy, dz, tMin: 0, tMax: Infinity };
  }

  // ---- modes ----

  /** Which modes a scene's effects allow: rays (and the per-ray heatmap) only where the scene declares 'rays'. */
  private modeAllowed(mode: Mode): boolean {
    return mode === 'build' ? this.effects.has('build') : this.effects.has('rays');
  }

  private setEffects(effects: readonly SceneEffect[]): void {
    this.effects = new Set(effects);
    for (const [m, input] of this.modeInputs) {
      const allowed = this.modeAllowed(m);
      input.disabled = !allowed;
      (input.parentElement as HTMLElement).hidden = !allowed;
    }
    if (!this.modeAllowed(this.mode)) {
      const fallback = (['ray', 'build', 'heatmap'] as const).find((m) => this.modeAllowed(m));
      if (fallback) {
        this.mode = fallback;
        this.modeInputs.get(fallback)!.checked = true;
      }
    }
  }

  setMode(mode: Mode): void {
    if (this.mode === mode || !this.modeAllowed(mode)) return;
    this.mode = mode;
    this.modeInputs.get(mode)!.checked = true;
    this.showMode();
    this.update();
  }

  private showMode(): void {
    for (const [m, section] of this.sections) section.hidden = m !== this.mode;
    const tl = this.mode === 'ray' ? this.rayTl : this.mode === 'build' ? (this.build?.timeline ?? null) : null;
    this.player.setTimeline(tl, { at: tl ? tl.cursor : -1 });
    this.player.root.hidden = this.mode === 'heatmap';
    if (this.mode === 'heatmap') {
      this.scheduleHeat(0);
    } else {
      window.clearTimeout(this.heatTimer);
      this.view.setHeatmap(null);
    }
    this.applyBoxFilter();
  }

  private applyBoxFilter(): void {
    if (!this.boxes) return;
    const depthMin = Number((document.getElementById('depth-min') as HTMLInputElement | null)?.value ?? 0);
    const depthMax = Number((document.getElementById('depth-max') as HTMLInputElement | null)?.value ?? 99);
    let only: Uint8Array | null = null;
    if (this.mode === 'build' && this.createdMask) only = this.createdMask;
    else if (this.mode === 'ray' && this.panel.touchedOnly.checked && this.touched) only = this.touched;
    this.view.setBoxFilter({ minDepth: depthMin, maxDepth: depthMax, leavesOnly: this.panel.leavesOnly.checked, only });
  }

  // ---- the ray ----

  private rayAimedAt(origin: Vec3, target: Vec3): WireRay | null {
    const d = [target[0] - origin[0], target[1] - origin[1], target[2] - origin[2]];
    const len = Math.hypot(d[0], d[1], d[2]);
    if (!(len > 0)) return null;
    return {
      ox: origin[0],
      oy: origin[1],
      oz: origin[2],
      dx: d[0] / len,
      dy: d[1] / len,
      dz: d[2] / len,
      tMin: 0,
      tMax: Infinity,
    };
  }

  private aimAt(point: Vec3): void {
    if (!this.effects.has('rays')) return;
    const base = this.ray ?? this.defaultRay;
    if (!base) return;
    const ray = this.rayAimedAt([base.ox, base.oy, base.oz], point);
    if (!ray) return;
    if (this.mode !== 'ray') this.setMode('ray');
    this.aim = point;
    void this.cast(ray);
  }

  private dragOrigin(origin: Vec3, final: boolean): void {
    const base = this.ray;
    if (!base) return;
    const target: Vec3 = this.aim ?? [base.ox + base.dx, base.oy + base.dy, base.oz + base.dz];
    const ray = this.rayAimedAt(origin, target);
    if (!ray) return;
    if (final) {
      void this.cast(ray);
      return;
    }
    // While dragging, show the moved ray without its (now stale) traversal.
    this.ray = ray;
    this.rayTl = null;
    this.player.setTimeline(null);
    this.rayControls.show(ray);
    this.update();
  }

  /** Records the ray's traversal in the worker and plays it (paused at the start under reduced motion). */
  async cast(ray: WireRay): Promise<void> {
    if (!this.effects.has('rays')) return;
    if (this.mode !== 'ray') this.setMode('ray');
    this.ray = ray;
    this.rayControls.show(ray);
    this.rayTl = null;
    this.touched = null;
    this.player.setTimeline(null);
    this.update();
    let tl: RecordedRay;
    try {
      tl = await this.session.recordRay(ray);
    } catch (err) {
      const m = err instanceof Error ? err.message : String(err);
      if (m !== SUPERSEDED && m !== CANCELLED) this.panel.setError(`Recording the ray failed: ${m}`);
      return;
    }
    if (this.ray !== ray) return;
    this.rayTl = tl;
    const touched = new Uint8Array(this.topo ? this.topo.nodeCount : 0);
    for (const b of tl.final().boxes) touched[b.node] = 1;
    this.touched = touched;
    this.applyBoxFilter();
    // About 20 s for the whole traversal, within the speed steps.
    this.player.setSpeed(Math.max(4, Math.min(64, tl.length / 20)));
    if (this.mode === 'ray') this.player.setTimeline(tl, { autoplay: true });
    this.update();
  }

  // ---- the build ----

  private async recordBuild(strategy: Strategy): Promise<void> {
    if (!this.boxes) return;
    this.player.setTimeline(null);
    this.build = null;
    this.buildPanel.recordButton.disabled = true;
    this.panel.setStatus('Recording the build…');
    const rec = this.session.recordBuild({ strategy, maxLeafSize: 4 }, { commit: true });
    try {
      const done = await rec.done;
      if (done.boxes) {
        // The recorded tree is now the scene's tree: the view, the tree view and the stats follow it.
        this.view.setBoxes(done.boxes);
        this.boxes = done.boxes;
        this.topo = topologyOf(done.boxes);
        this.tree.setTopology(this.topo);
        this.marks = new Uint8Array(this.topo.nodeCount);
        this.panel.setStats(done.stats);
      }
      this.rayTl = null;
      this.touched = null;
      this.build = { timeline: rec.timeline, strategy };
      this.createdMask = new Uint8Array(this.topo ? this.topo.nodeCount : 0);
      this.panel.setStatus(`Recorded the ${strategy} build: ${rec.timeline.length.toLocaleString('en-US')} steps.`);
      this.player.setSpeed(Math.max(8, Math.min(256, rec.timeline.length / 30)));
      if (this.mode === 'build') this.player.setTimeline(rec.timeline, { autoplay: true });
      this.update();
    } catch (err) {
      const m = err instanceof Error ? err.message : String(err);
      if (m !== SUPERSEDED && m !== CANCELLED) this.panel.setError(`Recording the build failed: ${m}`);
    } finally {
      this.buildPanel.recordButton.disabled = false;
    }
  }

  // ---- heatmap ----

  private cameraChanged(moving: boolean): void {
    if (this.mode !== 'heatmap') return;
    if (moving && this.view.heatmapShown) this.view.setHeatmap(null);
    if (!moving) this.scheduleHeat(150);
  }

  private scheduleHeat(delayMs: number): void {
    window.clearTimeout(this.heatTimer);
    if (this.mode !== 'heatmap' || !this.boxes) return;
    this.heatTimer = window.setTimeout(() => void this.computeHeat(), delayMs);
  }

  private async computeHeat(): Promise<void> {
    const { width, height } = this.view.cssSize();
    const w = Math.max(1, Math.round(width / HEAT_PIXEL));
    const h = Math.max(1, Math.round(height / HEAT_PIXEL));
    const gen = ++this.heatGen;
    this.heatPanel.setStatus(`Tracing ${(w * h).toLocaleString('en-US')} camera rays…`);
    try {
      const request: HeatmapRequest = { width: w, height: h, ...this.view.cameraRays() };
      const result = await this.session.heatmap(request);
      if (gen !== this.heatGen || this.mode !== 'heatmap') return;
      this.heatPanel.setStatus('');
      this.showHeat(result, this.heatPanel.metric.value as HeatmapMetric, request);
    } catch (err) {
      const m = err instanceof Error ? err.message : String(err);
      if (m !== SUPERSEDED && m !== CANCELLED) this.heatPanel.setStatus(`The heatmap failed: ${m}`);
    }
  }

  private showHeat(result: HeatmapResult, metric: HeatmapMetric, request: HeatmapRequest): void {
    const counts = metric === 'boxTests' ? result.boxTests : result.triangleTests;
    let max = 0;
    for (let k = 0; k < counts.length; k++) if (counts[k] > max) max = counts[k];
    // Pixels whose ray only tested the root box and missed it read as "nothing here".
    const shown = metric === 'boxTests' ? counts.map((c) => (c <= 1 ? 0 : c)) : counts;
    const rgba = new Uint8ClampedArray(result.width * result.height * 4);
    paintCounts(shown, max, rgba);
    this.heat = { result, metric, max, request };
    this.view.setHeatmap({ width: result.width, height: result.height, rgba });
    this.heatPanel.showLegend(metric, max);
    this.heatPanel.showTotals(result.totals);
    this.update();
    document.body.dataset.heatmap = 'ready';
  }

  // ---- drawing the state ----

  private describeStep(k: number): string {
    if (this.mode === 'ray' && this.rayTl && k >= 0)
      return describeTraversalEvent(this.rayTl.event(k) as TraversalEvent);
    if (this.mode === 'build' && this.build && k >= 0)
      return describeBuildEvent(this.build.timeline.event(k) as BuildEvent);
    return 'start';
  }

  private boxOverlay(node: number, color: number, opacity: number, dashed: boolean): OverlayBox | null {
    if (!this.boxes || !this.topo || node < 0 || node >= this.topo.nodeCount) return null;
    return { bounds: this.boxes.bounds, offset: this.topo.boxOf[node] * 6, color, opacity, dashed };
  }

  /** Top centre of a node's box: where its label goes. */
  private labelPoint(node: number): Vec3 {
    const b = this.boxes!.bounds;
    const o = this.topo!.boxOf[node] * 6;
    return [(b[o] + b[o + 3]) / 2, b[o + 4], (b[o + 2] + b[o + 5]) / 2];
  }

  /** Redraws everything from the state (called on every step, mode change, hover or selection). */
  update(): void {
    const overlay: OverlayBox[] = [];
    const labels: ViewLabel[] = [];
    this.marks.fill(0);
    let current = -1;
    if (this.mode === 'ray') current = this.updateRay(overlay, labels);
    else {
      this.view.ray.setRayVisible(false);
      this.view.setBoxesDimmed(false);
    }
    if (this.mode === 'build') current = this.updateBuild(overlay, labels);
    else this.view.ray.setSplitPlane(null);
    if (this.mode === 'heatmap') this.narration.textContent = this.heatNarration();

    // Hover and selection, the same in every mode.
    for (const [node, opacity] of [
      [this.selectedNode, 1],
      [this.hoveredNode, 1],
    ] as const) {
      const o = this.boxOverlay(node, SELECT_COLOR, opacity, false);
      if (o) {
        overlay.push(o);
        labels.push({ position: this.labelPoint(node), text: `node ${node}`, kind: 'info' });
      }
    }
    this.view.setOverlay(overlay);
    this.view.setLabels(labels);
    this.tree.setMarks(this.marks, current);
    this.selectionInfo.textContent = this.selectionText();
  }

  private heatNarration(): string {
    if (!this.heat)
      return 'Each pixel is one camera ray, coloured by how many tests it cost. Turn the camera to see another view.';
    const t = this.heat.result.totals;
    return `One ray per pixel: ${(t.boxTests / Math.max(1, t.rays)).toFixed(1)} box tests and ${(
      t.triangleTests / Math.max(1, t.rays)
    ).toFixed(1)} triangle tests per ray on average, against ${t.triangles.toLocaleString('en-US')} for brute force.`;
  }

  private selectionText(): string {
    const node = this.selectedNode >= 0 ? this.selectedNode : this.hoveredNode;
    const topo = this.topo;
    if (!topo || node < 0 || node >= topo.nodeCount) return '';
    const leaf = topo.left[node] < 0;
    const verb = this.selectedNode >= 0 ? 'Selected' : 'Hovered';
    return `${verb}: node ${node}, depth ${topo.depth[node]}, ${leaf ? 'leaf' : `inner, ${topo.leafCount[node]} leaves below`}`;
  }

  /** Marks a pruned node and its whole subtree (depth-first: the subtree is the id range node .. node + size - 1). */
  private markPruned(node: number, mark: number): void {
    const topo = this.topo!;
    const end = node + 2 * topo.leafCount[node] - 1;
    this.marks.fill(MARK_SKIPPED, node + 1, Math.min(end, this.marks.length));
    this.marks[node] = mark;
  }

  private updateRay(overlay: OverlayBox[], labels: ViewLabel[]): number {
    const ray = this.ray;
    const layer = this.view.ray;
    if (!ray || !this.topo || !this.boxes) {
      layer.setRayVisible(false);
      this.view.setBoxesDimmed(false);
      this.trace.clear();
      this.narration.textContent = this.boxes
        ? 'Press “Cast a ray”, or click the mesh, to send a ray into the tree and watch which boxes it tests.'
        : '';
      return -1;
    }
    layer.setRayVisible(true);
    this.view.setBoxesDimmed(true);
    const tFar = this.farT(ray);
    const tl = this.rayTl;
    const s: RayStepState | null = tl ? tl.state() : null;
    const origin: Vec3 = [ray.ox, ray.oy, ray.oz];
    const dir: Vec3 = [ray.dx, ray.dy, ray.dz];
    const bestT = s?.best ? s.best.t : null;
    layer.setRay(origin, dir, bestT ?? tFar, tFar);
    if (!s || !tl) {
      layer.setMarks([], []);
      layer.setHit(null);
      layer.setTriangles([]);
      this.trace.clear();
      this.narration.textContent = 'Recording the traversal…';
      return -1;
    }
    const topo = this.topo;
    const event = tl.cursor >= 0 ? (tl.event(tl.cursor) as TraversalEvent) : null;
    // Tree marks: visited, on the stack, pruned (with their subtrees).
    for (const n of s.visited) this.marks[n] = MARK_VISITED;
    for (const n of s.stack) this.marks[n] = MARK_STACK;
    for (const p of s.pruned) this.markPruned(p.node, p.reason === 'missed' ? MARK_PRUNED_MISSED : MARK_PRUNED_BEYOND);

    // 3D: faded pruned boxes, visited boxes, the current node, and the child boxes under test.
    for (const p of s.pruned) {
      const o = this.boxOverlay(p.node, p.reason === 'missed' ? PRUNED_COLOR : BEYOND_COLOR, 0.3, true);
      if (o) overlay.push(o);
    }
    for (const n of s.visited) {
      if (n === s.currentNode) continue;
      const o = this.boxOverlay(n, VISITED_COLOR, 0.35, false);
      if (o) overlay.push(o);
    }
    // The tests of the current node's children (or of the root, before anything is entered) flash.
    const testParent = s.currentNode >= 0 ? s.currentNode : s.done ? -2 : -1;
    for (let i = s.boxes.length - 1; i >= 0; i--) {
      const b = s.boxes[i];
      if (topo.parent[b.node] !== testParent || (testParent === -1 && b.node !== 0)) break;
      const o = this.boxOverlay(b.node, b.hit ? HIT_COLOR : MISS_COLOR, 1, !b.hit);
      if (o) overlay.push(o);
      // A missed box that is pruned at this very step gets the prune label instead.
      if (event && event.kind === 'pruned' && event.node === b.node) continue;
      labels.push({
        position: this.labelPoint(b.node),
        text: b.hit ? '✓ hit' : '✗ miss',
        kind: b.hit ? 'hit' : 'miss',
      });
    }
    // The newest prune (this step, or since the current node was entered) gets its label.
    if (event && event.kind === 'pruned') {
      const o = this.boxOverlay(event.node, event.reason === 'missed' ? MISS_COLOR : BEYOND_COLOR, 0.9, true);
      if (o) overlay.push(o);
      labels.push({
        position: this.labelPoint(event.node),
        text: prunedLabel(event.trianglesSkipped, event.reason),
        kind: event.reason === 'missed' ? 'pruned' : 'beyond',
      });
    }
    if (s.currentNode >= 0) {
      const o = this.boxOverlay(s.currentNode, CURRENT_COLOR, 1, false);
      if (o) overlay.push(o);
      if (topo.left[s.currentNode] < 0 && event?.kind === 'leaf-entered') {
        labels.push({
          position: this.labelPoint(s.currentNode),
          text: `leaf: ${event.count} triangles to test`,
          kind: 'info',
        });
      }
    }
    if (event && event.kind === 'popped') {
      const o = this.boxOverlay(event.node, HIT_COLOR, 1, false);
      if (o) overlay.push(o);
      labels.push({ position: this.labelPoint(event.node), text: 'popped from the stack', kind: 'hit' });
    }
    // The triangle just tested, at its centre: bunny triangles are too small to see lit up on their own.
    if (event && event.kind === 'triangle-tested') {
      labels.push({
        position: layer.triangleCentre(event.prim),
        text: event.hit ? `✓ triangle ${event.prim} hit` : `✗ triangle ${event.prim} missed`,
        kind: event.hit ? 'hit' : 'miss',
      });
    }

    // Entry and exit marks of every box the ray entered, the triangles tested, the closest hit.
    const enter: number[] = [];
    const exit: number[] = [];
    for (const b of s.boxes) {
      if (!b.hit) continue;
      enter.push(Math.max(0, b.tEnter));
      if (Number.isFinite(b.tExit)) exit.push(b.tExit);
    }
    layer.setMarks(enter, exit);
    const bestPrim = s.best ? s.best.prim : -1;
    layer.setTriangles(s.tested.map((t) => ({ prim: t.prim, hit: t.hit, best: t.hit && t.prim === bestPrim })));
    layer.setHit(bestT);
    if (s.best) {
      const p = layer.pointAt(s.best.t);
      labels.push({
        position: [p.x, p.y, p.z],
        text: `${s.done ? 'closest hit' : 'best so far'}: triangle ${s.best.prim}`,
        kind: 'hitpoint',
      });
    }
    this.trace.show(s, tl.result.recorded, this.triangles, (n) => topo.depth[n]);
    let text = event
      ? describeTraversalEvent(event)
      : `A ray from (${ray.ox.toFixed(2)}, ${ray.oy.toFixed(2)}, ${ray.oz.toFixed(2)}): ${tl.length} steps recorded. Press Play, or → to step through it.`;
    if (event && event.kind === 'done' && this.triangles > 0) {
      const skipped = s.counters.trianglesSkipped;
      text += ` ${skipped.toLocaleString('en-US')} of the ${this.triangles.toLocaleString('en-US')} triangles (${(
        (100 * skipped) /
        this.triangles
      ).toFixed(1)}%) were skipped without a test.`;
    }
    this.narration.textContent = text;
    return s.currentNode;
  }

  /** Where the drawn ray ends: where it leaves a sphere a bit larger than the scene (or 3 radii out). */
  private farT(ray: WireRay): number {
    const c = this.view.center;
    const R = this.view.radius * 1.25;
    const ox = ray.ox - c[0];
    const oy = ray.oy - c[1];
    const oz = ray.oz - c[2];
    const a = ray.dx * ray.dx + ray.dy * ray.dy + ray.dz * ray.dz;
    const b = ox * ray.dx + oy * ray.dy + oz * ray.dz;
    const cc = ox * ox + oy * oy + oz * oz - R * R;
    const disc = b * b - a * cc;
    if (disc <= 0) return (Math.hypot(ox, oy, oz) + R) / Math.sqrt(a);
    const t = (-b + Math.sqrt(disc)) / a;
    return t > 0 ? t : 3 * this.view.radius;
  }

  private updateBuild(overlay: OverlayBox[], labels: ViewLabel[]): number {
    const b = this.build;
    const layer = this.view.ray;
    if (!b || !this.topo) {
      layer.setSplitPlane(null);
      this.buildPanel.clear();
      this.narration.textContent =
        'Press “Watch the build” to record how the tree is built: which node is split, where, and why.';
      return -1;
    }
    const tl = b.timeline;
    const s = tl.state();
    // Nodes created so far are drawn (box lines filter); the others are marked absent in the tree view.
    const nodes = tl.nodesUpTo(s.step);
    const mask = this.createdMask!;
    mask.fill(0);
    for (let k = 0; k < s.nodesCreated; k++) {
      const id = nodes.id(k);
      if (id < mask.length) mask[id] = 1;
    }
    for (let n = 0; n < this.marks.length; n++) if (mask[n] === 0) this.marks[n] = MARK_ABSENT;
    this.applyBoxFilter();
    const split = tl.lastSplitOf(s);
    if (split && split.node < this.topo.nodeCount) {
      const order = nodes.orderOf(split.node);
      layer.setSplitPlane({
        bounds: nodes.bounds(order),
        axis: split.axis,
        position: split.position,
      });
      const o = this.boxOverlay(split.node, SPLIT_NODE_COLOR, 0.9, false);
      if (o) overlay.push(o);
    } else layer.setSplitPlane(null);
    if (s.currentNode >= 0 && s.currentNode < this.topo.nodeCount) {
      const o = this.boxOverlay(s.currentNode, CURRENT_COLOR, 1, false);
      if (o) overlay.push(o);
      const order = nodes.orderOf(s.currentNode);
      labels.push({
        position: this.labelPoint(s.currentNode),
        text: `node ${s.currentNode}: ${nodes.primCount(order).toLocaleString('en-US')} triangles`,
        kind: 'info',
      });
    }
    this.buildPanel.show(s, tl);
    this.narration.textContent =
      tl.cursor >= 0
        ? describeBuildEvent(tl.event(tl.cursor) as BuildEvent)
        : `The ${b.strategy} build: ${tl.length.toLocaleString('en-US')} steps recorded. Press Play, or → to watch it step by step.`;
    return s.currentNode;
  }

  /** For the tests (window.__bvhlab.app()). */
  snapshot(): VisualizerSnapshot {
    const tl = this.mode === 'ray' ? this.rayTl : this.mode === 'build' ? (this.build?.timeline ?? null) : null;
    return {
      mode: this.mode,
      cursor: tl ? tl.cursor : -1,
      length: tl ? tl.length : 0,
      playing: this.player.playing,
      hoveredNode: this.hoveredNode,
      selectedNode: this.selectedNode,
      ray: this.ray,
      recorded: this.rayTl !== null,
      heatmap: this.heat
        ? {
            width: this.heat.result.width,
            height: this.heat.result.height,
            max: this.heat.max,
            metric: this.heat.metric,
            request: this.heat.request,
          }
        : null,
    };
  }

  /** Screen rectangle (CSS px in the canvas) covering a node's box, for pixel checks in the tests. */
  boxScreenRect(node: number): [number, number, number, number] | null {
    if (!this.boxes || !this.topo || node < 0 || node >= this.topo.nodeCount) return null;
    const b = this.boxes.bounds;
    const o = this.topo.boxOf[node] * 6;
    let r: [number, number, number, number] | null = null;
    for (let c = 0; c < 8; c++) {
      const p = this.view.project([b[o + (c & 1 ? 3 : 0)], b[o + (c & 2 ? 4 : 1)], b[o + (c & 4 ? 5 : 2)]]);
      if (!p) continue;
      r = r
        ? [Math.min(r[0], p[0]), Math.min(r[1], p[1]), Math.max(r[2], p[0]), Math.max(r[3], p[1])]
        : [p[0], p[1], p[0], p[1]];
    }
    return r;
  }
}
