/**
 * The comparison mode's controller (src/ui/modes/registry.ts): mounts the comparison (compare-mode.ts) below the 3D
 * view while the mode is active, and turns its "open this tree" into app state (strategy, bins, leaf size, triangle
 * test, mode, and for "show me a leak" the leaking ray), so the scene loader builds that tree and the ray or heatmap
 * mode shows it. A run goes on while another mode is shown; results stay while the same mesh is on screen.
 */
import type { MeasureRow } from '../../core/measure/types';
import type { AppState } from '../../app/state';
import { el } from '../dom';
import type { DrawFrame, ModeContext, ModeController, ShownTree } from '../modes/registry';
import { registerMode } from '../modes/registry';
import { findScene, type SceneEffect } from '../../scenes/registry';
import { compareAvailability } from './availability';
import { CompareMode } from './compare-mode';

class CompareController implements ModeController {
  readonly section: HTMLElement;
  private readonly compare: CompareMode;
  private mountedScene: string | null = null;

  constructor(private readonly ctx: ModeContext) {
    this.section = el(
      'p',
      { class: 'mode-section' },
      'Measure every quality knob on this mesh: press Measure below the view. Hover a point to see its row; click it ' +
        'to open that tree.',
    );
    this.compare = new CompareMode({
      compare: (req, listener) => ctx.session.client.compare(req, listener),
      cancelCompare: () => ctx.session.client.cancelCompare(),
      camera: (width, height) => ({ width, height, ...ctx.view.cameraRays() }),
      engine: () => ctx.store.get().engine,
      scene: () => ({ id: ctx.store.get().scene, triangles: ctx.tree()?.stats.triangles ?? 0 }),
      openTree: (row, mode) => ctx.store.set({ ...this.treeOf(row), mode, step: -1 }),
      showLeak: (row) => {
        const leak = row.leakExample;
        if (!leak) return;
        ctx.store.set({ ...this.treeOf(row), mode: 'ray', ray: { ...leak }, step: -1 });
      },
    });
    this.compare.root.hidden = true;
  }

  /** The state that puts a measured configuration's tree on screen. */
  private treeOf(row: MeasureRow): Partial<AppState> {
    const s = this.ctx.store.get();
    const patch: Partial<AppState> = {
      strategy: row.strategy,
      bins: row.bins ?? s.bins,
      leafSize: row.leafSize,
      triangle: row.triangle,
    };
    // The engine knob's rows say which core; the others were measured on the page's engine choice.
    if (row.knobs.includes('engine')) patch.engine = row.engine;
    return patch;
  }

  allowed(effects: ReadonlySet<SceneEffect>): boolean {
    return compareAvailability(undefined, effects).offered;
  }

  unavailable(effects: ReadonlySet<SceneEffect>): { text: string; href: string | null } | null {
    const id = this.ctx.store.get().scene;
    const a = compareAvailability(id.startsWith('file:') ? undefined : findScene(id), effects);
    if (a.offered) return null;
    return { text: a.reason, href: a.stillScene ? `?scene=${encodeURIComponent(a.stillScene.id)}&mode=compare` : null };
  }

  enter(): void {
    const stage = this.ctx.view.canvas.closest('.stage');
    if (stage && this.compare.root.parentElement !== stage) stage.append(this.compare.root);
    this.compare.root.hidden = false;
    this.compare.opened();
  }

  leave(): void {
    this.compare.root.hidden = true;
  }

  sceneReady(_tree: ShownTree): void {
    // Another build of the same mesh (a point opened) keeps the results; another mesh drops them.
    const scene = this.ctx.store.get().scene;
    if (scene !== this.mountedScene) {
      this.mountedScene = scene;
      this.compare.sceneChanged();
    }
  }

  draw(f: DrawFrame): number {
    f.narration = this.compare.isRunning
      ? 'Measuring in the worker: the page stays responsive.'
      : 'What each quality knob costs in time and buys in quality, measured on this mesh.';
    return -1;
  }

  snapshot(): Record<string, unknown> {
    return { compareRows: this.compare.measured.length, compareRunning: this.compare.isRunning };
  }
}

registerMode({
  id: 'compare',
  label: 'Compare knobs',
  needs: 'rays',
  order: 40,
  create: (ctx) => new CompareController(ctx),
});
