/**
 * Every path that replaces the worker's scene tree (a committed recorded build of each strategy, an engine switch,
 * a strategy change by reload) leaves a tree every query answers correctly, in both cores: through the real runtime
 * and client (in-process fake worker), the recorded ray, the fast answer and the heatmap's per-pixel hits are judged
 * against brute force over the mesh (every triangle, src/core/query/brute.ts), never against the BVH code itself.
 * Also: the tree's bytes by part against the sizes the formats document, and the engine fallback said aloud.
 */
import { describe, expect, it } from 'vitest';
import { Session } from '../../src/app/session';
import { bruteForceClosestHit, type Ray } from '../../src/core';
import type { HeatmapRequest } from '../../src/core/heatmap';
import type { Mesh, Strategy } from '../../src/core/types';
import { EngineSelector } from '../../src/worker/engine';
import type { EngineChoice, FromWorker, TreeStats } from '../../src/worker/protocol';
import type { RuntimeDeps } from '../../src/worker/runtime';
import { randomMesh, randomRays } from './record-fixtures';
import { FakeWorker } from './worker-harness';

const STRATEGIES: Strategy[] = ['median', 'sah-sweep', 'sah-binned', 'lbvh'];
const ENGINES: EngineChoice[] = ['ts', 'wasm'];

/** Scenes 'rand-N': N random triangles (seed N), indexed. The real engine selector (real WASM module). */
function session(engines = new EngineSelector()) {
  const deps: RuntimeDeps = {
    loadSceneMesh: async (id: string): Promise<Mesh> => meshOf(id),
    loadMeshFromFile: () => Promise.reject(new Error('no files here')),
    engines,
  };
  const posted: FromWorker[] = [];
  const notices: string[] = [];
  const errors: string[] = [];
  const treeStats: TreeStats[] = [];
  const s = new Session(
    {
      onProgress: () => {},
      onError: (m) => errors.push(m),
      onNotice: (m) => notices.push(m),
      onTreeStats: (st) => treeStats.push(st),
    },
    () => new FakeWorker(deps, posted),
  );
  return { session: s, notices, errors, treeStats };
}

const meshOf = (id: string): Mesh => {
  const n = Number(/^rand-(\d+)$/.exec(id)![1]);
  return randomMesh(n, n, false, true);
};

const REQ: HeatmapRequest = {
  width: 19,
  height: 13,
  origin: [0.3, -0.2, 6],
  corners: [-1, 1, -3, 1, 1, -3, -1, -1, -3, 1, -1, -3],
};

/** The heatmap's camera rays as its contract states them: pixel centres, bilinear in the four corner directions. */
function pixelRays(req: HeatmapRequest): Ray[] {
  const c = req.corners;
  const out: Ray[] = [];
  for (let j = 0; j < req.height; j++) {
    const v = (j + 0.5) / req.height;
    const l = [0, 1, 2].map((a) => c[a] + (c[6 + a] - c[a]) * v);
    const r = [0, 1, 2].map((a) => c[3 + a] + (c[9 + a] - c[3 + a]) * v);
    for (let i = 0; i < req.width; i++) {
      const u = (i + 0.5) / req.width;
      const [ox, oy, oz] = req.origin;
      const [dx, dy, dz] = [0, 1, 2].map((a) => l[a] + (r[a] - l[a]) * u);
      out.push({ ox, oy, oz, dx, dy, dz, tMin: 0, tMax: Infinity });
    }
  }
  return out;
}

function brute(mesh: Mesh, ray: Ray) {
  const h = { t: Infinity, prim: -1, u: 0, v: 0 };
  bruteForceClosestHit(mesh, ray, h);
  return h;
}

/** Rays through the mesh's middle and random ones: enough of both hits and misses. */
function someRays(): Ray[] {
  const rays: Ray[] = randomRays(77, 16).map((r) => ({ ...r, tMin: 0, tMax: Infinity }));
  for (let k = 0; k < 8; k++) {
    const ox = -6;
    const oy = -1 + k * 0.29;
    rays.push({ ox, oy, oz: 0.1 * k, dx: 1, dy: 0.013 * k, dz: -0.02, tMin: 0, tMax: Infinity });
  }
  return rays;
}

async function expectQueriesEqualBruteForce(s: Session, mesh: Mesh, label: string) {
  let hits = 0;
  for (const ray of someRays()) {
    const want = brute(mesh, ray);
    const tl = await s.recordRay(ray);
    const { recorded, fast } = tl.result;
    expect(fast.prim, `${label}: fast answer`).toBe(want.prim);
    expect(recorded.prim, `${label}: recorded traversal`).toBe(want.prim);
    if (want.prim >= 0) {
      hits++;
      expect(fast.t).toBe(want.t);
      expect(recorded.t).toBe(want.t);
    }
  }
  expect(hits, `${label}: rays that hit`).toBeGreaterThan(4);
  const heat = await s.heatmap(REQ);
  const want = pixelRays(REQ).map((r) => (brute(mesh, r).prim >= 0 ? 1 : 0));
  expect(Array.from(heat.hit), `${label}: heatmap hits per pixel`).toEqual(want);
  const wantHits = want.reduce<number>((a, b) => a + b, 0);
  expect(heat.totals.hits).toBe(wantHits);
  expect(wantHits).toBeGreaterThan(10);
}

describe('every tree that replaces the scene tree answers every query as brute force does', () => {
  for (const engine of ENGINES) {
    it(`after recording (and committing) each strategy's build, ${engine} engine`, async () => {
      const { session: s, errors, notices } = session();
      const mesh = meshOf('rand-400');
      const ready = await s.loadScene('rand-400', { strategy: 'sah-binned' }, engine);
      expect(ready.stats.rays).toBe(engine);
      await expectQueriesEqualBruteForce(s, mesh, `${engine} as loaded`);
      for (const strategy of STRATEGIES) {
        const done = await s.recordBuild({ strategy, maxLeafSize: 4 }, { commit: true }).done;
        expect(done.stats.strategy).toBe(strategy);
        // The recorded tree keeps the scene's engine answering its rays.
        expect(done.stats.rays).toBe(engine);
        await expectQueriesEqualBruteForce(s, mesh, `${engine} after the recorded ${strategy} build`);
        const tl = await s.recordRay(someRays()[17]);
        expect(tl.result.fastEngine).toBe(engine);
      }
      expect(errors).toEqual([]);
      expect(notices).toEqual([]);
      s.dispose();
    });
  }

  it('after switching engines and strategies by reloading the scene', async () => {
    const { session: s, errors } = session();
    const mesh = meshOf('rand-300');
    const steps: [EngineChoice, Strategy][] = [
      ['ts', 'median'],
      ['wasm', 'median'],
      ['wasm', 'sah-sweep'],
      ['ts', 'lbvh'],
      ['auto', 'sah-binned'],
    ];
    for (const [engine, strategy] of steps) {
      await s.loadScene('rand-300', { strategy }, engine);
      await expectQueriesEqualBruteForce(s, mesh, `${engine} ${strategy}`);
      // And a committed recorded build on top of it.
      await s.recordBuild({ strategy: 'sah-binned', maxLeafSize: 2 }, { commit: true }).done;
      await expectQueriesEqualBruteForce(s, mesh, `${engine} ${strategy}, then a recorded build`);
    }
    expect(errors).toEqual([]);
    s.dispose();
  });
});

describe('tree stats: bytes by part, from the buffers, against the documented layouts', () => {
  for (const engine of ENGINES) {
    it(`${engine}: nodes 32 B each, index 4 B and leaf copy 36 B per triangle, traversal entries once laid out`, async () => {
      const { session: s, treeStats } = session();
      const ready = await s.loadScene('rand-500', { strategy: 'sah-binned' }, engine);
      const n = ready.stats.triangles;
      const nodes = ready.stats.nodes;
      const inner = nodes - ready.stats.leaves;
      const expectParts = (st: TreeStats, traversal: number) => {
        expect(st.bytesByPart).toEqual({ nodes: 32 * nodes, index: 4 * n, leafTriangles: 36 * n, traversal });
        expect(st.bytes).toBe(32 * nodes + 40 * n + traversal);
      };
      // The scene-ready stats are sent before the ray engine lays out its entries; the follow-up has them.
      expectParts(ready.stats, 0);
      await s.recordRay(someRays()[0]);
      expect(treeStats).toHaveLength(1);
      // TS: one 64-byte child-pair entry per inner node plus the root's (child-pairs.ts); WASM: a 4-byte node ->
      // entry map and 64-byte entries for (nodes + 1) / 2 = inner + 1 slots (wasm-core.ts, assembly/aux.ts).
      const traversal = engine === 'ts' ? 64 * (inner + 1) : 4 * nodes + 64 * ((nodes + 1) >> 1);
      expectParts(treeStats[0], traversal);
      // A committed recorded build: its tree, with its leaf copy and its entries, in its stats.
      const done = await s.recordBuild({ strategy: 'median', maxLeafSize: 1 }, { commit: true }).done;
      expect(done.stats.nodes).toBe(2 * n - 1); // leaf size 1: exactly the article's 2n - 1
      const cInner = done.stats.nodes - done.stats.leaves;
      const cNodes = done.stats.nodes;
      expect(done.stats.bytesByPart).toEqual({
        nodes: 32 * cNodes,
        index: 4 * n,
        leafTriangles: 36 * n,
        traversal: engine === 'ts' ? 64 * (cInner + 1) : 4 * cNodes + 64 * ((cNodes + 1) >> 1),
      });
      expect(done.stats.maxLeafSize).toBe(1);
      s.dispose();
    });
  }
});

describe('engine fallback is said, not silent', () => {
  it('auto mode on a small mesh with a WASM core that fails to load: the notice and the stats say so', async () => {
    const broken = new EngineSelector(async () => {
      throw new Error('CompileError: bad magic');
    });
    const { session: s, notices } = session(broken);
    const ready = await s.loadScene('rand-200', { strategy: 'sah-binned' }, 'auto');
    expect(ready.stats.engine).toBe('ts');
    expect(ready.stats.engineNotice).toMatch(/WASM engine unavailable: the WASM core failed to load \(CompileError/);
    expect(notices).toEqual([ready.stats.engineNotice]);
    // Later trees of the scene keep saying it.
    const done = await s.recordBuild({ strategy: 'median' }, { commit: true }).done;
    expect(done.stats.engineNotice).toBe(ready.stats.engineNotice);
    s.dispose();
  });
});

describe('a refitted tree (its vertices moved) answers the worker queries as brute force on the moved mesh', () => {
  it('TS rays and WASM rays read the refreshed leaf triangle copy', async () => {
    const { refit, buildBVH } = await import('../../src/core');
    const { tsRays } = await import('../../src/worker/engine');
    const { createWasmEngine } = await import('../../src/wasm/engine');
    const { withLeafTriangles } = await import('../../src/worker/runtime');
    const wasm = (await createWasmEngine()).rays;
    for (const strategy of STRATEGIES) {
      const mesh = meshOf('rand-300');
      const bvh = withLeafTriangles(buildBVH(mesh, { strategy }), mesh);
      tsRays.warmUp(bvh);
      wasm.warmUp(bvh);
      // Move every vertex (a shear and a lift): the old boxes and the old copy would answer wrongly.
      for (let i = 0; i < mesh.positions.length; i += 3) {
        mesh.positions[i] += 0.3 * mesh.positions[i + 1];
        mesh.positions[i + 2] += 0.5;
      }
      refit(bvh, mesh);
      // What a worker path that refits must do (RayEngine.treeChanged): without it the WASM engine answered from
      // its resident copy of the old tree (prim 243 where brute force finds 215).
      tsRays.treeChanged(bvh);
      wasm.treeChanged(bvh);
      let hits = 0;
      for (const ray of someRays()) {
        const want = brute(mesh, ray);
        for (const rays of [tsRays, wasm]) {
          const h = { t: Infinity, prim: -1, u: 0, v: 0 };
          rays.closestHit(bvh, ray, h, { counters: { boxTests: 0, triangleTests: 0, nodesVisited: 0 } });
          expect(h.prim, `${strategy} ${rays.name}`).toBe(want.prim);
          if (want.prim >= 0) expect(h.t).toBe(want.t);
        }
        if (want.prim >= 0) hits++;
      }
      expect(hits).toBeGreaterThan(4);
    }
  });
});
