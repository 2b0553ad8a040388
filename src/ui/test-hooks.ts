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
  /** Node ids of the boxes drawn now and the instance ranges (per depth) that draw them. */
  drawnBoxes(): ReturnType<SceneView['drawnBoxes']>;
  /** Renders a frame now and reads it back in the same task: RGBA rows, bottom row first. */
  readPixels(): { width: number; height: number; data: Uint8Array };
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
    drawnBoxes: () => view.drawnBoxes(),
    readPixels() {
      view.render();
      const gl = view.renderer.getContext();
      const width = gl.drawingBufferWidth;
      const height = gl.drawingBufferHeight;
      const data = new Uint8Array(width * height * 4);
      gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, data);
      return { width, height, data };
    },
    app: () => (visualizer ? visualizer.snapshot() : null),
    boxScreenRect: (node) => (visualizer ? visualizer.boxScreenRect(node) : null),
    project: (p) => view.project(p),
    state: () => (store ? structuredClone(store.get()) : null),
  };
}
