/**
 * The WASM core's exact per-ray queries (src/wasm/assembly/rays.ts through WasmCore.traceRays / closestHit / anyHit /
 * heatmap) against the TS core: for every builder (TS-built median, sah-sweep, sah-binned, lbvh trees and WASM-built
 * median, sah-binned, lbvh trees), both triangle tests, closest and any hit, random meshes with duplicate and zero-area
 * triangles and f64 rays (axis-parallel, signed zeros, finite intervals, rays through vertices), the answer (t, prim,
 * u, v, bit for bit) and every per-ray counter equal closestHit / anyHit with counters. The heatmap equals
 * computeHeatmap pixel for pixel on the bunny.
 */
import bunny from 'bunny';
import fc from 'fast-check';
import { beforeAll, describe, expect, it } from 'vitest';
import {
  anyHit,
  bruteForceClosestHit,
  buildBVH,
  closestHit,
  type Hit,
  type Ray,
  type TraversalCounters,
} from '../../src/core/index';
import { gatherLeafTriangles } from '../../src/core/build/common';
import { computeHeatmap, type HeatmapRequest } from '../../src/core/heatmap';
import type { BVH, Mesh, Strategy, TriangleTest } from '../../src/core/types';
import { createWasmEngine, type WasmEngine } from '../../src/wasm/engine';
import { createRayAnswers, RAY64_FLOATS, type RayAnswers, type WasmCore } from '../../src/wasm/wasm-core';
import { meshCase, randomMesh, randomRays, STRATEGIES, TESTS } from './record-fixtures';

let engine: WasmEngine;
let core: WasmCore;
beforeAll(async () => {
  engine = await createWasmEngine();
  core = engine.core;
}, 120_000);

const bunnyData = bunny as unknown as { positions: number[][]; cells: number[][] };
const bunnyMesh: Mesh = {
  positions: new Float32Array(bunnyData.positions.flat()),
  indices: new Uint32Array(bunnyData.cells.flat()),
};

const zeroCounters = (): TraversalCounters => ({ boxTests: 0, triangleTests: 0, nodesVisited: 0 });

function packRays(rays: Ray[]): Float64Array {
  const out = new Float64Array(RAY64_FLOATS * rays.length);
  rays.forEach((r, i) => out.set([r.ox, r.oy, r.oz, r.dx, r.dy, r.dz, r.tMin, r.tMax], RAY64_FLOATS * i));
  return out;
}

const bitsEqual = (a: number, b: number): boolean => Object.is(a, b);

/**
 * Every ray through traceRays (one batch) and through the single-ray closestHit / anyHit, against the TS core.
 * Returns the number of closest hits (so callers can check the case was not all misses).
 */
function expectSameAsTs(bvh: BVH, mesh: Mesh, rays: Ray[], triangle: TriangleTest): number {
  const packed = packRays(rays);
  const closest = createRayAnswers(rays.length);
  const any = createRayAnswers(rays.length);
  const closestHits = core.traceRays(bvh, mesh, packed, closest, { triangle });
  const anyHits = core.traceRays(bvh, mesh, packed, any, { triangle, anyHit: true });
  let tsHits = 0;
  let tsAnyHits = 0;
  const hit: Hit = { t: 0, prim: 0, u: 0, v: 0 };
  const one: Hit = { t: 0, prim: 0, u: 0, v: 0 };
  rays.forEach((ray, i) => {
    const where = `${bvh.strategy} ${triangle} ray ${i} ${JSON.stringify(ray)}`;
    const c = zeroCounters();
    if (closestHit(bvh, mesh, ray, hit, { triangle, counters: c })) tsHits++;
    const got = answerOf(closest, i);
    const want = { t: hit.t, prim: hit.prim, u: hit.u, v: hit.v, ...c };
    if (!sameAnswer(got, want)) expect.fail(`closest, ${where}: wasm ${show(got)} ts ${show(want)}`);
    // The single-ray entry adds its counters, like the TS core's.
    const c1 = { boxTests: 1, triangleTests: 2, nodesVisited: 3 };
    const hitOne = core.closestHit(bvh, mesh, ray, one, { triangle, counters: c1 });
    expect(hitOne).toBe(hit.prim >= 0);
    const gotOne = { t: one.t, prim: one.prim, u: one.u, v: one.v, ...c1 };
    const wantOne = {
      ...want,
      boxTests: c.boxTests + 1,
      triangleTests: c.triangleTests + 2,
      nodesVisited: c.nodesVisited + 3,
    };
    if (!sameAnswer(gotOne, wantOne)) expect.fail(`closestHit, ${where}: wasm ${show(gotOne)} ts ${show(wantOne)}`);

    const ca = zeroCounters();
    const tsAny = anyHit(bvh, mesh, ray, { triangle, counters: ca });
    if (tsAny) tsAnyHits++;
    const a = answerOf(any, i);
    if (a.prim >= 0 !== tsAny || a.boxTests !== ca.boxTests || a.triangleTests !== ca.triangleTests) {
      expect.fail(`any, ${where}: wasm ${show(a)} ts hit ${tsAny} ${JSON.stringify(ca)}`);
    }
    if (a.nodesVisited !== ca.nodesVisited)
      expect.fail(`any nodes, ${where}: wasm ${show(a)} ts ${JSON.stringify(ca)}`);
    const ca1 = zeroCounters();
    expect(core.anyHit(bvh, mesh, ray, { triangle, counters: ca1 })).toBe(tsAny);
    expect(ca1).toEqual(ca);
    // A shadow ray's hit is a real hit on the ray: a closest hit exists exactly then.
    expect(tsAny).toBe(hit.prim >= 0);
  });
  expect(closestHits).toBe(tsHits);
  expect(anyHits).toBe(tsAnyHits);
  return tsHits;
}

interface Answer {
  t: number;
  prim: number;
  u: number;
  v: number;
  boxTests: number;
  triangleTests: number;
  nodesVisited: number;
}
function answerOf(a: RayAnswers, i: number): Answer {
  return {
    t: a.t[i],
    prim: a.prim[i],
    u: a.u[i],
    v: a.v[i],
    boxTests: a.boxTests[i],
    triangleTests: a.triangleTests[i],
    nodesVisited: a.nodesVisited[i],
  };
}
function sameAnswer(a: Answer, b: Answer): boolean {
  return (
    a.prim === b.prim &&
    bitsEqual(a.t, b.t) &&
    bitsEqual(a.u, b.u) &&
    bitsEqual(a.v, b.v) &&
    a.boxTests === b.boxTests &&
    a.triangleTests === b.triangleTests &&
    a.nodesVisited === b.nodesVisited
  );
}
const show = (a: Answer): string => JSON.stringify({ ...a, t: String(a.t), u: String(a.u), v: String(a.v) });

/** Trees of one mesh: the four TS builders, and the three WASM builders (WASM traces TS-built trees too). */
function treesOf(mesh: Mesh, maxLeafSize: number): BVH[] {
  const trees = STRATEGIES.map((strategy: Strategy) => buildBVH(mesh, { strategy, maxLeafSize }));
  for (const strategy of ['median', 'sah-binned', 'lbvh'] as const) {
    trees.push(core.build(mesh, { strategy, maxLeafSize }));
  }
  return trees;
}

// f64 rays: coordinates that are not f32 values, signed zeros, axis-parallel directions, intervals of every kind.
const num = fc.oneof(
  { weight: 4, arbitrary: fc.double({ min: -6, max: 6, noNaN: true }) },
  { weight: 1, arbitrary: fc.constantFrom(0, -0, 0.25, -1.5, 2) },
);
const arbRay = (mesh: Mesh): fc.Arbitrary<Ray> => {
  const nv = mesh.positions.length / 3;
  return fc
    .record({
      o: fc.tuple(num, num, num),
      // Aim at a vertex exactly (edges and corners), or a random direction.
      aim: fc.option(fc.integer({ min: 0, max: nv - 1 }), { freq: 2 }),
      d: fc.tuple(num, num, num),
      flat: fc.constantFrom(-1, 0, 1, 2),
      tMin: fc.oneof(fc.constant(0), fc.double({ min: -1, max: 3, noNaN: true })),
      tMax: fc.oneof(fc.constant(Infinity), fc.double({ min: -1, max: 20, noNaN: true })),
    })
    .map(({ o, aim, d, flat, tMin, tMax }) => {
      let [dx, dy, dz] = d;
      if (aim !== null) {
        const p = mesh.positions;
        dx = p[3 * aim] - o[0];
        dy = p[3 * aim + 1] - o[1];
        dz = p[3 * aim + 2] - o[2];
      }
      // Axis-parallel: zero two components (one of them -0).
      if (flat === 0) [dy, dz] = [0, -0];
      else if (flat === 1) [dx, dz] = [-0, 0];
      else if (flat === 2) [dx, dy] = [0, 0];
      return { ox: o[0], oy: o[1], oz: o[2], dx, dy, dz, tMin, tMax };
    });
};

describe('WASM per-ray queries equal the TS core exactly (answers and every counter)', () => {
  it('random meshes (duplicates, zero-area triangles, shared edges), every builder, both triangle tests', () => {
    let hits = 0;
    fc.assert(
      fc.property(meshCase, fc.integer({ min: 0, max: 1 << 30 }), (mc, raySeed) => {
        const mesh = randomMesh(mc.seed, mc.n, mc.grid, mc.indexed);
        const rays = randomRays(raySeed, 40);
        for (const bvh of treesOf(mesh, mc.maxLeafSize)) hits += expectSameAsTs(bvh, mesh, rays, mc.triangle);
      }),
      { numRuns: 40 },
    );
    expect(hits).toBeGreaterThan(100);
  });

  it('f64 rays of every kind (through vertices, axis-parallel, signed zeros, empty and negative intervals)', () => {
    let hits = 0;
    fc.assert(
      fc.property(meshCase, (mc) => {
        const mesh = randomMesh(mc.seed, mc.n, mc.grid, mc.indexed);
        const rays = fc.sample(arbRay(mesh), { numRuns: 30, seed: mc.seed });
        for (const bvh of treesOf(mesh, mc.maxLeafSize)) {
          for (const triangle of TESTS) hits += expectSameAsTs(bvh, mesh, rays, triangle);
        }
      }),
      { numRuns: 25 },
    );
    expect(hits).toBeGreaterThan(50);
  });

  it('the bunny: every builder, both tests, rays that are not f32 values', () => {
    // randomRays start within radius 5 of the origin and aim into [-1.5, 1.5]^3: move and scale them onto the
    // bunny's bounds (the npm bunny spans about 10 units, its base at y = 0), 1e-9 / 3 keeping them off f32 values.
    const lo = [Infinity, Infinity, Infinity];
    const hi = [-Infinity, -Infinity, -Infinity];
    bunnyMesh.positions.forEach((v, i) => {
      lo[i % 3] = Math.min(lo[i % 3], v);
      hi[i % 3] = Math.max(hi[i % 3], v);
    });
    const mid = [0, 1, 2].map((k) => (lo[k] + hi[k]) / 2);
    const s = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 3;
    const rays = randomRays(4242, 300).map((r) => ({
      ...r,
      ox: mid[0] + r.ox * s + 1e-9 / 3,
      oy: mid[1] + r.oy * s,
      oz: mid[2] + r.oz * s,
      tMax: r.tMax === Infinity ? Infinity : r.tMax * s,
      tMin: r.tMin * s,
    }));
    // The rays cover the bunny, not only its base: hits above mid height (brute force) number dozens.
    let high = 0;
    for (const r of rays) {
      const h = { t: Infinity, prim: -1, u: 0, v: 0 };
      if (bruteForceClosestHit(bunnyMesh, r, h) && r.oy + h.t * r.dy > mid[1]) high++;
    }
    expect(high).toBeGreaterThan(15);
    for (const bvh of treesOf(bunnyMesh, 4)) {
      for (const triangle of TESTS) expect(expectSameAsTs(bvh, bunnyMesh, rays, triangle)).toBeGreaterThan(30);
    }
  });

  it('rays the TS core rejects are misses with zero counts; an empty tree misses everything', () => {
    const mesh = randomMesh(5, 30, false, true);
    const bad: Ray[] = [
      { ox: NaN, oy: 0, oz: 0, dx: 1, dy: 0, dz: 0, tMin: 0, tMax: Infinity },
      { ox: 0, oy: Infinity, oz: 0, dx: 1, dy: 0, dz: 0, tMin: 0, tMax: Infinity },
      { ox: 0, oy: 0, oz: 0, dx: 0, dy: -0, dz: 0, tMin: 0, tMax: Infinity },
      { ox: -5, oy: 0, oz: 0, dx: 1, dy: 0, dz: 0, tMin: 2, tMax: 1 },
      { ox: -5, oy: 0, oz: 0, dx: 1, dy: 0, dz: 0, tMin: NaN, tMax: 1 },
      { ox: -5, oy: 0, oz: 0, dx: 1, dy: 0, dz: 0, tMin: 0, tMax: NaN },
    ];
    const out = createRayAnswers(bad.length);
    expect(core.traceRays(buildBVH(mesh), mesh, packRays(bad), out, {})).toBe(0);
    expect(Array.from(out.prim)).toEqual(bad.map(() => -1));
    expect(Array.from(out.t)).toEqual(bad.map(() => Infinity));
    expect([...out.boxTests, ...out.triangleTests, ...out.nodesVisited].every((x) => x === 0)).toBe(true);
    expectSameAsTs(buildBVH(mesh), mesh, bad, 'watertight');
    const empty: Mesh = { positions: new Float32Array(0), indices: new Uint32Array(0) };
    expectSameAsTs(core.build(empty), empty, randomRays(1, 10), 'moller');
  });

  it('a tree that carries its leaf triangles needs no mesh (the worker case: its mesh went to the page)', () => {
    const mesh = randomMesh(77, 200, true, true);
    const bvh = core.build(mesh, { strategy: 'sah-binned' });
    bvh.leafTriangles = gatherLeafTriangles(mesh, bvh.primIndices, new Float32Array(9 * bvh.primIndices.length));
    const copy = { positions: mesh.positions.slice(), indices: mesh.indices };
    // Detach the mesh's buffer, as postMessage with a transfer list does.
    structuredClone(mesh.positions, { transfer: [mesh.positions.buffer] });
    expect(mesh.positions.length).toBe(0);
    const h: Hit = { t: 0, prim: 0, u: 0, v: 0 };
    const w: Hit = { t: 0, prim: 0, u: 0, v: 0 };
    let hits = 0;
    for (const ray of randomRays(78, 200)) {
      const c = zeroCounters();
      const cw = zeroCounters();
      closestHit(bvh, copy, ray, h, { counters: c });
      engine.rays.closestHit(bvh, ray, w, { counters: cw });
      expect(w).toEqual(h);
      expect(cw).toEqual(c);
      if (h.prim >= 0) hits++;
      const ca = zeroCounters();
      const cwa = zeroCounters();
      expect(engine.rays.anyHit(bvh, ray, { triangle: 'moller', counters: cwa })).toBe(
        anyHit(bvh, copy, ray, { triangle: 'moller', counters: ca }),
      );
      expect(cwa).toEqual(ca);
    }
    expect(hits).toBeGreaterThan(20);
    // Without the leaf triangles and without a mesh there is nothing to intersect: a clear error.
    const bare = buildBVH(copy);
    bare.leafTriangles = undefined;
    expect(() => core.closestHit(bare, null, randomRays(1, 1)[0], h)).toThrow(/leafTriangles/);
  });
});

describe('WASM per-ray queries after a refit', () => {
  it('follow the moved boxes and triangles, as the TS core on the same boxes', () => {
    const mesh = randomMesh(91, 150, false, true);
    const bvh = core.build(mesh, { strategy: 'sah-binned' });
    const rays = randomRays(92, 60);
    const h: Hit = { t: 0, prim: 0, u: 0, v: 0 };
    for (const ray of rays) core.closestHit(bvh, mesh, ray, h); // resident, single-ray region placed
    // Move and grow the mesh (the root box, so the rays' box padding, changes), refit in WASM.
    for (let i = 0; i < mesh.positions.length; i++) mesh.positions[i] = mesh.positions[i] * 3 + 0.1 * Math.sin(i);
    core.refit(bvh, mesh);
    // The TS reference: a fresh tree object with the refitted nodes (no derived data cached from before the move).
    const fresh: BVH = { ...bvh, buffer: bvh.buffer.slice(0), leafTriangles: undefined };
    fresh.f32 = new Float32Array(fresh.buffer);
    fresh.u32 = new Uint32Array(fresh.buffer);
    const scaled = rays.map((r) => ({ ...r, ox: r.ox * 3, oy: r.oy * 3, oz: r.oz * 3 }));
    let hits = 0;
    for (const ray of scaled) {
      const c = zeroCounters();
      const cw = zeroCounters();
      const w: Hit = { t: 0, prim: 0, u: 0, v: 0 };
      closestHit(fresh, mesh, ray, h, { counters: c });
      core.closestHit(bvh, mesh, ray, w, { counters: cw });
      expect(w).toEqual(h);
      expect(cw).toEqual(c);
      if (h.prim >= 0) hits++;
    }
    expect(hits).toBeGreaterThan(5);
  });
});

describe('WASM heatmap equals computeHeatmap', () => {
  const req: HeatmapRequest = {
    width: 61,
    height: 47,
    origin: [-0.02, 0.11, 0.32],
    corners: [-0.1, 0.09, -0.3, 0.08, 0.09, -0.3, -0.1, -0.1, -0.3, 0.08, -0.1, -0.3],
  };

  it('on the bunny, for every builder, pixel for pixel and in the totals', () => {
    for (const bvh of treesOf(bunnyMesh, 4)) {
      const ts = computeHeatmap(bvh, bunnyMesh, req);
      const wasm = core.heatmap(bvh, bunnyMesh, req);
      expect(wasm.totals).toEqual(ts.totals);
      expect(wasm.boxTests).toEqual(ts.boxTests);
      expect(wasm.triangleTests).toEqual(ts.triangleTests);
      expect(wasm.hit).toEqual(ts.hit);
      expect(ts.totals.hits).toBeGreaterThan(500);
      expect(ts.totals.hits).toBeLessThan(req.width * req.height);
    }
  });

  it('an image larger than one WASM call (several row chunks), through the engine without the mesh', () => {
    const big: HeatmapRequest = { ...req, width: 300, height: 250 };
    const bvh = core.build(bunnyMesh, { strategy: 'sah-binned' });
    bvh.leafTriangles = gatherLeafTriangles(bunnyMesh, bvh.primIndices, new Float32Array(9 * bvh.primIndices.length));
    const progress: number[] = [];
    const wasm = core.heatmap(bvh, null, big, (f) => progress.push(f));
    const ts = computeHeatmap(bvh, bunnyMesh, big);
    expect(progress.length).toBeGreaterThan(1);
    expect(progress[progress.length - 1]).toBe(1);
    expect(wasm.totals).toEqual(ts.totals);
    expect(wasm.boxTests).toEqual(ts.boxTests);
    expect(wasm.triangleTests).toEqual(ts.triangleTests);
    expect(wasm.hit).toEqual(ts.hit);
    expect(engine.rays.heatmap(bvh, big).boxTests).toEqual(ts.boxTests);
  });

  it('bad requests get the core heatmap errors', () => {
    const bvh = buildBVH(bunnyMesh);
    expect(() => core.heatmap(bvh, bunnyMesh, { ...req, width: 0 })).toThrow(/positive integers/);
    expect(() => core.heatmap(bvh, bunnyMesh, { ...req, width: 1000, height: 1000 })).toThrow(/exceeds the limit/);
    expect(() => core.heatmap(bvh, bunnyMesh, { ...req, corners: [1, 2, 3] })).toThrow(/corner directions/);
  });
});
