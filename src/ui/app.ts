/**
 * The page shell of the visualizer: lays out the stage (3D view, narration, player, tree view) beside the panel,
 * makes the mode switch from the registered modes (src/ui/modes/registry.ts), and draws the app state: the active
 * mode's controller draws its part (overlays, labels, tree marks, narration), the shell adds hover and selection,
 * the box filter (depths, leaves only, the mode's mask) and the camera. It knows no mode by name.
 *
 * Data flows one way: the app state (src/app/state.ts) -> this shell and the mode controllers -> view, tree view,
 * panels; user input -> store.set(). The scene loader (scene-loader.ts) calls sceneReady() after each load.
 */
import { LAST_STEP, type AppState, type StateStore } from '../app/state';
import type { Session } from '../app/session';
import type { WorkTracker } from '../app/work';
import type { SceneEffect } from '../scenes/registry';
import type { OverlayBox } from '../view/overlay-boxes';
import { HIGHLIGHT_COLOR, SELECT_COLOR } from '../view/palette';
import type { Vec3 } from '../view/ray-layer';
import type { SceneView, ViewLabel } from '../view/scene-view';
import { topologyOf } from '../view/tree-topology';
import type { BoxSet, TreeStats, WireRay } from '../worker/protocol';
import { Announcer, HAND_GAP_MS, PLAYING_GAP_MS } from './announcer';
import { el, isEditing } from './dom';
import { KeysDialog } from './keys-dialog';
import { legendEntries, ViewLegend } from './legend';
import type { HeatmapMetric } from './heatmap-panel';
import type { HeatmapRequest } from '../core/heatmap';
import type { DrawFrame, ModeController, ShownTree } from './modes/registry';
import { registeredModes } from './modes/registry';
import type { Panel } from './panel';
import { Player } from './player';
import { TreeView } from './tree-view';

export type { Mode } from '../app/state';

export interface VisualizerParts {
  /** #app: the page grid. */
  root: HTMLElement;
  header: HTMLElement;
  /** The element the SceneView draws into. */
  viewEl: HTMLElement;
  view: SceneView;
  panel: Panel;
  session: Session;
  store: StateStore;
  work: WorkTracker;
}

/** What the tests read through window.__bvhlab.app(). */
export interface VisualizerSnapshot {
  mode: string;
  cursor: number;
  length: number;
  playing: boolean;
  hoveredNode: number;
  selectedNode: number;
  ray: WireRay | null;
  recorded: boolean;
  heatmap: { width: number; height: number; max: number; metric: HeatmapMetric; request: HeatmapRequest } | null;
}

/** The one-column layout's media query (style.css, "Layouts"). */
const ONE_COLUMN = '(max-width: 899px) and (min-height: 561px)';

const sameVec = (a: readonly number[], b: readonly number[]) => a.every((x, i) => x === b[i]);
/** Camera coordinates kept in the state (and links) to 6 significant digits. */
const round6 = (v: number) => Number(v.toPrecision(6));

export class Visualizer {
  readonly player: Player;
  readonly tree: TreeView;
  /** Messages about the link (bad parameters) and the state (a clamped step), above the view. */
  readonly notices: HTMLElement;
  private readonly noticeList: HTMLElement;
  private readonly view: SceneView;
  private readonly panel: Panel;
  private readonly store: StateStore;
  private readonly narration: HTMLElement;
  /** Why a mode is not offered on this scene (the modes it hides say so here). */
  private readonly modesNote: HTMLElement;
  /** What a screen reader hears (announcer.ts): steps by hand, pauses, and at most one sentence a second in play. */
  readonly announcer = new Announcer(
    el('div', { class: 'sr-only', role: 'status', 'aria-live': 'polite', 'data-testid': 'announcer' }),
  );
  /** The view's state in words (describe()), for the canvas's description and the D key. */
  private readonly viewText: HTMLElement;
  readonly keys = new KeysDialog();
  /** The key to the 3D view, made from what it draws each frame (legend.ts). */
  readonly legend = new ViewLegend();
  private readonly selectionInfo: HTMLElement;
  private readonly modes = new Map<
    string,
    { controller: ModeController; input: HTMLInputElement; needs: SceneEffect | null }
  >();
  private shown: ShownTree | null = null;
  private marks = new Uint8Array(0);
  private hoveredNode = -1;
  private activeId = '';
  /** The camera as the page last put it (framing or the state's camera), to tell a real move from a click. */
  private cameraAtRest: { position: Vec3; target: Vec3 } | null = null;

  constructor(parts: VisualizerParts) {
    this.view = parts.view;
    this.panel = parts.panel;
    this.store = parts.store;
    const store = parts.store;

    // Not a live region: it changes on every step; the announcer says what matters.
    // Focusable: a long sentence scrolls inside its two lines, and the keyboard must be able to scroll it.
    this.narration = el('p', { class: 'narration', id: 'view-narration', tabindex: '0', 'data-testid': 'narration' });
    this.viewText = el('div', { class: 'sr-only', id: 'view-text', 'data-testid': 'view-text' });
    this.notices = el('div', { class: 'notices', role: 'alert', 'data-testid': 'notices' });
    this.noticeList = el('ul');
    this.notices.append(this.noticeList);
    this.notices.hidden = true;
    this.player = new Player({
      onSeek: (k, cause) => {
        store.set({ step: k });
        // store.set drew the step (update()): its narration is the sentence to announce.
        if (cause === 'hand') this.announcer.soon(this.narration.textContent ?? '', HAND_GAP_MS);
        else if (cause === 'play') this.announcer.soon(this.narration.textContent ?? '', PLAYING_GAP_MS);
      },
      onPlayingChange: (playing) => {
        if (playing) this.announcer.soon('Playing.', PLAYING_GAP_MS);
        else this.announcer.say(`Paused. ${this.narration.textContent ?? ''}`);
      },
      describe: (k) => this.active()?.describeStep?.(k) ?? 'start',
    });
    this.tree = new TreeView({
      onHover: (node) => {
        this.hoveredNode = node;
        this.update();
      },
      onSelect: (node) => store.set({ selected: node }),
    });
    this.selectionInfo = el('span', { class: 'selection-info', 'data-testid': 'selection-info' });
    this.tree.root.querySelector('.tree-head')?.append(this.selectionInfo);

    // Landmarks: the stage is the page's <main> (notices, the 3D view region, the narration, the player region,
    // the tree view region); the panel is the complementary landmark beside it.
    const stage = el('main', { class: 'stage' });
    stage.append(
      this.notices,
      parts.viewEl,
      this.narration,
      this.player.root,
      this.tree.root,
      this.announcer.root,
      this.viewText,
      this.keys.root,
    );
    parts.view.canvas.setAttribute('aria-describedby', 'view-text');
    parts.viewEl.append(this.viewTools());
    parts.root.replaceChildren(parts.header, stage, parts.panel.root);
    // In one column the panel (the mode's controls) comes right after the player and the tree view goes last.
    const oneColumn = matchMedia(ONE_COLUMN);
    const placeTree = () => {
      if (oneColumn.matches) parts.root.append(this.tree.root);
      else stage.append(this.tree.root);
    };
    placeTree();
    oneColumn.addEventListener('change', placeTree);

    // The mode switch: one radio per registered mode (native keyboard behaviour), each with its panel section.
    const modes = el('fieldset', { class: 'modes' });
    modes.append(el('legend', {}, 'Mode'));
    parts.panel.modeSlot.append(modes);
    this.modesNote = el('p', { class: 'modes-note', 'data-testid': 'modes-unavailable' });
    this.modesNote.hidden = true;
    const ctx = {
      store,
      view: parts.view,
      panel: parts.panel,
      session: parts.session,
      player: this.player,
      work: parts.work,
      tree: () => this.shown,
      replaceTree: (boxes: BoxSet, stats: TreeStats) => this.replaceTree(boxes, stats),
      redraw: () => this.update(),
    };
    for (const reg of registeredModes()) {
      const m = reg.id;
      const input = el('input', { type: 'radio', name: 'mode', value: m, id: `mode-${m}`, 'data-testid': `mode-${m}` });
      input.addEventListener('change', () => input.checked && store.set({ mode: m }));
      const label = el('label', { for: `mode-${m}` });
      label.append(input, ` ${reg.label}`);
      modes.append(label);
      const controller = reg.create({
        ...ctx,
        active: () => this.activeId === m,
        timelineChanged: (opts) => this.activeId === m && this.attachTimeline(opts?.autoplay ?? false),
      });
      if (controller.section) parts.panel.modeSlot.append(controller.section);
      this.modes.set(m, { controller, input, needs: reg.needs ?? null });
    }
    modes.append(this.modesNote);
    parts.panel.modeSlot.after(this.legend.root);
    this.legend.root.append(el('h2', {}, 'Key to the tree view'), this.tree.key);

    this.view.setIntents({
      onHoverBox: (box) => {
        this.hoveredNode = box >= 0 && this.shown ? this.shown.boxes.nodeIds[box] : -1;
        this.tree.setHovered(this.hoveredNode);
        this.update();
      },
      onSelectBox: (box) => this.tree.select(box >= 0 && this.shown ? this.shown.boxes.nodeIds[box] : -1),
    });
    // The camera is state once the user moves it (a link then reproduces it); the page's own moves are not.
    this.view.onCameraGesture(() => {
      const c = this.view.getCamera();
      const rest = this.cameraAtRest;
      // A click is a gesture too: only a camera that really moved becomes state.
      if (rest && sameVec(rest.position, c.position) && sameVec(rest.target, c.target)) return;
      store.set({ camera: { position: c.position.map(round6) as Vec3, target: c.target.map(round6) as Vec3 } });
      this.cameraAtRest = this.view.getCamera();
    });

    window.addEventListener('keydown', (e) => {
      if (e.defaultPrevented || isEditing(e.target, e.key) || this.keys.open) return;
      if (e.key === '?' && !e.ctrlKey && !e.metaKey && !e.altKey) {
        this.keys.show();
        e.preventDefault();
      } else if ((e.key === 'd' || e.key === 'D') && !e.ctrlKey && !e.metaKey && !e.altKey) {
        this.announcer.say(this.describe());
        e.preventDefault();
      } else if (this.player.handleKey(e)) e.preventDefault();
    });
    store.subscribe((s, prev) => this.stateChanged(s, prev));
    this.activate(store.get().mode);
    this.update();
  }

  /** The view's corner buttons: the list of keys, and the view described in words. */
  private viewTools(): HTMLElement {
    const tools = el('div', { class: 'view-tools' });
    const keys = el('button', { type: 'button', 'data-testid': 'keys-open', 'aria-keyshortcuts': '?' }, 'Keys ?');
    keys.title = 'Every key the page answers to (?)';
    keys.addEventListener('click', () => this.keys.show());
    const describe = el(
      'button',
      { type: 'button', 'data-testid': 'describe-view', 'aria-keyshortcuts': 'D' },
      'Describe',
    );
    describe.title = 'Say what the view shows now, in words (D)';
    describe.addEventListener('click', () => this.announcer.say(this.describe()));
    tools.append(keys, describe);
    return tools;
  }

  /** The view's state in words: the mode, the step, what is being tested, the stack and the counts. */
  describe(): string {
    const c = this.active();
    const label = registeredModes().find((r) => r.id === this.activeId)?.label ?? this.activeId;
    const tl = c?.timeline?.() ?? null;
    const parts = [`Mode: ${label}.`];
    if (tl && tl.length > 0) parts.push(`Step ${tl.cursor + 1} of ${tl.length}.`);
    const narration = this.narration.textContent ?? '';
    if (narration) parts.push(narration);
    const extra = c?.describe?.();
    if (extra) parts.push(extra);
    const selection = this.selectionText();
    if (selection) parts.push(`${selection}.`);
    return parts.join(' ');
  }

  // ---- the state ----

  private active(): ModeController | null {
    return this.modes.get(this.activeId)?.controller ?? null;
  }

  /** Whether the scene on screen offers a mode (before any scene: every registered mode). */
  modeAllowed(mode: string): boolean {
    const m = this.modes.get(mode);
    if (!m) return false;
    if (!this.shown) return true;
    if (m.needs && !this.shown.effects.has(m.needs)) return false;
    return !m.controller.allowed || m.controller.allowed(this.shown.effects);
  }

  /** The first mode the scene offers, for a state whose mode it does not. */
  private fallbackMode(): string | null {
    return [...this.modes.keys()].find((m) => this.modeAllowed(m)) ?? null;
  }

  private stateChanged(s: Readonly<AppState>, prev: Readonly<AppState>): void {
    for (const { controller } of this.modes.values()) controller.stateChanged?.(s, prev);
    if (s.mode !== this.activeId) this.activate(s.mode);
    else if (s.step !== prev.step) this.seekTo(s.step);
    if (s.selected !== this.tree.selectedNode && this.shown) this.tree.select(s.selected);
    if (s.camera !== prev.camera) this.applyCamera(s.camera);
    if (s.depth !== prev.depth) this.applyDepth();
    this.update();
  }

  private activate(mode: string): void {
    if (!this.modeAllowed(mode)) {
      const fallback = this.fallbackMode();
      if (fallback && fallback !== mode) {
        this.addNotice(`mode: this scene does not offer “${mode}”; showing “${fallback}”.`);
        this.store.set({ mode: fallback });
        return;
      }
    }
    const old = this.active();
    if (old && this.activeId !== mode) {
      old.leave?.();
      old.clear?.();
    }
    this.activeId = mode;
    for (const [m, { controller, input }] of this.modes) {
      input.checked = m === mode;
      if (controller.section) controller.section.hidden = m !== mode;
    }
    const c = this.active();
    this.player.root.hidden = !c?.timeline;
    // What the last mode said (a recorded build, say) is stale in this one; the tree view shows its root again.
    this.panel.setModeStatus('');
    this.tree.showRoot();
    this.announcer.cancel();
    this.attachTimeline(false);
    c?.enter?.();
  }

  /** Gives the player the active mode's timeline, at the state's step (clamped to the timeline). */
  private attachTimeline(autoplay: boolean): void {
    const tl = this.active()?.timeline?.() ?? null;
    const step = this.store.get().step;
    if (tl && step > tl.length - 1 && step !== LAST_STEP) {
      this.addNotice(
        `step: ${step} is beyond the last step of this timeline (${tl.length - 1}); showing the last step.`,
      );
    }
    this.player.setTimeline(tl, { at: tl ? Math.min(step, tl.length - 1) : -1, autoplay });
    this.update();
    document.body.dispatchEvent(new CustomEvent('bvhlab:timeline'));
  }

  private seekTo(step: number): void {
    const tl = this.active()?.timeline?.();
    if (!tl) return;
    const k = Math.max(-1, Math.min(tl.length - 1, step));
    if (tl.cursor !== k) tl.seek(k);
    this.player.refresh();
    // LAST_STEP ("the last step of whatever timeline is shown") stays in the state: written back as a number it
    // would pin the cursor to the end of a timeline about to be replaced (a lesson step that rebuilds the tree).
    if (k !== step && step !== LAST_STEP) this.store.set({ step: k });
  }

  private applyCamera(cam: AppState['camera']): void {
    if (!this.shown) return;
    if (!cam) this.view.resetCamera();
    else {
      const now = this.view.getCamera();
      if (!sameVec(now.position, cam.position) || !sameVec(now.target, cam.target)) this.view.setCamera(cam);
    }
    this.cameraAtRest = this.view.getCamera();
  }

  /** The state's depth range, clamped to the tree's depth, on the sliders and in the view. */
  private applyDepth(): void {
    if (!this.shown) return;
    const max = this.view.maxDepth;
    const [a, b] = this.store.get().depth;
    const hi = Math.min(b, max);
    const lo = Math.min(a, hi);
    this.panel.setDepthBounds(max, lo, hi);
    this.view.setDepthRange(lo, hi);
  }

  /** Shows messages about the link or the state (each on its own line); an empty list hides them. */
  showNotices(messages: readonly string[]): void {
    this.noticeList.replaceChildren();
    for (const m of messages) this.addNotice(m);
    this.notices.hidden = messages.length === 0;
  }

  addNotice(message: string): void {
    const close = el('button', { type: 'button', class: 'notice-close', 'aria-label': 'Dismiss' }, '×');
    const li = el('li', {}, message);
    li.append(close);
    close.addEventListener('click', () => {
      li.remove();
      this.notices.hidden = this.noticeList.childElementCount === 0;
    });
    this.noticeList.append(li);
    this.notices.hidden = false;
  }

  // ---- the scene ----

  /** A scene (or the user's file) is on screen: every mode drops what belonged to the previous tree. */
  sceneReady(
    ready: {
      boxes: BoxSet;
      stats: TreeStats;
      positions: Float32Array;
      indices: Uint32Array;
      attributes?: { aim: [number, number, number] };
    },
    effects: readonly SceneEffect[] = ['build', 'rays'],
  ): void {
    this.player.setTimeline(null);
    const { boxes, stats, positions, indices } = ready;
    const aim = ready.attributes?.aim;
    this.setTree({ boxes, stats, positions, indices, aim, topo: topologyOf(boxes), effects: new Set(effects) });
    this.modesNote.replaceChildren();
    for (const [m, { input, controller }] of this.modes) {
      const allowed = this.modeAllowed(m);
      input.disabled = !allowed;
      (input.parentElement as HTMLElement).hidden = !allowed;
      const why = allowed ? null : controller.unavailable?.(this.shown!.effects);
      if (why) {
        this.modesNote.append(why.text);
        if (why.href) this.modesNote.append(' ', el('a', { href: why.href }, 'Open it'), ' ');
      }
    }
    this.modesNote.hidden = this.modesNote.childNodes.length === 0;
    const s = this.store.get();
    this.applyDepth();
    this.cameraAtRest = this.view.getCamera();
    if (s.camera) this.applyCamera(s.camera);
    if (s.selected >= 0) this.tree.select(s.selected);
    if (!this.modeAllowed(s.mode)) this.activate(s.mode);
    else this.attachTimeline(false);
    document.body.dispatchEvent(new CustomEvent('bvhlab:scene'));
  }

  private setTree(tree: ShownTree): void {
    this.shown = tree;
    this.tree.setTopology(tree.topo);
    this.marks = new Uint8Array(tree.topo.nodeCount);
    this.hoveredNode = -1;
    for (const { controller } of this.modes.values()) controller.sceneReady?.(tree);
  }

  /** A committed build replaced the tree over the same mesh. */
  private replaceTree(boxes: BoxSet, stats: TreeStats): void {
    const old = this.shown;
    if (!old) return;
    this.view.setBoxes(boxes);
    this.panel.setStats(stats);
    this.setTree({ ...old, boxes, stats, topo: topologyOf(boxes) });
    const s = this.store.get();
    if (s.selected >= 0) this.tree.select(s.selected);
  }

  // ---- drawing the state ----

  private applyBoxFilter(): void {
    if (!this.shown) return;
    const [lo, hi] = this.store.get().depth;
    this.view.setBoxFilter({
      minDepth: lo,
      maxDepth: hi,
      leavesOnly: this.store.get().leavesOnly,
      only: this.active()?.boxMask?.() ?? null,
    });
  }

  private boxOverlay(node: number, color: number, opacity: number, dashed: boolean): OverlayBox | null {
    const t = this.shown;
    if (!t || node < 0 || node >= t.topo.nodeCount) return null;
    return { bounds: t.boxes.bounds, offset: t.topo.boxOf[node] * 6, color, opacity, dashed };
  }

  /** Top centre of a node's box: where its label goes. */
  private labelPoint(node: number): Vec3 {
    const t = this.shown!;
    const b = t.boxes.bounds;
    const o = t.topo.boxOf[node] * 6;
    return [(b[o] + b[o + 3]) / 2, b[o + 4], (b[o + 2] + b[o + 5]) / 2];
  }

  /** Redraws everything from the state (called on every change, step, hover or finished recording). */
  update(): void {
    const tree = this.shown;
    if (!tree) return;
    this.marks.fill(0);
    const frame: DrawFrame = {
      overlay: [],
      labels: [],
      marks: this.marks,
      tree,
      narration: '',
      boxOverlay: (n, c, o, d) => this.boxOverlay(n, c, o, d),
      labelPoint: (n) => this.labelPoint(n),
    };
    const c = this.active();
    const current = c ? c.draw(frame) : -1;
    const labels: ViewLabel[] = frame.labels;
    // The state's highlights, then hover and selection: the same in every mode, on top of what the mode drew.
    for (const h of this.store.get().highlight) {
      const o = this.boxOverlay(h.node, HIGHLIGHT_COLOR, 1, false);
      if (!o) continue;
      frame.overlay.push(o);
      labels.push({ position: this.labelPoint(h.node), text: h.label, kind: 'highlight' });
    }
    // Hover and selection, the same in every mode.
    const selected = this.store.get().selected;
    const modeCount = frame.overlay.length;
    // Hovering the selected node draws it (and labels it) once.
    for (const node of this.hoveredNode === selected ? [selected] : [selected, this.hoveredNode]) {
      const o = this.boxOverlay(node, SELECT_COLOR, 1, false);
      if (o) {
        frame.overlay.push(o);
        labels.push({ position: this.labelPoint(node), text: `node ${node}`, kind: 'info' });
      }
    }
    this.applyBoxFilter();
    // One box, one state: a box given two overlays (a prune drawn faded and, this step, strong) keeps the last.
    const selectionBoxes = new Set(frame.overlay.slice(modeCount));
    const last = new Map<number, OverlayBox>();
    for (const o of frame.overlay) {
      last.delete(o.offset);
      last.set(o.offset, o);
    }
    frame.overlay = [...last.values()];
    const modeOverlays = frame.overlay.filter((o) => !selectionBoxes.has(o));
    this.view.setOverlay(frame.overlay);
    this.legend.show(
      legendEntries({
        mode: this.activeId,
        boxes: this.view.boxesDrawn(),
        overlays: modeOverlays,
        ray: this.view.ray.drawn(),
        selection: selectionBoxes.size > 0,
        heatmap: this.view.heatmapShown,
      }),
    );
    this.view.setLabels(labels);
    this.tree.setMarks(this.marks, current);
    this.tree.setHighlighted(this.store.get().highlight.filter((h) => h.node < tree.topo.nodeCount));
    this.narration.textContent = frame.narration;
    this.selectionInfo.textContent = this.selectionText();
    this.viewText.textContent = this.describe();
  }

  private selectionText(): string {
    const selected = this.store.get().selected;
    const node = selected >= 0 ? selected : this.hoveredNode;
    const topo = this.shown?.topo;
    if (!topo || node < 0 || node >= topo.nodeCount) return '';
    const leaf = topo.left[node] < 0;
    const verb = selected >= 0 ? 'Selected' : 'Hovered';
    return `${verb}: node ${node}, depth ${topo.depth[node]}, ${leaf ? 'leaf' : `inner, ${topo.leafCount[node]} leaves below`}`;
  }

  // ---- for the embed API and the tests ----

  /** Makes sure the active mode has its timeline (recording it if needed); resolves with its length (0: none). */
  async ensureTimeline(): Promise<number> {
    const c = this.active();
    await c?.ensureTimeline?.();
    return c?.timeline?.()?.length ?? 0;
  }

  /** The active mode's timeline length (0: none). */
  timelineLength(): number {
    return this.active()?.timeline?.()?.length ?? 0;
  }

  /** Casts a ray as the page's Cast button does (the ray mode's controller, when registered). */
  cast(ray: NonNullable<AppState['ray']>, autoplay: boolean): void {
    const ray0 = this.modes.get('ray')?.controller as { cast?(r: typeof ray, a: boolean): void } | undefined;
    if (ray0?.cast) ray0.cast(ray, autoplay);
    else this.store.set({ mode: 'ray', ray, step: -1 });
  }

  snapshot(): VisualizerSnapshot {
    const tl = this.active()?.timeline?.() ?? null;
    const extra: Record<string, unknown> = {};
    for (const { controller } of this.modes.values()) Object.assign(extra, controller.snapshot?.());
    return {
      ray: null,
      recorded: false,
      heatmap: null,
      ...(extra as Partial<VisualizerSnapshot>),
      mode: this.activeId,
      cursor: tl ? tl.cursor : -1,
      length: tl ? tl.length : 0,
      playing: this.player.playing,
      hoveredNode: this.hoveredNode,
      selectedNode: this.store.get().selected,
    };
  }

  /** Screen rectangle (CSS px in the canvas) covering a node's box, for pixel checks in the tests. */
  boxScreenRect(node: number): [number, number, number, number] | null {
    const t = this.shown;
    if (!t || node < 0 || node >= t.topo.nodeCount) return null;
    const b = t.boxes.bounds;
    const o = t.topo.boxOf[node] * 6;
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
