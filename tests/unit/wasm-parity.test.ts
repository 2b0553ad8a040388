/**
 * Parity of the WASM core (src/wasm) with the TypeScript core (src/core): the same inputs through both give
 * bit-identical trees (median and binned SAH, every node word and primIndices), identical closest hits (t bits and
 * triangle), any-hits and traversal counters, and a tree built by either core traced by the other gives the same
 * hits. Random meshes (fast-check) include degenerate triangles, coincident vertices, +-0 coordinates and
 * axis-parallel rays.
 */
import bunny from 'bunny';
import fc from 'fast-check';
import { beforeAll, describe, expect, it } from 'vitest';
import { anyHit, buildBVH, refit, traceClosestBatch, type Ray } from '../../src/core/index';
import type { BuildOptions, BVH, Mesh, Strategy, TriangleTest } from '../../src/core/types';
import { ensureWasmBuilt } from '../../src/wasm/ensure-built.mjs';
import { coherentBatch, createWasmCore, type WasmCore } from '../../src/wasm/wasm-core';
import { cameraRays, incoherentRays, type Box } from '../../src/cli/rays';

let core: WasmCore;
beforeAll(async () => {
  await ensureWasmBuilt();
  core = await createWasmCore();
}, 120_000);

const bunnyData = bunny as unknown as { positions: number[][]; cells: number[][] };
const bunnyMesh: Mesh = {
  positions: new Float32Array(bunnyData.positions.flat()),
  indices: new Uint32Array(bunnyData.cells.flat()),
};

/**
 * Node-by-node comparison of two trees: links and leaf/axis words bit for bit, box bounds as f32 values (+0 and -0
 * count as equal: the two builders may meet a +0 and a -0 coordinate in different orders, and every box test treats
 * them alike), primIndices, depth and SAH cost exactly.
 */
function expectSameTree(ts: BVH, wasm: BVH): void {
  expect(wasm.nodeCount).toBe(ts.nodeCount);
  expect(wasm.triangleCount).toBe(ts.triangleCount);
  const a = new Uint32Array(ts.buffer, 0, ts.nodeCount * 8);
  const b = new Uint32Array(wasm.buffer, 0, wasm.nodeCount * 8);
  const fa = new Float32Array(ts.buffer, 0, ts.nodeCount * 8);
  const fb = new Float32Array(wasm.buffer, 0, wasm.nodeCount * 8);
  for (let i = 0; i < a.length; i++) {
    const same = (i & 7) < 6 ? fa[i] === fb[i] : a[i] === b[i];
    if (!same) expect.fail(`node ${i >> 3} word ${i & 7}: ts 0x${a[i].toString(16)} wasm 0x${b[i].toString(16)}`);
  }
  expect(Array.from(wasm.primIndices)).toEqual(Array.from(ts.primIndices));
  expect(wasm.maxDepth).toBe(ts.maxDepth);
  expect(wasm.buildSahCost).toBe(ts.buildSahCost);
}

/** The bit patterns of f64 distances (so -0 / +0 and NaN payloads would show). */
const tBits = (a: Float64Array): bigint[] => Array.from(new BigUint64Array(a.buffer, a.byteOffset, a.length));

/** Closest hits through both cores on both trees; every combination must agree bit for bit. */
function expectSameHits(mesh: Mesh, tsTree: BVH, wasmTree: BVH, rays: Float64Array, triangle: TriangleTest): void {
  const n = rays.length / 6;
  const refT = new Float64Array(n);
  const refP = new Int32Array(n);
  const tsCounters = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
  traceClosestBatch(tsTree, mesh, rays, refT, refP, { triangle, counters: tsCounters });
  const combos: [string, BVH, 'ts' | 'wasm'][] = [
    ['wasm tree, wasm trace', wasmTree, 'wasm'],
    ['ts tree, wasm trace', tsTree, 'wasm'],
    ['wasm tree, ts trace', wasmTree, 'ts'],
  ];
  for (const [label, tree, by] of combos) {
    const t = new Float64Array(n);
    const p = new Int32Array(n);
    const counters = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
    if (by === 'wasm') core.traceClosest(tree, mesh, rays, t, p, { triangle, counters });
    else traceClosestBatch(tree, mesh, rays, t, p, { triangle, counters });
    expect(Array.from(p), label).toEqual(Array.from(refP));
    expect(tBits(t), label).toEqual(tBits(refT));
    expect(counters, label).toEqual(tsCounters);
  }
  // Without counters the WASM batch walks its four-wide entries, one ray at a time or several rays in flight: a
  // different visiting order, the same hits.
  const anyRef = new Uint8Array(n);
  for (const interleave of [false, true]) {
    core.interleaveRays = interleave;
    try {
      for (const tree of [wasmTree, tsTree]) {
        const t = new Float64Array(n);
        const p = new Int32Array(n);
        const label = `four-wide walk, interleaved ${interleave}`;
        core.traceClosest(tree, mesh, rays, t, p, { triangle });
        expect(Array.from(p), label).toEqual(Array.from(refP));
        expect(tBits(t), label).toEqual(tBits(refT));
        const h = new Uint8Array(n);
        core.traceAny(tree, mesh, rays, h, { triangle });
        for (let i = 0; i < n; i++) anyRef[i] = refP[i] >= 0 ? 1 : 0;
        expect(Array.from(h), label).toEqual(Array.from(anyRef));
      }
    } finally {
      core.interleaveRays = 'auto';
    }
  }
  // Any-hit: WASM batch against the TS single-ray query.
  const outHit = new Uint8Array(n);
  core.traceAny(wasmTree, mesh, rays, outHit, { triangle });
  const ray: Ray = { ox: 0, oy: 0, oz: 0, dx: 0, dy: 0, dz: 0, tMin: 0, tMax: Infinity };
  for (let i = 0; i < n; i++) {
    ray.ox = rays[6 * i];
    ray.oy = rays[6 * i + 1];
    ray.oz = rays[6 * i + 2];
    ray.dx = rays[6 * i + 3];
    ray.dy = rays[6 * i + 4];
    ray.dz = rays[6 * i + 5];
    const expected = anyHit(tsTree, mesh, ray, { triangle }) ? 1 : 0;
    if (outHit[i] !== expected) expect.fail(`any-hit of ray ${i}: ts ${expected}, wasm ${outHit[i]}`);
    // Any hit exists exactly when a closest hit does.
    expect(expected).toBe(refP[i] >= 0 ? 1 : 0);
  }
}

/** Deterministic pseudo-random rays through the box of a mesh (LCG, so failures reproduce). */
function raysThrough(mesh: Mesh, n: number, seed: number): Float64Array {
  const p = mesh.positions;
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < p.length; i++) {
    lo[i % 3] = Math.min(lo[i % 3], p[i]);
    hi[i % 3] = Math.max(hi[i % 3], p[i]);
  }
  let s = seed >>> 0 || 1;
  const rnd = (): number => (s = (Math.imul(s, 1664525) + 1013904223) >>> 0) / 2 ** 32;
  const rays = new Float64Array(6 * n);
  for (let i = 0; i < n; i++) {
    const o = [0, 1, 2].map((k) => lo[k] + (rnd() * 3 - 1) * (hi[k] - lo[k] || 1));
    const target = [0, 1, 2].map((k) => lo[k] + rnd() * (hi[k] - lo[k]));
    const d = [0, 1, 2].map((k) => target[k] - o[k]);
    // Every fourth ray is axis-parallel (two zero components, one of them -0).
    if (i % 4 === 3) {
      const axis = i % 3;
      for (let k = 0; k < 3; k++) if (k !== axis) d[k] = k === (axis + 1) % 3 ? -0 : 0;
    }
    rays.set([...o, ...d], 6 * i);
  }
  return rays;
}

const STRATEGIES: Strategy[] = ['median', 'sah-binned', 'lbvh'];

describe('WASM core: identical trees on the bunny', () => {
  const params: BuildOptions[] = [
    {},
    { maxLeafSize: 1 },
    { maxLeafSize: 8, bins: 2 },
    { bins: 64, costTraversal: 0.3, costTriangle: 2 },
    { bins: 256, maxLeafSize: 16, costTraversal: 4 },
  ];
  for (const strategy of STRATEGIES) {
    for (const p of params) {
      it(`${strategy} ${JSON.stringify(p)}`, () => {
        const opts = { ...p, strategy };
        expectSameTree(buildBVH(bunnyMesh, opts), core.build(bunnyMesh, opts));
      });
    }
  }

  it('same hits, any-hits and counters for both trees through both cores (watertight and Moller)', () => {
    const rays = raysThrough(bunnyMesh, 3000, 7);
    for (const strategy of STRATEGIES) {
      const tsTree = buildBVH(bunnyMesh, { strategy });
      const wasmTree = core.build(bunnyMesh, { strategy });
      expectSameHits(bunnyMesh, tsTree, wasmTree, rays, 'watertight');
      expectSameHits(bunnyMesh, tsTree, wasmTree, rays, 'moller');
    }
  });

  it('the scalar box-test path (SIMD off) gives the same hits and counters too', () => {
    const rays = raysThrough(bunnyMesh, 2000, 11);
    core.simdBoxes = false;
    try {
      const wasmTree = core.build(bunnyMesh, { strategy: 'sah-binned' });
      expectSameHits(bunnyMesh, buildBVH(bunnyMesh, { strategy: 'sah-binned' }), wasmTree, rays, 'watertight');
    } finally {
      core.simdBoxes = true;
    }
  });

  it('refit gives the same boxes as the TS refit after the vertices move', () => {
    const moved: Mesh = { positions: bunnyMesh.positions.slice(), indices: bunnyMesh.indices };
    const tsTree = buildBVH(moved, { strategy: 'sah-binned' });
    const wasmTree = core.build(moved, { strategy: 'sah-binned' });
    // Trace once first, so the resident traversal data exists and the refit has to update it.
    const before = raysThrough(moved, 500, 3);
    expectSameHits(moved, tsTree, wasmTree, before, 'watertight');
    for (let i = 0; i < moved.positions.length; i++) moved.positions[i] += 0.01 * Math.sin(i * 0.37);
    const a = refit(tsTree, moved);
    const b = core.refit(wasmTree, moved);
    expect(b).toEqual(a);
    expect(Array.from(new Uint32Array(wasmTree.buffer))).toEqual(Array.from(new Uint32Array(tsTree.buffer)));
    // The WASM refit keeps the leaf-order triangle copy in WASM memory; a JS copy, when present, must be fresh.
    if (wasmTree.leafTriangles !== undefined) {
      expect(Array.from(wasmTree.leafTriangles)).toEqual(Array.from(tsTree.leafTriangles ?? []));
    }
    // The resident scene was refitted too: hits after the move still agree.
    expectSameHits(moved, tsTree, wasmTree, raysThrough(moved, 500, 3), 'watertight');
    expectSameHits(moved, tsTree, wasmTree, raysThrough(moved, 500, 4), 'moller');
  });

  it('the traversal entries follow a refit (large motion: stale boxes would change the hits and counters)', () => {
    const moved: Mesh = { positions: bunnyMesh.positions.slice(), indices: bunnyMesh.indices };
    const tsTree = buildBVH(moved, { strategy: 'sah-binned' });
    const wasmTree = core.build(moved, { strategy: 'sah-binned' });
    const n = 400;
    const t = new Float64Array(n);
    const p = new Int32Array(n);
    const counters = () => ({ boxTests: 0, triangleTests: 0, nodesVisited: 0 });
    // A counted and an uncounted batch on this tree only (another tree would take its place in WASM memory): its
    // binary and four-wide entries now exist, and the refit below must not leave them stale.
    const before = raysThrough(moved, n, 5);
    core.traceClosest(wasmTree, moved, before, t, p, { counters: counters() });
    core.traceClosest(wasmTree, moved, before, t, p);
    // Stretch along x and shift the upper half: most boxes change a lot.
    for (let i = 0; i < moved.positions.length; i += 3) {
      moved.positions[i] *= 1.7;
      if (moved.positions[i + 1] > 0.1) moved.positions[i + 2] += 0.05;
    }
    expect(core.refit(wasmTree, moved)).toEqual(refit(tsTree, moved));
    const rays = raysThrough(moved, n, 6);
    const refT = new Float64Array(n);
    const refP = new Int32Array(n);
    const refC = counters();
    traceClosestBatch(tsTree, moved, rays, refT, refP, { counters: refC });
    expect(refP.some((x) => x >= 0)).toBe(true);
    for (const mode of ['counted (binary entries)', 'uncounted (four-wide entries)', 'in flight']) {
      const c = mode.startsWith('counted') ? counters() : null;
      core.interleaveRays = mode === 'in flight';
      core.traceClosest(wasmTree, moved, rays, t, p, { counters: c });
      core.interleaveRays = 'auto';
      expect(Array.from(p), mode).toEqual(Array.from(refP));
      expect(tBits(t), mode).toEqual(tBits(refT));
      if (c !== null) expect(c, mode).toEqual(refC);
    }
  });
});

// ---- property-based: random meshes with degenerate triangles, coincident vertices and signed zeros ----

const coord = fc.oneof(
  { weight: 3, arbitrary: fc.integer({ min: -4, max: 4 }).map((k) => k / 2) },
  { weight: 1, arbitrary: fc.constantFrom(0, -0) },
  { weight: 2, arbitrary: fc.double({ min: -10, max: 10, noNaN: true }).map((x) => Math.fround(x)) },
);
const vertex = fc.tuple(coord, coord, coord);

const meshArb: fc.Arbitrary<Mesh> = fc
  .record({
    verts: fc.array(vertex, { minLength: 3, maxLength: 24 }),
    tris: fc.array(fc.tuple(fc.nat(), fc.nat(), fc.nat(), fc.nat({ max: 5 })), { minLength: 1, maxLength: 60 }),
    indexed: fc.boolean(),
  })
  .map(({ verts, tris, indexed }) => {
    const nv = verts.length;
    // kind 0: a zero-area triangle (repeated vertex); the rest pick any three vertices.
    const idx = tris.flatMap(([a, b, c, kind]) => (kind === 0 ? [a % nv, a % nv, c % nv] : [a % nv, b % nv, c % nv]));
    const positions = new Float32Array(verts.flat());
    if (indexed) return { positions, indices: new Uint32Array(idx) };
    return {
      positions: new Float32Array(idx.flatMap((v) => [...positions.subarray(3 * v, 3 * v + 3)])),
      indices: null,
    };
  });

// Ray components are any doubles (the batch layout is f64: most are no f32 value), vertices f32 values.
const rayComp = fc.oneof(
  { weight: 1, arbitrary: fc.constantFrom(0, -0) },
  { weight: 3, arbitrary: fc.double({ min: -12, max: 12, noNaN: true }) },
  { weight: 1, arbitrary: fc.integer({ min: -4, max: 4 }).map((k) => k / 2) },
);
const raysArb = fc.array(fc.tuple(rayComp, rayComp, rayComp, rayComp, rayComp, rayComp), {
  minLength: 1,
  maxLength: 40,
});

const buildArb = fc.record({
  strategy: fc.constantFrom<Strategy>('median', 'sah-binned', 'lbvh'),
  bins: fc.integer({ min: 2, max: 24 }),
  maxLeafSize: fc.integer({ min: 1, max: 6 }),
  costTraversal: fc.constantFrom(0, 0.5, 1, 3),
  costTriangle: fc.constantFrom(0.25, 1, 2),
});

describe('WASM core: property-based parity with the TS core', () => {
  it('identical trees for random meshes and build parameters', () => {
    fc.assert(
      fc.property(meshArb, buildArb, (mesh, opts) => {
        expectSameTree(buildBVH(mesh, opts), core.build(mesh, opts));
      }),
      { numRuns: 300 },
    );
  });

  it('identical hits (both trees, both cores, both triangle tests) for random meshes and rays', () => {
    fc.assert(
      fc.property(
        meshArb,
        buildArb,
        raysArb,
        fc.constantFrom<TriangleTest>('watertight', 'moller'),
        (mesh, opts, r, test) => {
          const rays = new Float64Array(r.flat());
          const tsTree = buildBVH(mesh, opts);
          const wasmTree = core.build(mesh, opts);
          expectSameHits(mesh, tsTree, wasmTree, rays, test);
        },
      ),
      { numRuns: 200 },
    );
  });

  it('identical trees and hits on larger random triangle soups (deeper trees, all bin counts in play)', () => {
    fc.assert(
      fc.property(fc.integer({ min: 200, max: 3000 }), fc.integer({ min: 1, max: 1e9 }), buildArb, (n, seed, opts) => {
        let s = seed;
        const rnd = (): number => (s = (Math.imul(s, 1664525) + 1013904223) >>> 0) / 2 ** 32;
        const positions = new Float32Array(9 * n);
        for (let t = 0; t < n; t++) {
          const c = [rnd() * 10, rnd() * 10, rnd() * 10];
          for (let k = 0; k < 9; k++) positions[9 * t + k] = c[k % 3] + (rnd() - 0.5) * 0.5;
        }
        const mesh: Mesh = { positions, indices: null };
        const tsTree = buildBVH(mesh, opts);
        const wasmTree = core.build(mesh, opts);
        expectSameTree(tsTree, wasmTree);
        expectSameHits(mesh, tsTree, wasmTree, raysThrough(mesh, 200, seed), 'watertight');
      }),
      { numRuns: 15 },
    );
  });
});

describe('WASM core: edge cases', () => {
  it('an empty mesh gives an empty tree and misses', () => {
    const empty: Mesh = { positions: new Float32Array(0), indices: new Uint32Array(0) };
    const tree = core.build(empty, { strategy: 'sah-binned' });
    expect(tree.nodeCount).toBe(0);
    const t = new Float64Array(1);
    const p = new Int32Array(1);
    expect(core.traceClosest(tree, empty, new Float64Array([0, 0, 0, 1, 0, 0]), t, p)).toBe(0);
    expect(p[0]).toBe(-1);
    expect(t[0]).toBe(Infinity);
  });

  it('a tree without its depth (made elsewhere) is answered by every walk', () => {
    const tsTree = buildBVH(bunnyMesh, { strategy: 'sah-binned' });
    const depth = tsTree.maxDepth;
    const bare: BVH = { ...tsTree, maxDepth: undefined, leafTriangles: undefined };
    const rays = raysThrough(bunnyMesh, 300, 9);
    const refT = new Float64Array(300);
    const refP = new Int32Array(300);
    traceClosestBatch(tsTree, bunnyMesh, rays, refT, refP);
    for (const interleave of [false, true]) {
      core.interleaveRays = interleave;
      const t = new Float64Array(300);
      const p = new Int32Array(300);
      core.traceClosest(bare, bunnyMesh, rays, t, p);
      core.interleaveRays = 'auto';
      expect(Array.from(p)).toEqual(Array.from(refP));
      expect(tBits(t)).toEqual(tBits(refT));
    }
    expect(depth).toBeGreaterThan(5);
  });

  it('bad meshes get the TS core error naming the bad index', () => {
    const bad: Mesh = { positions: new Float32Array(9), indices: new Uint32Array([0, 1, 7]) };
    expect(() => core.build(bad)).toThrow(/index 2 \(triangle 0\) is 7, out of range for 3 vertices/);
    const nan: Mesh = { positions: new Float32Array([0, 0, 0, 1, NaN, 0, 0, 1, 0]), indices: null };
    expect(() => core.build(nan)).toThrow(/vertex 1 has a NaN coordinate/);
  });

  it('strategies the WASM core does not build are refused with a clear error', () => {
    expect(() => core.build(bunnyMesh, { strategy: 'sah-sweep' })).toThrow(
      /WASM core builds 'median', 'sah-binned' and 'lbvh' trees, not 'sah-sweep'/,
    );
  });
});

describe('coherentBatch (picks one ray at a time or several in flight)', () => {
  const box: Box = { min: [-1, -2, -3], max: [4, 5, 6] };
  it('camera rays are coherent, whatever the image width', () => {
    // Images 256 to 512 pixels wide (60 degree field: under 0.25 degree between neighbours); the square ones have
    // row ends that evenly spaced samples would all fall on.
    for (const n of [65536, 100000, 262144]) expect(coherentBatch(cameraRays(box, n), n), `${n}`).toBe(true);
  });
  it('a coarse image (2 degrees between neighbouring rays) is not coherent', () => {
    expect(coherentBatch(cameraRays(box, 1024), 1024)).toBe(false);
  });
  it('incoherent rays are not', () => {
    for (const n of [100, 4096, 100000]) expect(coherentBatch(incoherentRays(box, n, 3), n), `${n}`).toBe(false);
  });
  it('parallel rays from scattered origins are not (their nodes differ)', () => {
    const n = 1000;
    const rays = new Float64Array(6 * n);
    for (let i = 0; i < n; i++) rays.set([Math.sin(i) * 5, Math.cos(i * 1.3) * 5, 10, 0, 0, -1], 6 * i);
    expect(coherentBatch(rays, n)).toBe(false);
  });
  it('a single ray counts as coherent', () => {
    expect(coherentBatch(new Float64Array([0, 0, 0, 1, 0, 0]), 1)).toBe(true);
  });
});
