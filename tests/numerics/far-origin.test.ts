/**
 * Hard cases: rays far from the origin, in f64. Closed meshes (a tessellated cube and an icosphere, f32 vertices)
 * translated by 1e5, 1e6 and 1e7, rays from inside whose origins are doubles that are no f32 value (offsets such as
 * 0.01 and 0.03 added), aimed exactly (f64) at every vertex and edge midpoint, where the target sits at t = 1, and
 * at every triangle's centroid. Through every builder, both triangle tests, both cores and every batch and
 * single-ray path, t must agree with the float64 reference (src/core/testing/reference.ts, independent of the cores)
 * within the far-origin bound of docs/numerics.md: 2^-40 (|t| + sum |v_i - o| |N| / |d.N|), which depends on the
 * distances from the ray origin to the vertices and not on how far the scene sits from the origin. An f32 ray
 * origin would miss it by far (at 1e5 the f32 spacing is 1/128, at 1e7 one unit).
 * Then fast-check: on random rays with f64 origins, the batch queries and the one-ray queries return the same t,
 * bit for bit, in both cores.
 */
import fc from 'fast-check';
import { beforeAll, describe, expect, it } from 'vitest';
import { anyHit, bruteForceClosestHit, closestHit, traceClosestBatch } from '../../src/core/index';
import {
  BORDER,
  classifyTriangle,
  crossesAtTarget,
  edgeAndVertexRays,
  F64_TOLERANCE,
  HIT,
  icosphere,
  isClosedOriented,
  judgePrepared,
  prepareJudge,
  tessellatedCube,
  transformMesh,
  type JudgeSummary,
  type RefRay,
} from '../../src/core/testing';
import type { BVH, Mesh, Strategy, TriangleTest } from '../../src/core/types';
import { ensureWasmBuilt } from '../../src/wasm/ensure-built.mjs';
import { createWasmCore, type WasmCore } from '../../src/wasm/wasm-core';
import { CONFIGS, fmtRay, newHit, treeFor } from './harness';

/** Spacing of f32 values at magnitude x (one unit in the last place). */
const f32Spacing = (x: number): number => 2 ** (Math.floor(Math.log2(Math.abs(x))) - 23);

interface FarScene {
  name: string;
  mesh: Mesh;
  /** Translation (exact in f32): the mesh's centre. */
  centre: [number, number, number];
  /** Size of the mesh (cube half side, sphere radius). */
  size: number;
  /** Ray origins inside the mesh: doubles that are no f32 value. */
  origins: [number, number, number][];
}

/**
 * A scene translated by D along (1, -1.25, 0.5). The cube's grid (steps of size/2) stays exact in f32 when the size
 * is at least two f32 spacings at the translation; the icosphere is made 2^12 spacings wide, so quantizing its
 * vertices to the f32 grid moves them by 2^-13 of its radius and it stays convex and closed.
 */
function farScene(kind: 'cube' | 'icosphere', D: number): FarScene {
  const centre: [number, number, number] = [D, -1.25 * D, 0.5 * D];
  const ulp = f32Spacing(1.25 * D);
  const size = kind === 'cube' ? Math.max(1, 2 * ulp) : 4096 * ulp;
  const base = kind === 'cube' ? tessellatedCube(4) : icosphere(2);
  const mesh = transformMesh(base, size, ...centre);
  const origins: [number, number, number][] = [
    [centre[0] + 0.01, centre[1] - 0.02, centre[2] + 0.03],
    [centre[0] - 0.25 * size + 0.03, centre[1] + 0.125 * size + 0.01, centre[2] - 0.375 * size - 0.02],
  ];
  return { name: `${kind} at ${D.toExponential(0)}`, mesh, centre, size, origins };
}

const scenes: FarScene[] = [1e5, 1e6, 1e7].flatMap((D) => [farScene('cube', D), farScene('icosphere', D)]);

/** A ray aimed at a target at t = 1: a vertex or edge midpoint (from edgeAndVertexRays) or a triangle centroid. */
interface TargetRay extends RefRay {
  kind: 'vertex' | 'edge' | 'centroid';
  /** The ray really crosses the surface at its target (crossesAtTarget; always for centroids). */
  crossing: boolean;
}

function targetRays(scene: FarScene): TargetRay[] {
  const { mesh } = scene;
  const out: TargetRay[] = [];
  const p = mesh.positions;
  const ix = mesh.indices as Uint32Array;
  for (const o of scene.origins) {
    for (const r of edgeAndVertexRays(mesh, o, [0.5])) out.push({ ...r, crossing: crossesAtTarget(mesh, r) });
    for (let f = 0; f < ix.length; f += 3) {
      const c = [0, 1, 2].map((k) => (p[3 * ix[f] + k] + p[3 * ix[f + 1] + k] + p[3 * ix[f + 2] + k]) / 3);
      out.push({
        ox: o[0],
        oy: o[1],
        oz: o[2],
        dx: c[0] - o[0],
        dy: c[1] - o[1],
        dz: c[2] - o[2],
        tMin: 0,
        tMax: Infinity,
        kind: 'centroid',
        crossing: true,
      });
    }
  }
  return out;
}

/** A scene's target rays with what is computed once for all configs: the judge's summaries, brute-force leaks. */
interface SceneRays {
  rays: TargetRay[];
  summaries: JudgeSummary[];
  bruteLeaks: Map<TriangleTest, number>;
}
const raysCache = new Map<string, SceneRays>();
function raysOf(scene: FarScene): SceneRays {
  let r = raysCache.get(scene.name);
  if (!r) {
    const rays = targetRays(scene);
    const summaries = rays.map((ray) => prepareJudge(scene.mesh, ray, F64_TOLERANCE));
    raysCache.set(scene.name, (r = { rays, summaries, bruteLeaks: new Map() }));
  }
  return r;
}

/** Leaks of brute force (every triangle, the same triangle test) on a scene's crossing vertex and edge rays. */
function bruteLeaksOf(scene: FarScene, test: TriangleTest): number {
  const sr = raysOf(scene);
  let n = sr.bruteLeaks.get(test);
  if (n === undefined) {
    n = 0;
    const b = newHit();
    for (const r of sr.rays) {
      if (!r.crossing || r.kind === 'centroid') continue;
      if (leaksPast(scene.mesh, r, bruteForceClosestHit(scene.mesh, r, b, test), b.t, b.prim)) n++;
    }
    sr.bruteLeaks.set(test, n);
  }
  return n;
}

const flatOf = (rays: RefRay[]): Float64Array => {
  const flat = new Float64Array(rays.length * 6);
  rays.forEach((r, i) => flat.set([r.ox, r.oy, r.oz, r.dx, r.dy, r.dz], 6 * i));
  return flat;
};

/**
 * Checks one answer (hit, t, prim) for a target ray; returns what is wrong or null. A hit must be a HIT or BORDER
 * triangle for the reference at f64 tolerance, with |t - t_ref| and |t - 1| within that triangle's tErr (the
 * doc's bound; the target lies on the triangle, so its plane crossing is t = 1 up to the rounding of d = target - o,
 * which tErr covers), and pass the reference's judge. A miss is wrong for a watertight test on a crossing ray and
 * for a centroid ray with either test; otherwise (Moller at an edge or vertex) it is that test's documented leak.
 */
function checkAnswer(
  mesh: Mesh,
  r: TargetRay,
  summary: JudgeSummary,
  ok: boolean,
  t: number,
  prim: number,
  test: TriangleTest,
): string | null {
  if (!ok) {
    if (r.kind === 'centroid' || (r.crossing && test === 'watertight')) return `${r.kind} ray missed`;
    return null;
  }
  const v = classifyTriangle(mesh, prim, r, F64_TOLERANCE);
  if (v.status !== HIT && v.status !== BORDER) return `reported triangle ${prim} is not hit (status ${v.status})`;
  if (!(Math.abs(t - v.t) <= v.tErr)) return `t ${t} vs reference ${v.t}: off by ${t - v.t}, bound ${v.tErr}`;
  if (r.crossing && !(Math.abs(t - 1) <= v.tErr)) return `t ${t} vs 1 at the target: bound ${v.tErr}`;
  return judgePrepared(mesh, r, summary, { hit: ok, t, prim }, F64_TOLERANCE);
}

/** A miss, or a hit farther than the target (t = 1) by more than the reported triangle's t bound. */
function leaksPast(mesh: Mesh, r: RefRay, ok: boolean, t: number, prim: number): boolean {
  return !ok || t - 1 > classifyTriangle(mesh, prim, r, F64_TOLERANCE).tErr;
}

describe('far-origin: the scenes', () => {
  for (const scene of scenes) {
    it(`far-origin/${scene.name}/closed, f32-exact placement, origins that are no f32 value`, () => {
      expect(isClosedOriented(scene.mesh)).toBe(true);
      for (const o of scene.origins) for (const x of o) expect(Math.fround(x)).not.toBe(x);
      // The mesh is at least four f32 spacings wide: an f32 origin could err by up to 1/8 of it.
      expect(scene.size / f32Spacing(scene.centre[1])).toBeGreaterThanOrEqual(2);
      const { rays } = raysOf(scene);
      // Nearly every vertex and edge ray crosses the surface at its target (a convex mesh seen from inside).
      const aimed = rays.filter((r) => r.kind !== 'centroid');
      expect(aimed.filter((r) => r.crossing).length).toBeGreaterThan(0.95 * aimed.length);
    });
  }
});

describe('far-origin: TypeScript core', () => {
  for (const scene of scenes) {
    for (const cfg of CONFIGS) {
      it(`far-origin/${scene.name}/inside rays at vertices, edge midpoints and centroids/${cfg.name}`, () => {
        const { rays, summaries } = raysOf(scene);
        const bvh = treeFor(scene.mesh, cfg.strategy);
        const hit = newHit();
        const wrong: string[] = [];
        let leaks = 0;
        const outT = new Float64Array(rays.length);
        const outP = new Int32Array(rays.length);
        traceClosestBatch(bvh, scene.mesh, flatOf(rays), outT, outP, { triangle: cfg.triangle });
        rays.forEach((r, i) => {
          const ok = closestHit(bvh, scene.mesh, r, hit, { triangle: cfg.triangle });
          const why = checkAnswer(scene.mesh, r, summaries[i], ok, hit.t, hit.prim, cfg.triangle);
          if (why) wrong.push(`${r.kind} ${fmtRay(r)}: ${why}`);
          if (!Object.is(outT[i], ok ? hit.t : Infinity) || outP[i] !== (ok ? hit.prim : -1)) {
            wrong.push(`${fmtRay(r)}: batch ${outT[i]}/${outP[i]} vs closestHit ${hit.t}/${hit.prim}`);
          }
          if (anyHit(bvh, scene.mesh, r, { triangle: cfg.triangle }) !== ok) wrong.push(`${fmtRay(r)}: anyHit`);
          // A leak: a miss, or a hit beyond the target by more than the bound.
          if (r.crossing && r.kind !== 'centroid' && leaksPast(scene.mesh, r, ok, hit.t, hit.prim)) leaks++;
        });
        expect(wrong.slice(0, 5), `${wrong.length} of ${rays.length} wrong`).toEqual([]);
        // The tree never changes which rays leak (Moller-Trumbore at edges and vertices: measured, not asserted).
        expect(leaks).toBe(bruteLeaksOf(scene, cfg.triangle));
        if (cfg.triangle === 'watertight') expect(leaks).toBe(0);
        else console.info(`[measured] far-origin/${scene.name}/${cfg.name}: Moller leaks ${leaks}`);
      });
    }
  }
});

describe('far-origin: WASM core', () => {
  let core: WasmCore;
  beforeAll(async () => {
    await ensureWasmBuilt();
    core = await createWasmCore();
  });
  const WASM_BUILDS: readonly Strategy[] = ['median', 'sah-binned', 'lbvh'];
  /** The WASM core's own tree for the strategies it builds; the TS tree for sah-sweep (as the WASM engine does). */
  const wasmTrees = new Map<string, BVH>();
  const wasmTree = (scene: FarScene, strategy: Strategy): BVH => {
    const key = `${scene.name}/${strategy}`;
    let t = wasmTrees.get(key);
    if (!t) {
      t = WASM_BUILDS.includes(strategy) ? core.build(scene.mesh, { strategy }) : treeFor(scene.mesh, strategy);
      wasmTrees.set(key, t);
    }
    return t;
  };
  for (const scene of scenes) {
    for (const cfg of CONFIGS) {
      it(`far-origin/${scene.name}/WASM batch (every walk) and one-ray queries/${cfg.name}`, () => {
        const { rays, summaries } = raysOf(scene);
        const flat = flatOf(rays);
        const n = rays.length;
        const bvh = wasmTree(scene, cfg.strategy);
        const opts = { triangle: cfg.triangle };
        const walks: [string, () => void][] = [
          ['four-wide, one ray at a time', () => (core.interleaveRays = false)],
          ['four-wide, rays in flight', () => (core.interleaveRays = true)],
        ];
        const results: [string, Float64Array, Int32Array][] = [];
        for (const [label, set] of walks) {
          set();
          const t = new Float64Array(n);
          const p = new Int32Array(n);
          core.traceClosest(bvh, scene.mesh, flat, t, p, opts);
          results.push([label, t, p]);
        }
        core.interleaveRays = 'auto';
        const counted = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
        const ct = new Float64Array(n);
        const cp = new Int32Array(n);
        core.traceClosest(bvh, scene.mesh, flat, ct, cp, { ...opts, counters: counted });
        results.push(['binary, counted', ct, cp]);
        const any = new Uint8Array(n);
        core.traceAny(bvh, scene.mesh, flat, any, opts);
        const hit = newHit();
        const wrong: string[] = [];
        rays.forEach((r, i) => {
          const ok = core.closestHit(bvh, scene.mesh, r, hit, opts);
          const why = checkAnswer(scene.mesh, r, summaries[i], ok, hit.t, hit.prim, cfg.triangle);
          if (why) wrong.push(`${r.kind} ${fmtRay(r)}: ${why}`);
          for (const [label, t, p] of results) {
            if (!Object.is(t[i], ok ? hit.t : Infinity) || p[i] !== (ok ? hit.prim : -1)) {
              wrong.push(`${fmtRay(r)}: ${label} ${t[i]}/${p[i]} vs closestHit ${hit.t}/${hit.prim}`);
            }
          }
          if (any[i] !== (ok ? 1 : 0)) wrong.push(`${fmtRay(r)}: traceAny ${any[i]}`);
        });
        expect(wrong.slice(0, 5), `${wrong.length} of ${n} wrong`).toEqual([]);
      });
    }
  }
});

// ---- fast-check: batch vs one-ray queries, bit for bit, on random rays with f64 origins ----

/** Random rays near a far scene: origins within 3 sizes of its centre (any double), aimed into the mesh. */
const rayArb = (scene: FarScene): fc.Arbitrary<[number, number, number, number, number, number]> => {
  // Doubles in [1, 2) share one exponent, so fc.double samples them uniformly with all 52 fraction bits (over a
  // range across exponents it favours tiny magnitudes, which would put most origins on the f32 centre).
  const unit = fc.double({ min: 1, max: 2, maxExcluded: true, noNaN: true });
  const off = unit.map((x) => (x - 1.5) * 6);
  // Targets inside both meshes (within half a size of the centre), so a ray that is not axis-parallel hits.
  const aim = unit.map((x) => x - 1.5);
  return fc
    .tuple(off, off, off, aim, aim, aim, fc.integer({ min: 0, max: 11 }))
    .map(([a, b, c, x, y, z, axisParallel]) => {
      const s = scene.size;
      const o = [scene.centre[0] + a * s, scene.centre[1] + b * s, scene.centre[2] + c * s];
      const d = [scene.centre[0] + x * s - o[0], scene.centre[1] + y * s - o[1], scene.centre[2] + z * s - o[2]];
      // One ray in four along an axis (two zero components): the slab tests' infinite inverses.
      if (axisParallel < 3) for (let k = 0; k < 3; k++) if (k !== axisParallel) d[k] = k % 2 ? -0 : 0;
      return [o[0], o[1], o[2], d[0], d[1], d[2]];
    });
};

describe('far-origin: batch and one-ray queries agree bit for bit (fast-check)', () => {
  let core: WasmCore;
  beforeAll(async () => {
    await ensureWasmBuilt();
    core = await createWasmCore();
  });
  for (const scene of scenes) {
    for (const cfg of CONFIGS) {
      it(`far-origin/${scene.name}/random f64 rays: batch t equals closestHit t/${cfg.name}`, () => {
        const bvh = treeFor(scene.mesh, cfg.strategy);
        const opts = { triangle: cfg.triangle };
        let hits = 0;
        let total = 0;
        fc.assert(
          fc.property(fc.array(rayArb(scene), { minLength: 1, maxLength: 48 }), (rs) => {
            const flat = new Float64Array(rs.flat());
            const n = rs.length;
            const tsT = new Float64Array(n);
            const tsP = new Int32Array(n);
            traceClosestBatch(bvh, scene.mesh, flat, tsT, tsP, opts);
            const wT = new Float64Array(n);
            const wP = new Int32Array(n);
            const iT = new Float64Array(n);
            const iP = new Int32Array(n);
            core.interleaveRays = false;
            core.traceClosest(bvh, scene.mesh, flat, wT, wP, opts);
            core.interleaveRays = true;
            core.traceClosest(bvh, scene.mesh, flat, iT, iP, opts);
            core.interleaveRays = 'auto';
            const hit = newHit();
            const wasmHit = newHit();
            for (let i = 0; i < n; i++) {
              const [ox, oy, oz, dx, dy, dz] = rs[i];
              const r = { ox, oy, oz, dx, dy, dz, tMin: 0, tMax: Infinity };
              const ok = closestHit(bvh, scene.mesh, r, hit, opts);
              const wok = core.closestHit(bvh, scene.mesh, r, wasmHit, opts);
              const t = ok ? hit.t : Infinity;
              const p = ok ? hit.prim : -1;
              expect([tsT[i], tsP[i]], `TS batch ${fmtRay(r)}`).toEqual([t, p]);
              expect(Object.is(tsT[i], t), `TS batch bits ${fmtRay(r)}`).toBe(true);
              expect([wT[i], wP[i]], `WASM batch ${fmtRay(r)}`).toEqual([t, p]);
              expect([iT[i], iP[i]], `WASM batch in flight ${fmtRay(r)}`).toEqual([t, p]);
              expect([wok, wasmHit.t, wasmHit.prim], `WASM closestHit ${fmtRay(r)}`).toEqual([ok, t, p]);
              total++;
              if (ok) hits++;
            }
          }),
          { numRuns: 25, seed: 0xf64 + cfg.name.length + scene.name.length },
        );
        // Not vacuous: a good share of the random rays hit the mesh.
        expect(hits).toBeGreaterThan(0.5 * total);
      });
    }
  }
});
