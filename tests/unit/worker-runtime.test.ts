/**
 * The worker runtime and the page client together (in-process fake worker, real structuredClone transfers):
 * scene loading, transfer instead of copy, generations (newer cancels older, stale replies and events never
 * applied), recorded builds and rays, cancellation from the page, errors in words, restart after a crash.
 */
import { describe, expect, it } from 'vitest';
import { Session } from '../../src/app/session';
import { CANCELLED, SUPERSEDED } from '../../src/worker/client';
import type { FromWorker, ProgressPhase } from '../../src/worker/protocol';
import { anyHit, bruteForceClosestHit, buildBVH, closestHit } from '../../src/core';
import { edgeAimedRays } from '../../src/lessons/measure-pitfalls';
import { loadSceneMesh } from '../../src/scenes/load';
import { computeHeatmap } from '../../src/core/heatmap';
import type { Mesh } from '../../src/core/types';
import { EngineSelector } from '../../src/worker/engine';
import { createRuntime, type RuntimeDeps } from '../../src/worker/runtime';
import { randomMesh, randomRays } from './record-fixtures';
import { delay, FakeWorker, makeHarness } from './worker-harness';

function newSession() {
  const h = makeHarness();
  const errors: string[] = [];
  const notices: string[] = [];
  const progress: [ProgressPhase, number][] = [];
  const session = new Session(
    {
      onProgress: (p, f) => progress.push([p, f]),
      onError: (m) => errors.push(m),
      onNotice: (m) => notices.push(m),
    },
    h.spawn,
  );
  return { h, session, errors, notices, progress };
}

const BUILD = { strategy: 'sah-binned' as const, maxLeafSize: 4 };
const RAY = { ox: -6, oy: 0.1, oz: 0.2, dx: 1, dy: 0.01, dz: -0.02, tMin: 0, tMax: Infinity };

describe('worker runtime + client', () => {
  it('loads a scene: mesh and boxes arrive, transferred (the worker keeps no copy of the mesh)', async () => {
    const { h, session, progress } = newSession();
    const ready = await session.loadScene('rand-300', BUILD);
    expect(ready.stats.triangles).toBe(300);
    expect(ready.stats.engine).toBe('ts');
    expect(ready.indices.length).toBe(900);
    expect(ready.boxes.nodeIds.length).toBe(ready.stats.nodes);
    expect(h.meshes[0].positions.byteLength).toBe(0); // detached in the worker: moved, not copied
    expect(progress.some(([p]) => p === 'build')).toBe(true);
    session.dispose();
  });

  it('a prefetched scene is fetched once and serves the load of the same scene; another scene loads its own', async () => {
    const { h, session } = newSession();
    session.client.prefetchScene('slow-200');
    await delay(10); // the prefetch is under way before the page asks for the scene
    expect(h.meshes.length).toBe(0);
    const ready = await session.loadScene('slow-200', BUILD);
    expect(ready.stats.triangles).toBe(200);
    expect(h.meshes.length).toBe(1); // one fetch, shared by prefetch and load
    session.client.prefetchScene('rand-50');
    expect(session.client.takePrefetchTime('rand-50')).toBeGreaterThan(0);
    expect(session.client.takePrefetchTime('rand-50')).toBeNull(); // once
    const other = await session.loadScene('rand-80', BUILD);
    expect(other.stats.triangles).toBe(80);
    // rand-80 was fetched by its own load; the prefetched rand-50 was dropped, never sent (the sent are detached).
    expect(h.meshes.map((m) => m.indices!.length / 3)).toEqual([0, 50, 0]);
    session.dispose();
  });

  it('preload-engine (a file on its way) loads the engine for an unknown-size mesh at once and posts nothing', () => {
    const engines = new EngineSelector(null);
    const calls: [string, number][] = [];
    engines.preload = (choice, n) => void calls.push([choice, n]);
    const posted: FromWorker[] = [];
    const runtime = createRuntime((m) => posted.push(m), {
      loadSceneMesh: () => Promise.reject(new Error('not used')),
      loadMeshFromFile: () => Promise.reject(new Error('not used')),
      engines,
    });
    runtime.handle({ type: 'preload-engine', engine: 'wasm' });
    runtime.handle({ type: 'preload-engine' });
    expect(calls).toEqual([
      ['wasm', Infinity],
      ['auto', Infinity],
    ]);
    expect(posted).toEqual([]);
  });

  it('a prefetch that fails is reported by the load that takes it over, naming the scene', async () => {
    const { session, errors } = newSession();
    session.client.prefetchScene('bad');
    await expect(session.loadScene('bad', BUILD)).rejects.toThrow(/unknown scene "bad"/);
    expect(errors.join(' ')).toMatch(/unknown scene "bad"/);
    session.dispose();
  });

  it('a newer load supersedes an older one; the older is rejected and never built', async () => {
    const { h, session } = newSession();
    const first = session.loadScene('slow-200', BUILD);
    const second = session.loadScene('rand-100', BUILD);
    await expect(first).rejects.toThrow(SUPERSEDED);
    const r = await second;
    expect(r.stats.triangles).toBe(100);
    await h.workers[0].runtime.idle();
    await delay(60);
    const ready = h.posted[0].filter((m) => m.type === 'scene-ready');
    expect(ready.map((m) => m.gen)).toEqual([2]);
    session.dispose();
  });

  it('records a build: events stream in batches, the timeline ends with the tree the worker built', async () => {
    const { session } = newSession();
    const ready = await session.loadScene('rand-500', BUILD);
    const rec = session.recordBuild(BUILD, { maxBatch: 256, commit: true });
    const done = await rec.done;
    const tl = rec.timeline;
    expect(tl.complete).toBe(true);
    expect(tl.length).toBe(done.eventCount);
    expect(done.batches).toBeGreaterThan(1);
    expect(rec.stream.batches).toBe(done.batches);
    const fin = tl.seek(tl.length - 1);
    expect(fin.nodesCreated).toBe(ready.stats.nodes); // the same tree as the scene's (same options)
    expect(done.stats.nodes).toBe(ready.stats.nodes);
    expect(done.stats.sahCost).toBe(ready.stats.sahCost);
    expect(tl.doneOf(fin)?.nodes).toBe(ready.stats.nodes);
    expect(done.boxes?.bounds).toEqual(ready.boxes.bounds);
    session.dispose();
  });

  it('records a ray: the recorded traversal and the fast path agree, and the timeline ends on that hit', async () => {
    const { session } = newSession();
    await session.loadScene('rand-400', BUILD);
    for (const triangle of ['watertight', 'moller'] as const) {
      const tl = await session.recordRay(RAY, { triangle });
      expect(tl.result.recorded).toEqual(tl.result.fast);
      const fin = tl.seek(tl.length - 1);
      expect(fin.best?.prim ?? -1).toBe(tl.result.fast.prim);
      expect(fin.counters).toMatchObject({
        boxTests: tl.result.fast.boxTests,
        triangleTests: tl.result.fast.triangleTests,
        nodesVisited: tl.result.fast.nodesVisited,
      });
    }
    const shadow = await session.recordRay(RAY, { anyHit: true });
    expect(shadow.result.recorded.hit).toBe(shadow.result.fast.hit);
    expect(shadow.result.recorded.boxTests).toBe(shadow.result.fast.boxTests);
    session.dispose();
  });

  it('records a teaching variant: same answer as the fast path, more box tests, no closest-hit prunes', async () => {
    const { session } = newSession();
    await session.loadScene('rand-400', BUILD);
    const normal = await session.recordRay(RAY);
    const v = await session.recordRay(RAY, { farFirst: true, noClosestHitPruning: true });
    expect(v.result.fast).toEqual(normal.result.fast); // the fast query is the real traversal either way
    expect(v.result.recorded.prim).toBe(v.result.fast.prim);
    expect(v.result.recorded.t).toBe(v.result.fast.t);
    expect(v.result.recorded.boxTests).toBeGreaterThan(v.result.fast.boxTests);
    const fin = v.seek(v.length - 1);
    expect(fin.best?.prim ?? -1).toBe(v.result.fast.prim);
    expect(fin.counters.boxTests).toBe(v.result.recorded.boxTests);
    expect(fin.pruned.filter((p) => p.reason !== 'missed')).toEqual([]);
    session.dispose();
  });

  it('the pitfalls through the protocol: a median tree without the fallback, a ray recorded with unpadded boxes', async () => {
    const h = makeHarness((id) => loadSceneMesh(id));
    const session = new Session({ onProgress: () => {}, onError: () => {}, onNotice: () => {} }, h.spawn);
    const fan = await loadSceneMesh('centroid-fan');
    // The worker's tree for a build without the fallback: the core's, built here with the same options (one leaf).
    const ready = await session.loadScene('centroid-fan', {
      strategy: 'median',
      maxLeafSize: 2,
      coincidentFallback: false,
    });
    const here = buildBVH(fan, { strategy: 'median', maxLeafSize: 2, coincidentFallback: false });
    expect(here.nodeCount).toBe(1);
    expect(ready.stats).toMatchObject({ nodes: here.nodeCount, maxDepth: 0, leaves: 1, engine: 'ts' });
    const rec = session.recordBuild(
      { strategy: 'median', maxLeafSize: 2, coincidentFallback: false },
      { commit: true },
    );
    const done = await rec.done;
    expect(done.stats).toMatchObject({ nodes: 1, maxDepth: 0 });
    // With the fallback: the balanced tree.
    const fixed = await session.loadScene('centroid-fan', { strategy: 'median', maxLeafSize: 2 });
    expect(fixed.stats).toMatchObject({ nodes: 31, maxDepth: 4 });
    // Unpadded boxes: the recording loses what brute force (no boxes) hits on the sheet; the fast query keeps it.
    const sheet = await loadSceneMesh('shared-edges');
    await session.loadScene('shared-edges', { strategy: 'sah-binned', maxLeafSize: 1 });
    const rays = edgeAimedRays(sheet).slice(0, 400);
    const g = { t: 0, prim: 0, u: 0, v: 0 };
    let lost = 0;
    for (const ray of rays) {
      const tl = await session.recordRay(ray, { unpaddedBoxes: true });
      bruteForceClosestHit(sheet, ray, g);
      expect(tl.result.fast.prim).toBe(g.prim);
      expect(tl.result.fast.t).toBe(g.t);
      if (tl.result.recorded.prim !== g.prim) {
        lost++;
        // Lost, never invented: no hit, or one at or behind the true one (at it: the edge's other triangle, whose
        // leaf the unpadded test kept while it lost the first one's).
        if (tl.result.recorded.hit) expect(tl.result.recorded.t).toBeGreaterThanOrEqual(g.t);
      }
    }
    expect(lost).toBeGreaterThan(0);
    session.dispose();
  });

  it('events of a superseded recording are never applied', async () => {
    const { session } = newSession();
    await session.loadScene('rand-2000', BUILD);
    const old = session.recordBuild(BUILD, { maxBatch: 128 });
    const rayTl = session.recordRay(RAY);
    await expect(old.done).rejects.toThrow(SUPERSEDED);
    await rayTl;
    await delay(50);
    expect(old.timeline.length).toBe(0);
    expect(old.timeline.complete).toBe(false);
    session.dispose();
  });

  it('cancel from the page stops a long build: the worker restarts and rebuilds the scene, the page keeps working', async () => {
    const { session, errors } = newSession();
    await session.loadScene('rand-300', BUILD);
    const rec = session.recordBuild(BUILD);
    session.cancel();
    await expect(rec.done).rejects.toThrow(CANCELLED);
    expect(session.restarts).toBe(1);
    expect(errors).toEqual([]);
    const tl = await session.recordRay(RAY); // served by the new worker, which rebuilt the scene first
    expect(tl.result.recorded).toEqual(tl.result.fast);
    session.dispose();
  });

  it('a worker that throws is reported in words and restarted with the scene restored', async () => {
    const { session, errors } = newSession();
    await session.loadScene('rand-300', BUILD);
    session.client.debugCrash('throw');
    await delay(20);
    expect(errors).toHaveLength(1);
    expect(errors[0]).toMatch(/stopped unexpectedly .*restarted/);
    expect(session.restarts).toBe(1);
    const tl = await session.recordRay(RAY);
    expect(tl.result.recorded).toEqual(tl.result.fast);
    session.dispose();
  });

  it('a hung worker is replaced when the page cancels, and pending work is rejected', async () => {
    const { session } = newSession();
    await session.loadScene('rand-100', BUILD);
    session.client.debugCrash('hang');
    const stuck = session.loadScene('rand-120', BUILD);
    await delay(30);
    session.cancel();
    await expect(stuck).rejects.toThrow(CANCELLED);
    const again = await session.loadScene('rand-130', BUILD);
    expect(again.stats.triangles).toBe(130);
    session.dispose();
  });

  it('failures come back as errors in words, for the request that caused them', async () => {
    const { session, errors } = newSession();
    await expect(session.recordRay(RAY)).rejects.toThrow(/no scene is loaded yet/);
    await expect(session.loadScene('nope', BUILD)).rejects.toThrow('unknown scene "nope"');
    const bad = new Blob([new TextEncoder().encode('solid cube')]);
    await expect(session.loadFile(bad, BUILD, 'auto', 'cube.stl')).rejects.toThrow(/cube\.stl: line 1/);
    expect(errors.length).toBe(3);
    const good = await session.loadFile(new Blob([new TextEncoder().encode('64')]), BUILD, 'auto', 'n.txt');
    expect(good.sceneId).toBe('file:n.txt');
    expect(good.stats.triangles).toBe(64);
    session.dispose();
  });

  it('after a crash, a file given as bytes cannot be rebuilt: the user is told to open it again', async () => {
    const { session, errors } = newSession();
    await session.client.loadFile('x.txt', new TextEncoder().encode('40').buffer as ArrayBuffer, BUILD);
    session.client.debugCrash('throw');
    await delay(20);
    expect(errors).toHaveLength(2);
    expect(errors[1]).toBe('The worker was restarted and no longer holds "x.txt": open the file again.');
    await expect(session.recordRay(RAY)).rejects.toThrow(/no scene is loaded yet/);
    session.dispose();
  });

  it('a file load transfers the bytes to the worker', async () => {
    const { h, session } = newSession();
    const bytes = new TextEncoder().encode('32').buffer as ArrayBuffer;
    const p = session.client.loadFile('x.txt', bytes, BUILD);
    expect(bytes.byteLength).toBe(0);
    expect((await p).stats.triangles).toBe(32);
    expect(h.posted.length).toBe(1);
    session.dispose();
  });

  it('heatmaps: own lane (a newer heatmap supersedes an older one, never a recording); counts match the core', async () => {
    const { session } = newSession();
    const ready = await session.loadScene('rand-600', BUILD);
    const req = {
      width: 6,
      height: 5,
      origin: [0, 0, 6] as [number, number, number],
      corners: [-1, 1, -3, 1, 1, -3, -1, -1, -3, 1, -1, -3],
    };
    const recording = session.recordBuild(BUILD);
    const older = session.heatmap(req);
    const newer = session.heatmap({ ...req, width: 4 });
    await expect(older).rejects.toThrow(SUPERSEDED);
    const [rec, heat] = await Promise.all([recording.done, newer]);
    expect(rec.stats.nodes).toBe(ready.stats.nodes);
    expect(heat.width).toBe(4);
    expect(heat.boxTests.length).toBe(20);
    // The same rays through the fast path on a tree built the same way give the same per-pixel counts.
    const mesh = randomMesh(600, 600, false, true);
    const expected = computeHeatmap(buildBVH(mesh, BUILD), mesh, { ...req, width: 4 });
    expect(heat.boxTests).toEqual(expected.boxTests);
    expect(heat.triangleTests).toEqual(expected.triangleTests);
    expect(heat.hit).toEqual(expected.hit);
    expect(heat.totals.hits).toBeGreaterThan(0);
    // A scene load supersedes a pending heatmap (the tree it was for is going away).
    const stale = session.heatmap(req);
    const next = session.loadScene('rand-50', BUILD);
    await expect(stale).rejects.toThrow(SUPERSEDED);
    await next;
    session.dispose();
  });
});

/**
 * A session whose worker has the real WASM engine, with its ray queries counted (to see which core answered), and
 * scenes 'rand-N' as in the harness.
 */
function wasmSession(failRays = false) {
  const calls = { closestHit: 0, anyHit: 0, heatmap: 0 };
  const loader = async () => {
    const mod = await import('../../src/wasm/engine');
    return {
      ...mod,
      createWasmEngine: async () => {
        const e = await mod.createWasmEngine();
        const rays = {
          ...e.rays,
          closestHit: (...a: Parameters<typeof e.rays.closestHit>) => (calls.closestHit++, e.rays.closestHit(...a)),
          anyHit: (...a: Parameters<typeof e.rays.anyHit>) => (calls.anyHit++, e.rays.anyHit(...a)),
          heatmap: (...a: Parameters<typeof e.rays.heatmap>) => {
            calls.heatmap++;
            if (failRays) throw new Error('mesh too large for WASM memory: needs 9999 MiB');
            return e.rays.heatmap(...a);
          },
        };
        return { ...e, rays };
      },
    };
  };
  const deps: RuntimeDeps = {
    loadSceneMesh: async (id: string): Promise<Mesh> =>
      randomMesh(Number(/^rand-(\d+)$/.exec(id)![1]), Number(id.slice(5)), false, true),
    loadMeshFromFile: () => Promise.reject(new Error('no files here')),
    engines: new EngineSelector(loader),
  };
  const posted: FromWorker[] = [];
  const notices: string[] = [];
  const errors: string[] = [];
  const session = new Session(
    { onProgress: () => {}, onError: (m) => errors.push(m), onNotice: (m) => notices.push(m) },
    () => new FakeWorker(deps, posted),
  );
  return { session, calls, notices, errors };
}

describe('worker runtime: a scene built by the WASM engine answers its rays with WASM', () => {
  const req = {
    width: 23,
    height: 17,
    origin: [0.3, -0.2, 6] as [number, number, number],
    corners: [-1, 1, -3, 1, 1, -3, -1, -1, -3, 1, -1, -3],
  };

  it('heatmap and the fast answer of recorded rays come from WASM and equal the TS core', async () => {
    const { session, calls, notices } = wasmSession();
    const ready = await session.loadScene('rand-700', BUILD, 'wasm');
    expect(ready.stats.engine).toBe('wasm');
    expect(ready.stats.rays).toBe('wasm');
    expect(notices).toEqual([]);
    const mesh = randomMesh(700, 700, false, true);
    const tsTree = buildBVH(mesh, BUILD); // the same tree (mirror rules), traced by the TS core

    const heat = await session.heatmap(req);
    expect(calls.heatmap).toBe(1);
    const expected = computeHeatmap(tsTree, mesh, req);
    expect(heat.boxTests).toEqual(expected.boxTests);
    expect(heat.triangleTests).toEqual(expected.triangleTests);
    expect(heat.hit).toEqual(expected.hit);
    expect(heat.totals).toEqual(expected.totals);
    expect(heat.totals.hits).toBeGreaterThan(0);

    let hits = 0;
    for (const ray of randomRays(31, 12)) {
      for (const triangle of ['watertight', 'moller'] as const) {
        const tl = await session.recordRay(ray, { triangle });
        expect(tl.result.recorded).toEqual(tl.result.fast);
        const h = { t: Infinity, prim: -1, u: 0, v: 0 };
        const c = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
        closestHit(tsTree, mesh, ray, h, { triangle, counters: c });
        expect(tl.result.fast).toEqual({ hit: h.prim >= 0, ...h, ...c });
        if (h.prim >= 0) hits++;
      }
      const shadow = await session.recordRay(ray, { anyHit: true });
      const c = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
      expect(shadow.result.fast.hit).toBe(anyHit(tsTree, mesh, ray, { counters: c }));
      expect(shadow.result.recorded.hit).toBe(shadow.result.fast.hit);
      expect(shadow.result.fast).toMatchObject(c);
      expect(shadow.result.recorded).toMatchObject(c);
    }
    expect(hits).toBeGreaterThan(0);
    expect(calls.closestHit).toBe(24);
    expect(calls.anyHit).toBe(12);
    session.dispose();
  });

  it('a committed recorded build (a TS-built tree) is still answered by WASM, the scene engine, and the stats say so', async () => {
    const { session, calls } = wasmSession();
    await session.loadScene('rand-300', BUILD, 'wasm');
    const rec = session.recordBuild(BUILD, { commit: true });
    const done = await rec.done;
    expect(done.stats.engine).toBe('ts');
    expect(done.stats.rays).toBe('wasm');
    const tl = await session.recordRay(RAY);
    expect(tl.result.fastEngine).toBe('wasm');
    expect(tl.result.recorded).toEqual(tl.result.fast);
    await session.heatmap(req);
    expect(calls).toEqual({ closestHit: 1, anyHit: 0, heatmap: 1 });
    session.dispose();
  });

  it('a bad heatmap request is an error and the WASM rays stay; a failing WASM query moves the rays to TS, told', async () => {
    const good = wasmSession();
    await good.session.loadScene('rand-300', BUILD, 'wasm');
    await expect(good.session.heatmap({ ...req, width: 0 })).rejects.toThrow(/positive integers/);
    await good.session.heatmap(req);
    expect(good.calls.heatmap).toBe(1);
    expect(good.notices).toEqual([]);
    good.session.dispose();

    const { session, calls, notices, errors } = wasmSession(true);
    await session.loadScene('rand-300', BUILD, 'wasm');
    const heat = await session.heatmap(req);
    const mesh = randomMesh(300, 300, false, true);
    expect(heat.boxTests).toEqual(computeHeatmap(buildBVH(mesh, BUILD), mesh, req).boxTests);
    expect(notices).toHaveLength(1);
    expect(notices[0]).toMatch(/WASM rays failed \(mesh too large.*TypeScript core answers rays now/);
    await session.heatmap(req);
    expect(calls.heatmap).toBe(1); // the second one went straight to TS
    expect(errors).toEqual([]);
    session.dispose();
  });

  it('a strategy WASM does not build (handed to the TS builder) is answered by WASM, as the TS core answers it', async () => {
    const { session, calls } = wasmSession();
    const ready = await session.loadScene('rand-200', { strategy: 'sah-sweep' }, 'wasm');
    expect(ready.stats.engine).toBe('ts');
    expect(ready.stats.rays).toBe('wasm');
    const heat = await session.heatmap(req);
    expect(calls.heatmap).toBe(1);
    const mesh = randomMesh(200, 200, false, true);
    const expected = computeHeatmap(buildBVH(mesh, { strategy: 'sah-sweep' }), mesh, req);
    expect(heat.boxTests).toEqual(expected.boxTests);
    expect(heat.hit).toEqual(expected.hit);
    session.dispose();
  });
});
