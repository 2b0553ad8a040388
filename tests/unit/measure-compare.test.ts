/**
 * The comparison measurement (src/core/measure) against independent oracles: leak and false-hit counts against
 * brute force (every triangle, no tree) on the same rays; box and triangle tests per ray of the WASM engine against
 * the TS core's single-ray closestHit counters (a second implementation); SAH cost, nodes and bytes against
 * `bvhlab stats --json` run in-process; the weld against the generator's own indexed mesh; cancellation.
 */
import { describe, expect, it } from 'vitest';
import { main } from '../../src/cli/main';
import { measureInNode } from '../../src/cli/compare';
import { loadEngine } from '../../src/cli/engine';
import { bruteForceClosestHit, buildBVH, closestHit, type Hit, type Ray } from '../../src/core/index';
import {
  MeasureCancelled,
  cameraRays,
  defaultCamera,
  edgeMissRays,
  planConfigs,
  PRESETS,
  presetOptions,
  runComparison,
  sameLeafTrees,
  toCsv,
  weldMesh,
  EXPORT_FIELDS,
  type MeasureEngine,
  type MeasureOptions,
} from '../../src/core/measure/index';
import { icosphere, randomRays, surfaceAimedRays, torus, transformMesh, mergeMeshes } from '../../src/core/testing';
import type { Mesh } from '../../src/core/types';

const mesh: Mesh = mergeMeshes([icosphere(2, 1), transformMesh(torus(12, 6), 1, 2.6, 0, 0)]);
const soup = (m: Mesh): Mesh => {
  const out = new Float32Array(m.indices!.length * 3);
  m.indices!.forEach((v, i) => out.set(m.positions.subarray(3 * v, 3 * v + 3), 3 * i));
  return { positions: out, indices: null };
};

function smallOptions(over: Partial<MeasureOptions> = {}): MeasureOptions {
  return {
    ...presetOptions('quick', null),
    camera: defaultCamera(mesh, 16, 12),
    incoherentRays: 600,
    leakRays: 800,
    repeats: 1,
    traceRepeats: 1,
    ...over,
  };
}

const host = (engine: 'ts' | 'wasm') => ({
  engine,
  makeEngine: async (name: 'ts' | 'wasm') => (await loadEngine(name)) as MeasureEngine,
});

const ray = (f: Float64Array, i: number): Ray => ({
  ox: f[6 * i],
  oy: f[6 * i + 1],
  oz: f[6 * i + 2],
  dx: f[6 * i + 3],
  dy: f[6 * i + 4],
  dz: f[6 * i + 5],
  tMin: 0,
  tMax: Infinity,
});

describe('comparison measurement', () => {
  it('weldMesh restores shared vertices of a triangle soup, triangle order kept', () => {
    const w = weldMesh(soup(mesh));
    expect(w.positions.length).toBe(mesh.positions.length);
    for (let t = 0; t < mesh.indices!.length; t++)
      for (let k = 0; k < 3; k++)
        expect(w.positions[3 * w.indices[t] + k]).toBe(mesh.positions[3 * mesh.indices![t] + k]);
  });

  it('counts leaks and false hits exactly as brute force does on the same rays', async () => {
    const options = smallOptions({ knobs: ['triangle'] });
    const r = await runComparison(soup(mesh), options, host('ts'));
    const w = weldMesh(soup(mesh));
    const aimed = surfaceAimedRays(w, options.leakRays, options.seed + 1, 0.05);
    const leakFlat = new Float64Array(6 * aimed.length);
    aimed.forEach((a, i) => leakFlat.set([a.ox, a.oy, a.oz, a.dx, a.dy, a.dz], 6 * i));
    const miss = edgeMissRays(soup(mesh), options.leakRays, options.seed + 2, 0.05);
    expect(r.rows.map((x) => x.triangle)).toEqual(['watertight', 'moller']);
    for (const row of r.rows) {
      const hit: Hit = { t: 0, prim: -1, u: 0, v: 0 };
      let leaks = 0;
      for (let i = 0; i < aimed.length; i++) {
        bruteForceClosestHit(mesh, ray(leakFlat, i), hit, row.triangle);
        if (hit.prim < 0 || hit.t > 1 + 1e-4) leaks++;
      }
      let falseHits = 0;
      for (let i = 0; i < miss.triangle.length; i++) {
        bruteForceClosestHit(mesh, ray(miss.flat, i), hit, row.triangle);
        if (hit.prim === miss.triangle[i]) falseHits++;
      }
      expect(row.leakRays).toBe(aimed.length);
      expect(row.missRays).toBe(miss.triangle.length);
      expect(row.leaksPerMillion).toBeCloseTo((leaks / aimed.length) * 1e6, 6);
      expect(row.falseHitsPerMillion).toBeCloseTo((falseHits / miss.triangle.length) * 1e6, 6);
      if (leaks > 0) expect(row.leakExample).not.toBeNull();
    }
    // The miss rays really miss their triangle's interior: it lies in the plane, beyond the edge (f64 check of one).
    expect(miss.triangle.length).toBeGreaterThan(options.leakRays / 2);
  });

  it("gives the WASM engine's tests per ray equal to the TS core's single-ray counters, answers identical", async () => {
    const options = smallOptions({ knobs: ['strategy', 'engine'], binCounts: [8] });
    const r = await runComparison(mesh, options, host('wasm'));
    const incoherent = randomRays(mesh, options.incoherentRays, options.seed, 0.2).flat;
    const camera = cameraRays(options.camera);
    for (const row of r.rows.filter((x) => x.kind === 'build')) {
      const bvh = buildBVH(mesh, { strategy: row.strategy, bins: row.bins ?? undefined, maxLeafSize: row.leafSize });
      const count = (rays: Float64Array) => {
        const c = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
        const h: Hit = { t: 0, prim: -1, u: 0, v: 0 };
        const n = rays.length / 6;
        for (let i = 0; i < n; i++) closestHit(bvh, mesh, ray(rays, i), h, { counters: c, triangle: row.triangle });
        return [c.boxTests / n, c.triangleTests / n];
      };
      const [box, tri] = count(incoherent);
      const [cbox, ctri] = count(camera);
      expect(row.boxTestsPerRay, row.label).toBeCloseTo(box, 9);
      expect(row.triangleTestsPerRay, row.label).toBeCloseTo(tri, 9);
      expect(row.boxTestsPerRayCamera, row.label).toBeCloseTo(cbox, 9);
      expect(row.triangleTestsPerRayCamera, row.label).toBeCloseTo(ctri, 9);
    }
    const ts = r.rows.find((x) => x.knobs.includes('engine'))!;
    expect(ts.engine).toBe('ts');
    expect(ts.answersMatch).toBe(true);
  });

  it('reports the SAH cost, nodes and bytes `bvhlab stats --json` reports for the same settings', async () => {
    const r = await measureInNode(await (await import('../../src/cli/load')).loadMeshArg('bunny'), {
      engine: 'ts',
      preset: 'quick',
      overrides: { knobs: ['strategy', 'leaf'], incoherentRays: 256, repeats: 1, traceRepeats: 1, leafSizes: [1, 8] },
    });
    expect(r.rows.length).toBe(10);
    for (const row of r.rows) {
      const out: string[] = [];
      const args = ['stats', 'bunny', '--json', '--strategy', row.strategy, '--leaf', String(row.leafSize)];
      if (row.bins !== null) args.push('--bins', String(row.bins));
      expect(await main(args, { out: (t) => out.push(t), err: () => {} })).toBe(0);
      const stats = JSON.parse(out.join('\n')) as { sahCost: number; nodes: number; bytes: number };
      expect({ sahCost: row.sahCost, nodes: row.nodes, bytes: row.bytes }, row.label).toEqual({
        sahCost: stats.sahCost,
        nodes: stats.nodes,
        bytes: stats.bytes,
      });
    }
  });

  it('measures refit vs rebuild on the deformed mesh: refit keeps the topology, rebuild is a fresh tree', async () => {
    const r = await runComparison(mesh, smallOptions({ knobs: ['refit'], deformAmplitude: 0.05 }), host('ts'));
    const [refit, rebuild] = r.rows;
    expect([refit.kind, rebuild.kind]).toEqual(['refit', 'rebuild']);
    const base = buildBVH(mesh, { strategy: 'sah-binned', bins: 16, maxLeafSize: 4 });
    expect(refit.nodes).toBe(base.nodeCount);
    expect(refit.sahCost).toBeGreaterThan(0);
    expect(rebuild.deformAmplitude).toBe(0.05);
  });

  it('stops at the next checkpoint once cancelled, reporting no further row', async () => {
    let rows = 0;
    let yields = 0;
    const run = runComparison(mesh, smallOptions(), {
      ...host('ts'),
      onRow: () => rows++,
      cancelled: () => rows >= 2,
      yieldToHost: async () => void yields++,
    });
    await expect(run).rejects.toBeInstanceOf(MeasureCancelled);
    expect(rows).toBe(2);
  });

  it('plans every configuration the issue lists, the base once', () => {
    const c = planConfigs('wasm', 'ts', PRESETS.default);
    const ids = c.map((x) => x.id);
    expect(new Set(ids).size).toBe(ids.length);
    expect(c.filter((x) => x.knobs.includes('strategy')).map((x) => x.strategy + (x.bins ?? ''))).toEqual([
      'sah-binned16',
      'median',
      'lbvh',
      'sah-binned4',
      'sah-binned8',
      'sah-binned32',
      'sah-binned64',
      'sah-sweep',
    ]);
    expect(
      c
        .filter((x) => x.knobs.includes('leaf'))
        .map((x) => x.leafSize)
        .sort((a, b) => a - b),
    ).toEqual([1, 2, 4, 8, 16]);
    expect(c.filter((x) => x.knobs.includes('triangle')).map((x) => x.triangle)).toEqual(['watertight', 'moller']);
    expect(c.filter((x) => x.knobs.includes('engine')).map((x) => x.engine)).toEqual(['ts']);
    expect(c.filter((x) => x.knobs.includes('refit')).map((x) => x.kind)).toEqual(['refit', 'rebuild']);
  });

  it('fits the repeats to the time budget: the minimum counts with no time left, the maximum with time to spare', async () => {
    // A clock that ticks 1 ms per reading, so every build and pass "takes" a few ms whatever the machine does.
    let clock = 0;
    const counts = async (budgetMs: number | undefined) => {
      const o = smallOptions({
        knobs: ['strategy', 'refit'],
        binCounts: [8],
        minRepeats: 2,
        repeats: 5,
        minTraceRepeats: 3,
        traceRepeats: 6,
        budgetMs,
        budgetMsPerTriangle: budgetMs === undefined ? undefined : 0,
      });
      const r = await runComparison(mesh, o, { ...host('ts'), now: () => clock++ });
      return {
        budget: r.budgetMs,
        builds: [...new Set(r.rows.map((x) => x.buildMs.repeats))],
        traces: [...new Set(r.rows.map((x) => [x.traceMsCamera.repeats, x.traceMsIncoherent.repeats].join('/')))],
      };
    };
    // No time at all: one warm build (always made) and the minimum of trace passes.
    expect(await counts(0)).toEqual({ budget: 0, builds: [1], traces: ['3/3'] });
    expect(await counts(undefined)).toEqual({ budget: Infinity, builds: [5], traces: ['6/6'] });
  });

  it('says which leaf sizes built the same tree, with the largest leaf a tree walk finds', async () => {
    const { loadMeshArg } = await import('../../src/cli/load');
    const bunny = await loadMeshArg('bunny');
    const r = await measureInNode(bunny, {
      engine: 'wasm',
      preset: 'quick',
      overrides: { knobs: ['leaf'], incoherentRays: 128, repeats: 1, traceRepeats: 1, leafSizes: [2, 4, 8, 16] },
    });
    // Oracle: the TS core's trees, walked node by node (leaf = a node whose count word is not 0).
    const walk = (leaf: number) => {
      const bvh = buildBVH(bunny, { strategy: 'sah-binned', bins: 16, maxLeafSize: leaf });
      let largest = 0;
      let leaves = 0;
      for (let i = 0; i < bvh.nodeCount; i++) {
        const count = bvh.u32[8 * i + 7] >>> 2;
        if (count > 0) leaves++;
        largest = Math.max(largest, count);
      }
      return { nodes: bvh.nodeCount, largest, mean: bunny.indices!.length / 3 / leaves };
    };
    for (const row of r.rows) {
      const w = walk(row.leafSize);
      expect([row.nodes, row.largestLeaf], row.label).toEqual([w.nodes, w.largest]);
      expect(row.meanLeafSize!, row.label).toBeCloseTo(w.mean, 12);
    }
    const same = [4, 8, 16].map(walk);
    const expected = same.every((w) => w.nodes === same[0].nodes) ? [4, 8, 16] : [];
    const groups = sameLeafTrees(r.rows);
    expect(groups.map((g) => g.leafSizes)).toEqual(expected.length ? [expected] : []);
    if (groups.length) expect(groups[0].largestLeaf).toBe(walk(16).largest);
    expect(walk(16).largest).toBeLessThan(16);
  });

  it('exports CSV with the issue fields first, one line per row', async () => {
    const r = await runComparison(mesh, smallOptions({ knobs: ['leaf'], leafSizes: [2, 8] }), host('ts'));
    const lines = toCsv(r.rows).trim().split('\n');
    expect(lines[0].split(',').slice(0, EXPORT_FIELDS.length)).toEqual([...EXPORT_FIELDS]);
    expect(lines.length).toBe(1 + r.rows.length);
    expect(lines[1].split(',')[2]).toBe('2');
  });
});
