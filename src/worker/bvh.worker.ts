/**
 * The BVH worker: loads scenes, builds trees and answers queries off the main thread.
 * Speaks the protocol in protocol.ts; transfers buffers instead of copying them.
 */
import { buildBVH, computeMetrics } from '../core';
import { findScene } from '../scenes/registry';
import { boxSetOf } from './boxes';
import { transferablesOf, type FromWorker, type ToWorker } from './protocol';

let latestGen = 0;

function post(msg: FromWorker): void {
  (self as unknown as Worker).postMessage(msg, transferablesOf(msg));
}

async function loadScene(gen: number, sceneId: string, build: Extract<ToWorker, { type: 'load-scene' }>['build']) {
  const scene = findScene(sceneId);
  if (!scene) throw new Error(`unknown scene "${sceneId}"`);
  post({ type: 'progress', gen, phase: 'load', fraction: 0 });
  const mesh = await scene.load();
  if (gen !== latestGen) return;
  post({ type: 'progress', gen, phase: 'build', fraction: 0 });
  const t0 = performance.now();
  const bvh = buildBVH(mesh, {
    ...build,
    onProgress: (fraction) => post({ type: 'progress', gen, phase: 'build', fraction }),
  });
  const buildMs = performance.now() - t0;
  const m = computeMetrics(bvh);
  const indices = mesh.indices ?? Uint32Array.from({ length: mesh.positions.length / 3 }, (_, i) => i);
  post({
    type: 'scene-ready',
    gen,
    sceneId,
    positions: mesh.positions,
    indices,
    boxes: boxSetOf(bvh),
    stats: {
      triangles: m.triangles,
      nodes: m.nodes,
      leaves: m.leaves,
      maxDepth: m.maxDepth,
      meanLeafDepth: m.meanLeafDepth,
      sahCost: m.sahCost,
      bytes: m.bytes,
      nodeBytes: bvh.buffer.byteLength,
      buildMs,
      strategy: bvh.strategy,
      engine: 'ts',
    },
  });
}

self.onmessage = (e: MessageEvent<ToWorker>) => {
  const msg = e.data;
  if (msg.type === 'cancel') {
    if (msg.gen >= latestGen) latestGen = msg.gen + 1;
    return;
  }
  latestGen = msg.gen;
  loadScene(msg.gen, msg.sceneId, msg.build).catch((err: unknown) => {
    post({ type: 'error', gen: msg.gen, message: err instanceof Error ? err.message : String(err) });
  });
};
