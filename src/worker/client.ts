/**
 * The page's side of the worker: sends requests with increasing generation ids, drops stale replies,
 * and restarts the worker if it dies.
 */
import type { FromWorker, ToWorker, WireBuildOptions } from './protocol';

export type SceneReady = Extract<FromWorker, { type: 'scene-ready' }>;

export interface WorkerClientEvents {
  onProgress(phase: 'load' | 'build', fraction: number): void;
  onError(message: string): void;
}

export class BVHWorkerClient {
  private worker: Worker;
  private gen = 0;
  private pending: { gen: number; resolve(r: SceneReady): void; reject(e: Error): void } | null = null;

  constructor(private readonly events: WorkerClientEvents) {
    this.worker = this.spawn();
  }

  private spawn(): Worker {
    const w = new Worker(new URL('./bvh.worker.ts', import.meta.url), { type: 'module', name: 'bvh-worker' });
    w.onmessage = (e: MessageEvent<FromWorker>) => this.receive(e.data);
    w.onerror = (e: ErrorEvent) => {
      e.preventDefault();
      this.fail(`The BVH worker stopped unexpectedly (${e.message || 'unknown error'}); it has been restarted.`);
      this.worker.terminate();
      this.worker = this.spawn();
    };
    return w;
  }

  private receive(msg: FromWorker): void {
    if (msg.gen !== this.gen) return; // a reply for a superseded request
    if (msg.type === 'progress') this.events.onProgress(msg.phase, msg.fraction);
    else if (msg.type === 'error') this.fail(msg.message);
    else if (this.pending) {
      this.pending.resolve(msg);
      this.pending = null;
    }
  }

  private fail(message: string): void {
    this.events.onError(message);
    if (this.pending) {
      this.pending.reject(new Error(message));
      this.pending = null;
    }
  }

  loadScene(sceneId: string, build: WireBuildOptions): Promise<SceneReady> {
    const gen = ++this.gen;
    if (this.pending) this.pending.reject(new Error('superseded'));
    const msg: ToWorker = { type: 'load-scene', gen, sceneId, build };
    this.worker.postMessage(msg);
    return new Promise((resolve, reject) => {
      this.pending = { gen, resolve, reject };
    });
  }

  dispose(): void {
    this.worker.terminate();
  }
}
