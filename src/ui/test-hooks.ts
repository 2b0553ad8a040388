/**
 * A small read-only window.__bvhlab object that end-to-end tests use to read what the view did
 * (frames drawn, pixels drawn) without reaching into three.js.
 */
import type { SceneView } from '../view/scene-view';

export interface BVHLabTestHooks {
  renderCount(): number;
  visibleBoxCount(): number;
  /** Renders a frame now and reads it back in the same task: RGBA rows, bottom row first. */
  readPixels(): { width: number; height: number; data: Uint8Array };
}

declare global {
  interface Window {
    __bvhlab?: BVHLabTestHooks;
  }
}

export function installTestHooks(view: SceneView): void {
  window.__bvhlab = {
    renderCount: () => view.renderCount,
    visibleBoxCount: () => view.visibleBoxCount(),
    readPixels() {
      view.render();
      const gl = view.renderer.getContext();
      const width = gl.drawingBufferWidth;
      const height = gl.drawingBufferHeight;
      const data = new Uint8Array(width * height * 4);
      gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, data);
      return { width, height, data };
    },
  };
}
