/**
 * The page's side of the lessons worker: asks for the facts of a state and hands back the answer to the newest
 * question only. Answers are cached per state, so a timed measurement (trace speed, build times) is taken once
 * per page and stays the same when the learner steps back to it.
 */
import type { Facts } from './facts';
import type { FactsAnswer, FactsQuery } from './facts.worker';
import type { FactsRequest } from './measure';

export interface MeasuredFacts {
  facts: Facts;
  /** Triangles of small meshes for the 2D view: x, z of each vertex (6 floats per triangle). */
  tris: Float32Array | null;
  /** Why the state could not be measured (the worker's message naming the problem); facts are then empty. */
  error?: string;
}

export class FactsClient {
  private worker: Worker | null = null;
  private nextId = 1;
  private latest = 0;
  private readonly waiting = new Map<number, { resolve: (m: MeasuredFacts | null) => void; key: string }>();
  private readonly cache = new Map<string, MeasuredFacts>();

  private spawn(): Worker {
    if (!this.worker) {
      this.worker = new Worker(new URL('./facts.worker.ts', import.meta.url), {
        type: 'module',
        name: 'lessons-worker',
      });
      this.worker.onmessage = (e: MessageEvent<FactsAnswer>) => this.answered(e.data);
    }
    return this.worker;
  }

  private answered(a: FactsAnswer): void {
    const w = this.waiting.get(a.id);
    if (!w) return;
    this.waiting.delete(a.id);
    if ('error' in a) {
      // Not cached: the same state may measure once the problem is fixed (a point placed elsewhere).
      w.resolve(a.id === this.latest ? { facts: {}, tris: null, error: a.error } : null);
      return;
    }
    const m = { facts: a.facts, tris: a.tris ?? null };
    this.cache.set(w.key, m);
    w.resolve(a.id === this.latest ? m : null);
  }

  /** The facts of a state (or why it could not be measured); null when a newer question was asked meanwhile. */
  measure(scene: string, req: FactsRequest): Promise<MeasuredFacts | null> {
    // The motion frame and policy, and a query scene's frame and placed point, are part of the state measured.
    const key = JSON.stringify([
      scene,
      req.strategy,
      req.bins,
      req.leafSize,
      req.ray,
      [...req.measure].sort(),
      req.motion,
      req.frame,
      req.coincidentFallback,
      req.triangle,
      req.unpaddedBoxes,
    ]);
    const id = this.nextId++;
    this.latest = id;
    const hit = this.cache.get(key);
    if (hit) return Promise.resolve(hit);
    return new Promise((resolve) => {
      this.waiting.set(id, { resolve, key });
      const q: FactsQuery = { id, scene, req };
      this.spawn().postMessage(q);
    });
  }

  dispose(): void {
    this.worker?.terminate();
    this.worker = null;
  }
}
