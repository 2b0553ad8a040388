/**
 * The render worker: the three.js renderer (render-core.ts) drawing to the page canvas's OffscreenCanvas, so every
 * synchronous wait for the GPU process (context, drawing-buffer resize, a program's first use, a frame waiting for
 * the previous one's rasterisation) blocks this worker instead of the page. Its own worker, not the BVH worker's: a
 * build must never delay a frame.
 */
import { RenderCore, RenderLoop } from './render-core';
import type { ToRenderer } from './render-protocol';

const scope = self as unknown as {
  postMessage(msg: unknown, transfer: Transferable[]): void;
  onmessage: ((e: MessageEvent<ToRenderer>) => void) | null;
};

const loop = new RenderLoop(
  (msg, transfer) => scope.postMessage(msg, transfer ?? []),
  (canvas) => {
    if (!canvas) throw new Error('render worker: a frame came before the canvas (init)');
    return new RenderCore(canvas);
  },
);

scope.onmessage = (e) => loop.handle(e.data);
