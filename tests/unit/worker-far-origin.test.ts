/**
 * The page's rays through the worker far from the origin (issue #15): a cube of side 2 at 1.5e5, rays from inside at
 * (150000.01, -250000.02, 100000.03) (no f32 value) aimed at its vertices and edge midpoints cross the protocol
 * (structuredClone, as postMessage) as doubles. For both engines, the recorded traversal and the fast answer must give
 * the TS core's closestHit t on the same f64 ray, within the far-origin bound of the float64 reference
 * (src/core/testing/reference.ts) around t = 1 at the target; the heatmap of a camera far from the origin equals
 * computeHeatmap's.
 */
import { describe, expect, it } from 'vitest';
import { Session } from '../../src/app/session';
import { buildBVH, closestHit } from '../../src/core';
import { computeHeatmap } from '../../src/core/heatmap';
import {
  classifyTriangle,
  crossesAtTarget,
  edgeAndVertexRays,
  F64_TOLERANCE,
  tessellatedCube,
  transformMesh,
} from '../../src/core/testing';
import type { Mesh } from '../../src/core/types';
import { EngineSelector } from '../../src/worker/engine';
import type { FromWorker } from '../../src/worker/protocol';
import type { RuntimeDeps } from '../../src/worker/runtime';
import { FakeWorker } from './worker-harness';

const farCube = (): Mesh => transformMesh(tessellatedCube(4), 1, 150000, -250000, 100000);
const ORIGIN: [number, number, number] = [150000.01, -250000.02, 100000.03];
const BUILD = { strategy: 'sah-binned' as const, maxLeafSize: 4 };

function farSession(): Session {
  const deps: RuntimeDeps = {
    loadSceneMesh: async () => farCube(),
    loadMeshFromFile: () => Promise.reject(new Error('no files here')),
    engines: new EngineSelector(() => import('../../src/wasm/engine')),
  };
  const posted: FromWorker[] = [];
  return new Session(
    { onProgress: () => {}, onError: () => {}, onNotice: () => {} },
    () => new FakeWorker(deps, posted),
  );
}

describe('worker: rays far from the origin stay f64', { timeout: 120_000 }, () => {
  for (const engine of ['ts', 'wasm'] as const) {
    it(`${engine} engine: recorded and fast answers equal closestHit, t within the f64 bound of 1`, async () => {
      const session = farSession();
      const ready = await session.loadScene('far-cube', BUILD, engine);
      expect(ready.stats.engine).toBe(engine);
      const mesh = farCube();
      const tsTree = buildBVH(mesh, BUILD);
      // Every 7th crossing vertex / edge-midpoint ray (a recorded ray streams its events: keep the test short).
      const rays = edgeAndVertexRays(mesh, ORIGIN, [0.5])
        .filter((r) => crossesAtTarget(mesh, r))
        .filter((_, i) => i % 7 === 0);
      expect(rays.length).toBeGreaterThan(10);
      for (const r of rays) {
        const tl = await session.recordRay(r);
        const h = { t: Infinity, prim: -1, u: 0, v: 0 };
        expect(closestHit(tsTree, mesh, r, h)).toBe(true);
        expect(tl.result.fast.t).toBe(h.t);
        expect(tl.result.recorded.t).toBe(h.t);
        expect(tl.result.fast.prim).toBe(h.prim);
        const v = classifyTriangle(mesh, h.prim, r, F64_TOLERANCE);
        expect(Math.abs(h.t - 1)).toBeLessThanOrEqual(v.tErr);
      }
      const req = {
        width: 21,
        height: 15,
        origin: [150000.01, -250000.02, 100004.03] as [number, number, number],
        corners: [-1, 1, -3, 1, 1, -3, -1, -1, -3, 1, -1, -3],
      };
      const heat = await session.heatmap(req);
      const expected = computeHeatmap(tsTree, mesh, req);
      expect(heat.hit).toEqual(expected.hit);
      expect(heat.totals.hits).toBe(expected.totals.hits);
      expect(heat.totals.hits).toBeGreaterThan(0);
      session.dispose();
    });
  }
});
