/**
 * The query modes: "Collision", "Culling" and "Nearest point", each offered only by scenes that declare its effect
 * (src/scenes/registry.ts: collide-bunnies, cull-frustum, nearest-probe). Like the motion mode, a controller here is
 * the page's light hook into the effects framework: for such a scene it imports the runner and the effect's module
 * (src/effects/collision, culling, nearest) and gives it the view and a panel slot; for any other scene it imports
 * and runs nothing.
 *
 * It is also the glue between the one app state and the effect: `frame` (the time on the scene's path) and `probe`
 * (the point the learner placed: dragged in the view, or typed in the point inputs) say which query is shown. While
 * paused, each change records that query in the effect worker and hands its timeline to the player, so the query
 * steps forwards and back like a ray; Play moves along the path (live frames, no recording); Pause writes the frame
 * reached into the state, which records it. A lesson or a link sets `frame`, `probe` and `step` like any state.
 */
import type { SceneEffect } from '../../scenes/registry';
import type { EffectRunner } from '../../effects/runner';
import type { QueryEffectView } from '../../effects/query/query-view';
import type { AppState } from '../../app/state';
import { el } from '../dom';
import { registerMode, type DrawFrame, type ModeContext, type ModeController, type ShownTree } from './registry';

type Vec3 = [number, number, number];

const INTRO: Record<string, string> = {
  collision:
    'Mesh B passes through mesh A. Pause to see one query: box pairs tested, split and pruned, down to the triangle pairs that touch.',
  culling:
    'A second camera looks at the mesh; its frustum is drawn. Pause to step through the culling: boxes accepted, rejected or opened.',
  nearest:
    'Drag the white probe (or type its position). Step through the search: the radius shrinks, and boxes beyond it are pruned.',
};

class QueryMode implements ModeController {
  readonly section: HTMLElement;
  private runner: EffectRunner | null = null;
  private positions: Float32Array | null = null;
  private loading = 0;
  private readonly inputs: HTMLInputElement[];
  private readonly legend: HTMLElement;
  private readonly status: HTMLElement;
  private lastTimeline: unknown = null;
  /** ensureTimeline() calls waiting for the frame asked for. */
  private readonly waiters: (() => void)[] = [];

  constructor(
    private readonly ctx: ModeContext,
    private readonly effect: SceneEffect,
    title: string,
  ) {
    this.section = el('section', { class: 'query-section', 'data-testid': `${effect}-section` });
    this.section.append(el('h2', {}, title), el('p', { class: 'query-intro' }, INTRO[effect] ?? ''));
    const box = el('fieldset', { class: 'query-point', 'data-testid': 'query-point' });
    this.legend = el('legend', {}, 'Point');
    box.append(this.legend);
    this.inputs = ['x', 'y', 'z'].map((axis) => {
      const id = `query-${effect}-${axis}`;
      const input = el('input', { type: 'number', step: 'any', id, 'data-testid': `query-point-${axis}` });
      const label = el('label', { for: id }, axis);
      input.addEventListener('keydown', (e) => {
        if (e.key === 'Enter') this.placeTyped();
      });
      box.append(label, input);
      return input;
    });
    const place = el('button', { type: 'button', 'data-testid': 'query-place' }, 'Place');
    place.addEventListener('click', () => this.placeTyped());
    const follow = el('button', { type: 'button', 'data-testid': 'query-follow' }, 'Back on the path');
    follow.addEventListener('click', () => this.ctx.store.set({ probe: null }));
    this.status = el('p', { class: 'query-status', role: 'status', 'data-testid': 'query-status' });
    box.append(place, follow, this.status);
    this.section.append(box);
  }

  private view(): QueryEffectView | null {
    return (this.runner?.view as QueryEffectView | undefined) ?? null;
  }

  private placeTyped(): void {
    const v = this.inputs.map((i) => Number(i.value));
    const bad = v.findIndex((x, k) => this.inputs[k].value.trim() === '' || !Number.isFinite(x));
    if (bad >= 0) {
      this.status.textContent = `${'xyz'[bad]}: "${this.inputs[bad].value}" is not a finite number; the point stays where it was.`;
      return;
    }
    this.status.textContent = '';
    this.ctx.store.set({ probe: v as Vec3, motionPlaying: false });
  }

  sceneReady(tree: ShownTree): void {
    if (this.positions === tree.positions) return;
    this.stop();
    this.positions = tree.positions;
    if (!tree.effects.has(this.effect)) return;
    const token = ++this.loading;
    const slot = el('div', { class: 'effect-slot' });
    this.section.append(slot);
    const start = import('../../effects/runner').then(({ EffectRunner }) =>
      EffectRunner.start(this.effect, {
        sceneId: this.ctx.store.get().scene,
        store: this.ctx.store,
        view: this.ctx.view,
        viewElement: this.ctx.view.canvas,
        slot,
        positions: tree.positions,
        indices: tree.indices,
        changed: () => this.changed(),
        replaceTree: (boxes, stats) => this.ctx.replaceTree(boxes, stats),
      }),
    );
    this.ctx.work.track(
      start.then((r) => {
        if (token !== this.loading) {
          r.dispose();
          return;
        }
        this.runner = r;
        const v = this.view();
        if (v) {
          this.legend.textContent = v.pointName;
          this.ctx.view.setEffectHandle({ object: v.handle, onDrag: (p, final) => this.dragged(p, final) });
        }
        return this.ensureTimeline();
      }),
    );
  }

  private dragged(p: Vec3, final: boolean): void {
    const r = this.runner;
    if (!r) return;
    const s = this.ctx.store.get();
    if (!final) {
      if (s.motionPlaying) this.ctx.store.set({ motionPlaying: false });
      r.preview({ ...s, probe: p });
      return;
    }
    const probe = p.map((x) => Number(x.toPrecision(6))) as Vec3;
    if (s.probe && s.probe.every((x, i) => x === probe[i])) r.refresh();
    else this.ctx.store.set({ probe, motionPlaying: false });
  }

  /** A frame was drawn: the point inputs follow it, and a new (or dropped) recording goes to the player. */
  private changed(): void {
    const v = this.view();
    const p = v?.point();
    if (p && !this.inputs.some((i) => i === document.activeElement)) {
      this.inputs.forEach((input, k) => (input.value = String(Number(p[k].toPrecision(6)))));
    }
    const tl = this.timeline();
    if (tl !== this.lastTimeline) {
      this.lastTimeline = tl;
      // About 20 s for the whole query, within the player's speeds (as for a ray).
      if (tl) this.ctx.player.setSpeed(Math.max(4, Math.min(64, tl.length / 20)));
      this.ctx.timelineChanged();
    }
    if (this.runner && !this.runner.busy) for (const w of this.waiters.splice(0)) w();
    if (this.ctx.active()) this.ctx.redraw();
  }

  stateChanged(s: Readonly<AppState>, prev: Readonly<AppState>): void {
    // Play follows the path: a placed point gives way to it.
    if (s.motionPlaying && !prev.motionPlaying && s.probe !== null && this.runner) {
      this.ctx.store.set({ probe: null });
      return;
    }
    this.runner?.stateChanged(s, prev);
  }

  private stop(): void {
    this.loading++;
    if (this.runner) {
      this.ctx.view.setEffectHandle(null);
      this.ctx.view.setBoxesDimmed(false);
    }
    this.runner?.dispose();
    this.runner = null;
    this.lastTimeline = null;
    for (const w of this.waiters.splice(0)) w();
    this.section.querySelectorAll('.effect-slot').forEach((e) => e.remove());
  }

  timeline() {
    const r = this.runner;
    if (!r || r.playing) return null;
    return this.view()?.timeline() ?? null;
  }

  /** Resolves once the frame asked for is drawn (with its recording, when paused). */
  ensureTimeline(): Promise<void> {
    const r = this.runner;
    if (!r || !r.busy) return Promise.resolve();
    return new Promise((resolve) => this.waiters.push(resolve));
  }

  leave(): void {
    if (this.runner && this.ctx.store.get().motionPlaying) this.ctx.store.set({ motionPlaying: false });
  }

  describeStep(k: number): string {
    return this.view()?.describeStep(k) ?? 'start';
  }

  draw(f: DrawFrame): number {
    const v = this.view();
    if (!v) {
      f.narration = this.runner?.narration() || 'Loading the query…';
      return -1;
    }
    const error = this.runner?.narration();
    // The tree's own boxes fade while a recorded query is stepped, so its highlights stand out.
    this.ctx.view.setBoxesDimmed(this.timeline() !== null);
    const node = v.draw(f);
    if (error) f.narration = error;
    return node;
  }

  snapshot(): Record<string, unknown> {
    if (!this.runner) return {};
    return { query: this.runner.snapshot() };
  }
}

for (const [id, label, effect, order] of [
  ['collide', 'Collision', 'collision', 6],
  ['cull', 'Culling', 'culling', 7],
  ['nearest', 'Nearest point', 'nearest', 8],
] as const) {
  registerMode({ id, label, order, needs: effect, create: (ctx) => new QueryMode(ctx, effect, label) });
}
