/**
 * Build mode: the recorded build of the tree on screen, stepped through. The strategy is the app state's
 * `strategy` (the tree on screen is always built with it); "Watch the build" records that build in the worker and
 * commits it, and the state's step says how far the view shows it: the nodes created so far, the split plane and
 * the candidate chart of the node being split. A link or an embed command at a step >= 0 records the build by
 * itself, so the link shows the same step.
 */
import type { BuildEvent } from '../../app/events';
import type { BuildTimeline } from '../../app/build-timeline';
import { withoutCoincidentFallback, type AppState } from '../../app/state';
import type { Strategy } from '../../core/types';
import type { SceneEffect } from '../../scenes/registry';
import { CURRENT_COLOR, SPLIT_NODE_COLOR } from '../../view/palette';
import { BuildPanel } from '../build-panel';
import { describeBuildEvent, STRATEGY_NAMES } from '../narrate';
import { MARK_ABSENT } from '../tree-view';
import type { DrawFrame, ModeContext, ModeController, ShownTree } from './registry';
import { registerMode } from './registry';
import type { WireBuildOptions } from '../../worker/protocol';

export class BuildMode implements ModeController {
  readonly section: HTMLElement;
  private readonly panel: BuildPanel;
  private build: { timeline: BuildTimeline; strategy: Strategy } | null = null;
  private recording: Promise<void> | null = null;
  /** Counts recordings asked for, so only the latest one may ask again (below). */
  private recordings = 0;
  private createdMask: Uint8Array | null = null;

  constructor(private readonly ctx: ModeContext) {
    this.panel = new BuildPanel({ onRecord: () => void (this.recording ? undefined : this.record(true)) });
    this.section = this.panel.root;
    this.panel.strategy.value = ctx.store.get().strategy;
    this.panel.strategy.addEventListener('change', () =>
      ctx.store.set({ strategy: this.panel.strategy.value as Strategy }),
    );
  }

  allowed(effects: ReadonlySet<SceneEffect>): boolean {
    return effects.has('build');
  }

  timeline(): BuildTimeline | null {
    return this.build?.timeline ?? null;
  }

  boxMask(): Uint8Array | null {
    return this.build ? this.createdMask : null;
  }

  sceneReady(): void {
    this.build = null;
    this.createdMask = null;
    this.panel.clear();
    this.maybeRecord(this.ctx.store.get());
  }

  stateChanged(s: Readonly<AppState>, prev: Readonly<AppState>): void {
    if (this.panel.strategy.value !== s.strategy) this.panel.strategy.value = s.strategy;
    if (s.mode !== prev.mode || s.step !== prev.step) this.maybeRecord(s);
  }

  enter(): void {
    this.maybeRecord(this.ctx.store.get());
  }

  /** A state in build mode at a step of a build not recorded yet (a link, an embed command) records it. */
  private maybeRecord(s: Readonly<AppState>): void {
    if (s.mode === 'build' && s.step >= 0 && !this.build && !this.recording && this.ctx.tree()) void this.record(false);
  }

  ensureTimeline(): Promise<void> {
    if (this.build) return Promise.resolve();
    return this.recording ?? this.record(false);
  }

  /** Records the build of the state's strategy and commits it as the scene's tree. */
  private record(autoplay: boolean): Promise<void> {
    const ctx = this.ctx;
    const start = ctx.tree();
    if (!start) return Promise.resolve();
    const s = ctx.store.get();
    const strategy = s.strategy;
    const wantStep = s.step;
    this.build = null;
    ctx.timelineChanged();
    // aria-disabled, not disabled: a disabled button would drop the keyboard focus to the page.
    this.panel.recordButton.setAttribute('aria-disabled', 'true');
    ctx.panel.setModeStatus('Recording the build…');
    const build: WireBuildOptions = { strategy, bins: s.bins, maxLeafSize: s.leafSize };
    if (withoutCoincidentFallback(s)) build.coincidentFallback = false;
    const rec = ctx.session.recordBuild(build, { commit: true });
    const gen = ++this.recordings;
    // The scene's tree can be replaced while this build is recorded: a new strategy or leaf size starts the loader's
    // rebuild, and a click on "Watch the build" right after it records against the tree that rebuild replaces (or
    // is superseded by it in the worker). The recording is then asked for again on the tree now on screen,
    // by the latest recording only; dropping it left "Recording the build…" on screen for good.
    let again = false;
    const job = rec.done
      .then((done) => {
        if (ctx.store.get().strategy !== strategy) {
          if (gen === this.recordings) ctx.panel.setModeStatus('');
          return;
        }
        if (ctx.tree() !== start) {
          again = gen === this.recordings;
          return;
        }
        // The recorded tree is now the scene's tree: the view, the tree view and the stats follow it.
        if (done.boxes) ctx.replaceTree(done.boxes, done.stats);
        const tree = ctx.tree()!;
        this.build = { timeline: rec.timeline, strategy };
        this.createdMask = new Uint8Array(tree.topo.nodeCount);
        ctx.panel.setModeStatus(
          `Recorded the ${STRATEGY_NAMES[strategy]} build: ${rec.timeline.length.toLocaleString('en-US')} steps.`,
        );
        ctx.player.setSpeed(Math.max(8, Math.min(256, rec.timeline.length / 30)));
        // A recording asked for at a step (a link) keeps that step; the button starts from the beginning.
        if (autoplay) ctx.store.set({ step: -1 });
        else if (ctx.store.get().step !== wantStep) ctx.store.set({ step: wantStep });
        ctx.timelineChanged({ autoplay });
      })
      .catch((err: unknown) => {
        const m = err instanceof Error ? err.message : String(err);
        if (m !== 'superseded' && m !== 'cancelled') ctx.panel.setError(`Recording the build failed: ${m}`);
        else if (gen === this.recordings) {
          // Superseded by a load of the scene (a records lane never cancels one): record again if the state still
          // asks for this strategy, or say nothing is being recorded.
          again = ctx.store.get().strategy === strategy && ctx.tree() !== null;
          if (!again) ctx.panel.setModeStatus('');
        }
        if (!again) throw err;
      })
      .finally(() => {
        this.panel.recordButton.removeAttribute('aria-disabled');
        this.recording = null;
        if (again) void this.record(autoplay);
      });
    this.recording = job.catch(() => undefined);
    ctx.work.track(job);
    return this.recording;
  }

  describe(): string {
    const b = this.build;
    if (!b) return '';
    const s = b.timeline.state();
    return `${STRATEGY_NAMES[b.strategy]} build: ${s.nodesCreated.toLocaleString('en-US')} nodes and ${s.leaves.toLocaleString('en-US')} leaves made so far${s.currentNode >= 0 ? `; working on node ${s.currentNode}` : ''}.`;
  }

  describeStep(k: number): string {
    return this.build && k >= 0 ? describeBuildEvent(this.build.timeline.event(k) as BuildEvent) : 'start';
  }

  clear(): void {
    this.ctx.view.ray.setSplitPlane(null);
  }

  draw(f: DrawFrame): number {
    const b = this.build;
    const layer = this.ctx.view.ray;
    const tree: ShownTree = f.tree;
    if (!b) {
      layer.setSplitPlane(null);
      this.panel.clear();
      f.narration = this.recording
        ? 'Recording the build…'
        : 'Press “Watch the build” to record how the tree is built: which node is split, where, and why.';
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
    for (let n = 0; n < f.marks.length; n++) if (mask[n] === 0) f.marks[n] = MARK_ABSENT;
    const split = tl.lastSplitOf(s);
    if (split && split.node < tree.topo.nodeCount) {
      const order = nodes.orderOf(split.node);
      layer.setSplitPlane({ bounds: nodes.bounds(order), axis: split.axis, position: split.position });
      const o = f.boxOverlay(split.node, SPLIT_NODE_COLOR, 0.9, false);
      if (o) f.overlay.push(o);
    } else layer.setSplitPlane(null);
    if (s.currentNode >= 0 && s.currentNode < tree.topo.nodeCount) {
      const o = f.boxOverlay(s.currentNode, CURRENT_COLOR, 1, false);
      if (o) f.overlay.push(o);
      const order = nodes.orderOf(s.currentNode);
      f.labels.push({
        position: f.labelPoint(s.currentNode),
        text: `node ${s.currentNode}: ${nodes.primCount(order).toLocaleString('en-US')} triangles`,
        kind: 'info',
      });
    }
    this.panel.show(s, tl);
    f.narration =
      tl.cursor >= 0
        ? describeBuildEvent(tl.event(tl.cursor) as BuildEvent)
        : `The ${STRATEGY_NAMES[b.strategy]} build: ${tl.length.toLocaleString('en-US')} steps recorded. Press Play, or → to watch it step by step.`;
    return s.currentNode;
  }
}

registerMode({ id: 'build', label: 'The build', needs: 'build', order: 20, create: (ctx) => new BuildMode(ctx) });
