/**
 * The lessons worker: loads a lesson step's scene (the same loaders as the BVH worker) and measures the step's
 * live facts with the TS core (measure.ts), and the trace-speed step also with the WASM core (loaded only then), off
 * the page's main thread. One request at a time, in order; the
 * page drops answers it no longer needs.
 */
import { loadSceneMesh } from '../scenes/load';
import { measureFacts, TreeCache, type FactsRequest } from './measure';
import type { Facts } from './facts';
import type { WasmCore } from '../wasm/wasm-core';
import type { Mesh } from '../core/types';

export interface FactsQuery {
  id: number;
  scene: string;
  req: FactsRequest;
}
export type FactsAnswer = { id: number; facts: Facts; tris?: Float32Array } | { id: number; error: string };

/** Triangles sent to the 2D view (x and z of each vertex) for meshes up to this size. */
const TRIS_2D_MAX = 4096;

let current: { scene: string; cache: TreeCache; tris?: Float32Array } | null = null;

async function answer(q: FactsQuery): Promise<FactsAnswer> {
  if (!current || current.scene !== q.scene) {
    const mesh = await loadSceneMesh(q.scene);
    const cache = new TreeCache(mesh);
    const n = mesh.indices ? mesh.indices.length / 3 : mesh.positions.length / 9;
    let tris: Float32Array | undefined;
    if (n <= TRIS_2D_MAX) {
      tris = new Float32Array(6 * n);
      for (let t = 0; t < n; t++)
        for (let k = 0; k < 3; k++) {
          const v = mesh.indices ? mesh.indices[3 * t + k] : 3 * t + k;
          tris[6 * t + 2 * k] = mesh.positions[3 * v];
          tris[6 * t + 2 * k + 1] = mesh.positions[3 * v + 2];
        }
    }
    current = { scene: q.scene, cache, tris };
  }
  const wasm = q.req.measure.includes('speed') ? await wasmCore() : null;
  const tumble = q.req.measure.includes('instances') ? await tumbleMeshes() : null;
  return { id: q.id, facts: measureFacts(current.cache, q.req, { wasm, tumble }), tris: current.tris };
}

/** The instance scene's meshes (rock, teapot, bunny in object space), loaded on first need (the two-level lesson). */
let tumbleLoad: Promise<Mesh[]> | null = null;
function tumbleMeshes(): Promise<Mesh[]> {
  tumbleLoad ??= import('../effects/instances/tumble-scene').then((m) => m.tumbleMeshes());
  return tumbleLoad;
}

/** The WASM core, loaded on first need (only the trace-speed step uses it); null when it cannot load here. */
let wasmLoad: Promise<WasmCore | null> | null = null;
function wasmCore(): Promise<WasmCore | null> {
  wasmLoad ??= import('../wasm/wasm-core').then(
    (m) => m.createWasmCore(),
    () => null,
  );
  return wasmLoad.catch(() => null);
}

self.onmessage = (e: MessageEvent<FactsQuery>) => {
  answer(e.data).then(
    (a) => self.postMessage(a),
    (err: unknown) => self.postMessage({ id: e.data.id, error: err instanceof Error ? err.message : String(err) }),
  );
};
