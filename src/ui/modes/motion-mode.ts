/**
 * The "Motion" mode: offered only by scenes that declare a moving effect (src/scenes/registry.ts). This controller is
 * the page's light hook into the effects framework (src/effects/types.ts): when such a scene is on screen it imports
 * the runner (src/effects/runner.ts, and through it the effect's own module) and hands it the panel section and the
 * view; for any other scene it imports nothing and runs nothing.
 */
import type { AppState } from '../../app/state';
import type { SceneEffect } from '../../scenes/registry';
import type { EffectRunner } from '../../effects/runner';
import { el } from '../dom';
import { registerMode, type DrawFrame, type ModeContext, type ModeController, type ShownTree } from './registry';

/**
 * The page's modes for effects with a page module (kept in step with src/effects/registry.ts, which is not imported
 * here: it is light, but this lets a still scene decide without loading anything): one mode per effect.
 */
export class MotionMode implements ModeController {
  readonly section = el('section', { class: 'motion-section', 'data-testid': 'motion-section' });
  protected runner: EffectRunner | null = null;
  private positions: Float32Array | null = null;
  private loading = 0;

  constructor(
    protected readonly ctx: ModeContext,
    private readonly effect: SceneEffect = 'motion',
    title = 'Motion',
  ) {
    this.section.append(el('h2', {}, title));
  }

  sceneReady(tree: ShownTree): void {
    // A rebuilt tree over the same moving mesh (replaceTree) is not a new scene.
    if (this.positions === tree.positions) return;
    this.stop();
    this.positions = tree.positions;
    const effect = this.effect;
    if (!tree.effects.has(effect)) return;
    const token = ++this.loading;
    const slot = el('div', { class: 'effect-slot' });
    this.section.append(slot);
    const start = import('../../effects/runner').then(({ EffectRunner }) =>
      EffectRunner.start(effect, {
        sceneId: this.ctx.store.get().scene,
        store: this.ctx.store,
        view: this.ctx.view,
        viewElement: this.ctx.view.canvas,
        slot,
        positions: tree.positions,
        indices: tree.indices,
        changed: () => this.ctx.active() && this.ctx.redraw(),
        replaceTree: (boxes, stats) => this.ctx.replaceTree(boxes, stats),
        timelineChanged: (opts) => this.ctx.timelineChanged(opts),
      }),
    );
    this.ctx.work.track(
      start.then((r) => {
        if (token !== this.loading) r.dispose();
        else this.runner = r;
      }),
    );
  }

  private stop(): void {
    this.loading++;
    this.runner?.dispose();
    this.runner = null;
    this.section.querySelectorAll('.effect-slot').forEach((e) => e.remove());
  }

  stateChanged(s: Readonly<AppState>, prev: Readonly<AppState>): void {
    this.runner?.stateChanged(s, prev);
  }

  /** Another mode takes the view: the motion stops (Play resumes it). */
  leave(): void {
    this.runner?.setPlaying(false);
  }

  draw(frame: DrawFrame): number {
    frame.narration = this.runner?.narration() ?? '';
    return -1;
  }

  snapshot(): Record<string, unknown> {
    // Only the mode whose effect is on screen reports (each effect has its own mode).
    return this.runner ? { effect: this.runner.snapshot() } : {};
  }
}

registerMode({ id: 'motion', label: 'Motion', order: 5, needs: 'motion', create: (ctx) => new MotionMode(ctx) });
