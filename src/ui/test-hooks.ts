/**
 * A small read-only window.__bvhlab object that end-to-end tests use to read what the view did
 * (frames drawn, pixels drawn, the visualizer's state) without reaching into three.js.
 */
import type { SceneView } from '../view/scene-view';
import type { AppState, StateStore } from '../app/state';
import type { Visualizer, VisualizerSnapshot } from './app';

export interface BVHLabTestHooks {
  renderCount(): number;
  /** A frame is asked for and not drawn yet. */
  renderPending(): boolean;
  visibleBoxCount(): number;
  /** Boxes the mode and the shell draw on top of the tree's boxes (overlays) now. */
  overlayCount(): number;
  /**
   * Node ids of the boxes the renderer drew and the instance ranges (per depth) it drew them with, as reported by it
   * for a frame drawn after this call (so the state set before the call is in it).
   */
  drawnBoxes(): Promise<ReturnType<SceneView['drawnBoxes']>>;
  /** Renders the current state and reads it back: RGBA rows, bottom row first (the renderer may be in a worker). */
  readPixels(): Promise<{ width: number; height: number; data: Uint8Array }>;
  /** Where the renderer runs ('worker': the render worker, on the canvas's OffscreenCanvas; 'main': the page). */
  renderHost(): { kind: 'worker' | 'main'; gpu: string; fallback: string | null };
  /** The visualizer's mode, player cursor, hovered/selected nodes, ray and heatmap (null before it exists). */
  app(): VisualizerSnapshot | null;
  /** Canvas rectangle [x0, y0, x1, y1] in CSS pixels covering a node's box (null if unknown). */
  boxScreenRect(node: number): [number, number, number, number] | null;
  /** Canvas position (CSS px) of a world point, null when behind the camera. */
  project(p: [number, number, number]): [number, number] | null;
  /** The app state (src/app/state.ts). */
  state(): AppState | null;
}

declare global {
  interface Window {
    __bvhlab?: BVHLabTestHooks;
  }
}

export function installTestHooks(
  view: SceneView,
  visualizer: Visualizer | null = null,
  store: StateStore | null = null,
): void {
  window.__bvhlab = {
    renderCount: () => view.renderCount,
    renderPending: () => view.renderPending,
    visibleBoxCount: () => view.visibleBoxCount(),
    overlayCount: () => view.overlayCount(),
    drawnBoxes: async () => {
      await view.whenFramed();
      return view.drawnBoxes();
    },
    readPixels: () => view.readPixels(),
    renderHost: () => ({ kind: view.renderHost, gpu: view.gpu, fallback: view.fallbackReason }),
    app: () => (visualizer ? visualizer.snapshot() : null),
    boxScreenRect: (node) => (visualizer ? visualizer.boxScreenRect(node) : null),
    project: (p) => view.project(p),
    state: () => (store ? structuredClone(store.get()) : null),
  };
}
