/**
 * An in-process stand-in for the module worker: the real runtime (src/worker/runtime.ts) behind a fake Worker that
 * delivers messages asynchronously with structuredClone and transfer lists, exactly as postMessage does, so the
 * client's generation, cancellation and restart logic runs unchanged in Node.
 */
import type { Mesh } from '../../src/core/types';
import type { WorkerLike } from '../../src/worker/client';
import type { FromWorker, ToWorker } from '../../src/worker/protocol';
import { createRuntime, type RuntimeDeps } from '../../src/worker/runtime';
import { EngineSelector } from '../../src/worker/engine';
import { randomMesh } from './record-fixtures';

export const delay = (ms: number) => new Promise<void>((r) => setTimeout(r, ms));

export interface Harness {
  spawn: () => WorkerLike;
  /** Every message each spawned worker posted, in order. */
  posted: FromWorker[][];
  /** Meshes handed to the runtime by the fake loaders (to check they were transferred away). */
  meshes: Mesh[];
  workers: FakeWorker[];
}

export class FakeWorker implements WorkerLike {
  onmessage: ((e: MessageEvent<FromWorker>) => void) | null = null;
  onerror: ((e: ErrorEvent) => void) | null = null;
  dead = false;
  readonly runtime;

  constructor(deps: RuntimeDeps, log: FromWorker[]) {
    this.runtime = createRuntime((msg, transfer) => {
      if (this.dead) return;
      log.push(msg);
      const copy = structuredClone(msg, { transfer });
      setTimeout(() => {
        if (!this.dead) this.onmessage?.({ data: copy } as MessageEvent<FromWorker>);
      }, 0);
    }, deps);
  }

  postMessage(msg: ToWorker, transfer: Transferable[]): void {
    if (this.dead) return;
    if (msg.type === 'debug-crash' && msg.how === 'throw') {
      // What the browser does for an uncaught exception inside the worker.
      setTimeout(
        () => this.onerror?.({ message: 'Uncaught Error: crashed on purpose', preventDefault() {} } as ErrorEvent),
        0,
      );
      return;
    }
    const copy = structuredClone(msg, { transfer });
    setTimeout(() => {
      if (!this.dead) this.runtime.handle(copy);
    }, 0);
  }

  terminate(): void {
    this.dead = true;
  }
}

/**
 * Scenes: 'rand-N' (N random triangles), 'slow-N' (same after 40 ms), 'bad' (fails to load); any other id goes to
 * `otherScenes` when given (e.g. the real gallery loader).
 */
export function makeHarness(otherScenes?: (id: string) => Promise<Mesh>): Harness {
  const h: Harness = { posted: [], meshes: [], workers: [], spawn: () => null as never };
  const load = async (id: string): Promise<Mesh> => {
    const m = /^(rand|slow)-(\d+)$/.exec(id);
    if (!m && otherScenes) return otherScenes(id);
    if (!m) throw new Error(`unknown scene "${id}"`);
    if (m[1] === 'slow') await delay(40);
    const mesh = randomMesh(Number(m[2]), Number(m[2]), false, true);
    h.meshes.push(mesh);
    return mesh;
  };
  const deps: RuntimeDeps = {
    loadSceneMesh: load,
    async loadMeshFromFile(fileName, bytes) {
      const text = new TextDecoder().decode(bytes);
      if (!/^\d+$/.test(text))
        throw new Error(`${fileName}: line 1: expected a triangle count, found "${text.slice(0, 20)}"`);
      return load(`rand-${text}`);
    },
    engines: new EngineSelector(null),
  };
  h.spawn = () => {
    const log: FromWorker[] = [];
    h.posted.push(log);
    const w = new FakeWorker(deps, log);
    h.workers.push(w);
    return w;
  };
  return h;
}
