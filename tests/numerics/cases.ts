/**
 * The named-case runner of the hard-case suite: a case is a ray with an expectation, run on every
 * builder and both triangle tests, named "group/case/strategy/triangle" so a failure names the hard case.
 *
 * Expectations:
 *   'exact'    the float64 reference must find the case unambiguous (a definite nearest hit, or a definite
 *              miss), and the core must report exactly that (same hit/miss, triangle, t within error);
 *              optional hand-computed `t` / `prim` are checked against the reference first.
 *   'must-hit' the ray passes exactly through a shared edge or vertex of a continuous surface: the
 *              watertight test must report a (correct) hit; Moller-Trumbore is only judged when it hits
 *              (its misses are leaks, counted in closed-mesh.test.ts, not asserted here).
 *   'judge'    ambiguous by construction (boundary edge, t exactly at a limit): any answer the judge
 *              accepts (see judgeClosestHit) is right, but the core must not throw or report nonsense.
 *
 * Each case's `/reference` test checks that the case is what its kind says, so a mislabelled case fails:
 *   'exact'    the reference finds one answer (and the hand-computed t / prim / miss are that answer);
 *   'must-hit' the ray can hit (some triangle is a definite or a border hit in [tMin, tMax]) and it meets at
 *              least two triangles there, as a ray through a shared edge or vertex does;
 *   'judge'    the reference finds the case ambiguous (else it would be an 'exact' case).
 *
 * The TypeScript core computes in float64 from f32 vertices: it is judged at F64_TOLERANCE (2^-40) unless a case
 * says otherwise, not at the f32 tolerance (2^24 times looser). The WASM batch kernels must equal it bit for bit.
 */
import { beforeAll, describe, expect, it } from 'vitest';
import { closestHit, anyHit, traceClosestBatch } from '../../src/core/index';
import { createWasmCore, type WasmCore } from '../../src/wasm/wasm-core';
import {
  BORDER,
  HIT,
  classifyTriangle,
  judgeAnyHit,
  judgeClosestHit,
  referenceOutcome,
  triangleCount,
  F64_TOLERANCE,
  type RefRay,
  type Tolerance,
} from '../../src/core/testing';
import type { BuildOptions, Mesh } from '../../src/core/types';
import { CONFIGS, fmtRay, newHit, treeFor } from './harness';

export interface RayCase {
  name: string;
  ray: RefRay;
  expect: 'exact' | 'must-hit' | 'judge';
  /** Hand-computed expectations for 'exact' cases (checked against the reference too). */
  t?: number;
  prim?: number;
  miss?: boolean;
  /** Tolerance of the reference for this case (default F64_TOLERANCE, the TS core's own bound). */
  tol?: Tolerance;
}

// The WASM core (built by Vitest's globalSetup), for the batch checks below.
let wasmCore: WasmCore | null = null;

/** Register one `it` per (case, strategy, triangle test). */
export function runCases(group: string, mesh: Mesh, cases: RayCase[], build: BuildOptions = {}): void {
  describe(group, () => {
    beforeAll(async () => {
      wasmCore ??= await createWasmCore();
    }, 120_000);
    for (const c of cases) {
      // Validate the case itself once: a wrong expectation must fail loudly, not silently pass.
      it(`${group}/${c.name}/reference`, () => {
        const tol = c.tol ?? F64_TOLERANCE;
        const ref = referenceOutcome(mesh, c.ray, tol);
        if (c.expect === 'exact') {
          expect(ref.kind, `reference finds "${c.name}" ambiguous`).not.toBe('ambiguous');
          if (c.miss !== undefined) expect(ref.kind === 'miss').toBe(c.miss);
          if (c.t !== undefined) expect(Math.abs(ref.t - c.t)).toBeLessThanOrEqual(ref.tErr);
          if (c.prim !== undefined) expect(ref.prims).toContain(c.prim);
        } else if (c.expect === 'must-hit') {
          expect(ref.kind, `"${c.name}" is a definite miss, not a ray through the surface`).not.toBe('miss');
          expect(judgeAnyHit(mesh, c.ray, true, tol), `"${c.name}" cannot hit anything`).toBeNull();
          let met = 0;
          for (let i = 0; i < triangleCount(mesh); i++) {
            const v = classifyTriangle(mesh, i, c.ray, tol);
            if (v.status === HIT || v.status === BORDER) met++;
          }
          expect(met, `"${c.name}" meets ${met} triangle(s), not a shared edge or vertex`).toBeGreaterThanOrEqual(2);
        } else {
          expect(ref.kind, `"${c.name}" is unambiguous: make it an 'exact' case`).toBe('ambiguous');
        }
      });
      for (const cfg of CONFIGS) {
        it(`${group}/${c.name}/${cfg.name}`, () => {
          const bvh = treeFor(mesh, cfg.strategy, build);
          const hit = newHit();
          const ok = closestHit(bvh, mesh, c.ray, hit, { triangle: cfg.triangle });
          const where = `${fmtRay(c.ray)} -> ${ok ? `hit prim ${hit.prim} t=${hit.t}` : 'miss'}`;
          expect(ok, `closestHit's return value disagrees with hit.prim (${where})`).toBe(hit.prim >= 0);
          const occluded = anyHit(bvh, mesh, c.ray, { triangle: cfg.triangle });
          if (c.expect === 'exact') {
            const ref = referenceOutcome(mesh, c.ray, c.tol ?? F64_TOLERANCE);
            expect(ok, where).toBe(ref.kind === 'hit');
            expect(occluded, `anyHit disagrees (${where})`).toBe(ref.kind === 'hit');
            if (ok) {
              expect(ref.prims, where).toContain(hit.prim);
              expect(Math.abs(hit.t - ref.t), where).toBeLessThanOrEqual(ref.tErr);
            }
            return;
          }
          if (c.expect === 'must-hit' && cfg.triangle === 'watertight') {
            expect(ok, `watertight leak: ${where}`).toBe(true);
            expect(occluded, `watertight anyHit leak: ${where}`).toBe(true);
          }
          if (c.expect === 'must-hit' && cfg.triangle === 'moller' && !ok) return; // a leak: measured elsewhere
          const tol = c.tol ?? F64_TOLERANCE;
          expect(judgeClosestHit(mesh, c.ray, { hit: ok, t: hit.t, prim: hit.prim }, tol), where).toBeNull();
          expect(judgeAnyHit(mesh, c.ray, occluded, tol), `anyHit: ${where}`).toBeNull();
        });
      }
    }
    // The batch API takes f64 rays with tMin 0, tMax Infinity: it must agree with closestHit, t bit for bit.
    const batchable = cases.filter((c) => c.ray.tMin === 0 && c.ray.tMax === Infinity);
    if (batchable.length === 0) return;
    for (const cfg of CONFIGS) {
      it(`${group}/batch agrees with closestHit on f64 rays/${cfg.name}`, () => {
        const bvh = treeFor(mesh, cfg.strategy, build);
        const flat = new Float64Array(batchable.length * 6);
        batchable.forEach((c, i) => flat.set([c.ray.ox, c.ray.oy, c.ray.oz, c.ray.dx, c.ray.dy, c.ray.dz], i * 6));
        const outT = new Float64Array(batchable.length);
        const outPrim = new Int32Array(batchable.length);
        const hits = traceClosestBatch(bvh, mesh, flat, outT, outPrim, { triangle: cfg.triangle });
        let expectedHits = 0;
        const hit = newHit();
        batchable.forEach((c, i) => {
          const r = { ox: flat[6 * i], oy: flat[6 * i + 1], oz: flat[6 * i + 2], dx: flat[6 * i + 3] };
          const f64Ray = { ...r, dy: flat[6 * i + 4], dz: flat[6 * i + 5], tMin: 0, tMax: Infinity };
          const ok = closestHit(bvh, mesh, f64Ray, hit, { triangle: cfg.triangle });
          if (ok) expectedHits++;
          expect(outPrim[i], `${c.name}: batch prim`).toBe(ok ? hit.prim : -1);
          expect(outT[i], `${c.name}: batch t`).toBe(ok ? hit.t : Infinity);
        });
        expect(hits).toBe(expectedHits);
      });
      // The WASM batch kernels (their uncounted walk tests boxes in f32 over the four-wide entries, see walkWide and
      // wideRay in src/wasm/assembly/trace.ts; one ray at a time and several in flight) on the same f64 rays and
      // the same tree: exactly the TS core's answers, closest and any hit.
      it.each([false, true])(
        `${group}/WASM batch agrees with closestHit on f64 rays/${cfg.name}/interleaved %s`,
        (interleave) => {
          const core = wasmCore!;
          core.interleaveRays = interleave;
          try {
            const bvh = treeFor(mesh, cfg.strategy, build);
            const flat = new Float64Array(batchable.length * 6);
            batchable.forEach((c, i) => flat.set([c.ray.ox, c.ray.oy, c.ray.oz, c.ray.dx, c.ray.dy, c.ray.dz], i * 6));
            const outT = new Float64Array(batchable.length);
            const outPrim = new Int32Array(batchable.length);
            const outAny = new Uint8Array(batchable.length);
            core.traceClosest(bvh, mesh, flat, outT, outPrim, { triangle: cfg.triangle });
            core.traceAny(bvh, mesh, flat, outAny, { triangle: cfg.triangle });
            const hit = newHit();
            batchable.forEach((c, i) => {
              const r = { ox: flat[6 * i], oy: flat[6 * i + 1], oz: flat[6 * i + 2], dx: flat[6 * i + 3] };
              const f64Ray = { ...r, dy: flat[6 * i + 4], dz: flat[6 * i + 5], tMin: 0, tMax: Infinity };
              const ok = closestHit(bvh, mesh, f64Ray, hit, { triangle: cfg.triangle });
              expect(outPrim[i], `${c.name}: WASM batch prim`).toBe(ok ? hit.prim : -1);
              expect(outT[i], `${c.name}: WASM batch t`).toBe(ok ? hit.t : Infinity);
              expect(outAny[i], `${c.name}: WASM any hit`).toBe(
                anyHit(bvh, mesh, f64Ray, { triangle: cfg.triangle }) ? 1 : 0,
              );
            });
          } finally {
            core.interleaveRays = 'auto';
          }
        },
      );
    }
  });
}
