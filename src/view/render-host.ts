/**
 * Where the renderer side (render-core.ts) runs: in the render worker on the canvas's OffscreenCanvas (the default),
 * or on the page on the canvas itself (`?render=main`, or where a canvas cannot be handed to a worker). Both hosts
 * take the same messages and answer the same way (asynchronously), so SceneView has one code path.
 */
import { RenderCore, RenderLoop } from './render-core';
import type { FromRenderer, ToRenderer } from './render-protocol';

export type RenderHostKind = 'worker' | 'main';

export interface RenderHost {
  readonly kind: RenderHostKind;
  post(msg: ToRenderer, transfer?: Transferable[]): void;
  dispose(): void;
}

/** The host the page asks for (`?render=main|worker`), else the worker where the browser can hand it the canvas. */
export function preferredHost(search: string): RenderHostKind {
  const asked = new URLSearchParams(search).get('render');
  if (asked === 'main') return 'main';
  return canTransfer() ? 'worker' : 'main';
}

function canTransfer(): boolean {
  return (
    typeof Worker === 'function' &&
    typeof OffscreenCanvas === 'function' &&
    typeof HTMLCanvasElement !== 'undefined' &&
    typeof HTMLCanvasElement.prototype.transferControlToOffscreen === 'function'
  );
}

/** Hands the canvas to a new render worker (the canvas cannot draw on the page after this). */
export function workerHost(canvas: HTMLCanvasElement, receive: (msg: FromRenderer) => void): RenderHost {
  const worker = new Worker(new URL('./render-worker.ts', import.meta.url), { type: 'module', name: 'render-worker' });
  worker.onmessage = (e: MessageEvent<FromRenderer>) => receive(e.data);
  worker.onerror = (e: ErrorEvent) => {
    e.preventDefault();
    receive({ kind: 'failed', message: `the render worker failed: ${e.message || 'it did not start'}` });
  };
  const offscreen = canvas.transferControlToOffscreen();
  worker.postMessage({ kind: 'init', canvas: offscreen } satisfies ToRenderer, [offscreen]);
  return {
    kind: 'worker',
    post: (msg, transfer) => worker.postMessage(msg, transfer ?? []),
    dispose: () => worker.terminate(),
  };
}

/** The renderer on the page's main thread, drawing to the canvas itself. Replies come in a microtask, as a worker's would come in a task. */
export function mainHost(canvas: HTMLCanvasElement, receive: (msg: FromRenderer) => void): RenderHost {
  let core: RenderCore | null = null;
  const loop = new RenderLoop(
    (msg) => queueMicrotask(() => receive(msg)),
    () => (core = new RenderCore(canvas)),
  );
  return {
    kind: 'main',
    post: (msg) => loop.handle(msg),
    dispose: () => core?.dispose(),
  };
}
