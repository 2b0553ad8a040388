/**
 * Hard cases: scale. The same scenes at 1e-30 and 1e+30, and translated to 1e6 and 1e7 from the origin
 * (where f32 vertices are 1/16 and 1 unit apart). The core stores f32 vertices and boxes (rounded outward)
 * and computes in float64, so it is judged at its own bound: it must never miss a hit the float64 reference
 * finds definite at F64_TOLERANCE (2^-40, docs/numerics.md), and watertight edge/vertex rays from inside must
 * still never leak.
 */
import { beforeAll, describe, expect, it } from 'vitest';
import { closestHit, traceClosestBatch } from '../../src/core/index';
import {
  crossesAtTarget,
  edgeAndVertexRays,
  icosphere,
  judgePrepared,
  F64_TOLERANCE,
  prepareJudge,
  randomRays,
  tessellatedCube,
  transformMesh,
  type RefRay,
} from '../../src/core/testing';
import type { Mesh } from '../../src/core/types';
import { CONFIGS, fmtRay, newHit, treeFor } from './harness';
import { ensureWasmBuilt } from '../../src/wasm/ensure-built.mjs';
import { createWasmCore, type WasmCore } from '../../src/wasm/wasm-core';

interface ScaledScene {
  name: string;
  mesh: Mesh;
  /** Points inside the closed mesh (for the edge/vertex rays). */
  inside: [number, number, number][];
}

function scaled(
  name: string,
  base: Mesh,
  s: number,
  t: [number, number, number],
  inside: [number, number, number],
): ScaledScene {
  return {
    name,
    mesh: transformMesh(base, s, ...t),
    inside: [[inside[0] * s + t[0], inside[1] * s + t[1], inside[2] * s + t[2]]],
  };
}

const cube = tessellatedCube(4);
const sphere = icosphere(2);
const scenes: ScaledScene[] = [
  scaled('cube at 1e-30', cube, 1e-30, [0, 0, 0], [0.1, -0.2, 0.3]),
  scaled('cube at 1e+30', cube, 1e30, [0, 0, 0], [0.1, -0.2, 0.3]),
  scaled('icosphere at 1e-30', sphere, 1e-30, [0, 0, 0], [0.1, -0.2, 0.3]),
  scaled('icosphere at 1e+30', sphere, 1e30, [0, 0, 0], [0.1, -0.2, 0.3]),
  // Radius 100 spheres far from the origin: at 1e7 the f32 grid is 1 unit, so the sphere is visibly faceted
  // by quantization, but still closed (shared indices), so edges must still not leak.
  scaled('icosphere r=100 translated to 1e6', sphere, 100, [1e6, -2e6, 1.5e6], [0.1, -0.2, 0.3]),
  scaled('icosphere r=100 translated to 1e7', sphere, 100, [1e7, 3e6, -1e7], [0.1, -0.2, 0.3]),
  scaled('cube r=1000 translated to 1e7', cube, 1000, [-1e7, 1e7, 5e6], [0.1, -0.2, 0.3]),
];

const cache = new Map<string, { rays: RefRay[]; summaries: ReturnType<typeof prepareJudge>[]; flat: Float64Array }>();
function randomRaysOf(scene: ScaledScene) {
  let c = cache.get(scene.name);
  if (!c) {
    const { rays, flat } = randomRays(scene.mesh, 300, 21);
    c = { rays, flat, summaries: rays.map((r) => prepareJudge(scene.mesh, r, F64_TOLERANCE)) };
    cache.set(scene.name, c);
  }
  return c;
}

describe('scale', () => {
  for (const scene of scenes) {
    for (const cfg of CONFIGS) {
      it(`scale/${scene.name}/random rays never miss a definite f64 hit/${cfg.name}`, () => {
        const { rays, summaries } = randomRaysOf(scene);
        const bvh = treeFor(scene.mesh, cfg.strategy);
        const hit = newHit();
        const wrong: string[] = [];
        let hits = 0;
        for (let i = 0; i < rays.length; i++) {
          const ok = closestHit(bvh, scene.mesh, rays[i], hit, { triangle: cfg.triangle });
          if (ok) hits++;
          const why = judgePrepared(
            scene.mesh,
            rays[i],
            summaries[i],
            { hit: ok, t: hit.t, prim: hit.prim },
            F64_TOLERANCE,
          );
          if (why) wrong.push(`${fmtRay(rays[i])}: ${why}`);
        }
        expect(wrong.slice(0, 5), `${wrong.length} of ${rays.length}`).toEqual([]);
        // The ray set is not vacuous: most rays aim at a triangle.
        expect(hits).toBeGreaterThan(rays.length / 2);
      });
      it(`scale/${scene.name}/batch agrees with closestHit/${cfg.name}`, () => {
        const { rays, flat } = randomRaysOf(scene);
        const bvh = treeFor(scene.mesh, cfg.strategy);
        const outT = new Float64Array(rays.length);
        const outPrim = new Int32Array(rays.length);
        traceClosestBatch(bvh, scene.mesh, flat, outT, outPrim, { triangle: cfg.triangle });
        const hit = newHit();
        for (let i = 0; i < rays.length; i++) {
          const ok = closestHit(bvh, scene.mesh, rays[i], hit, { triangle: cfg.triangle });
          expect(outPrim[i]).toBe(ok ? hit.prim : -1);
          expect(outT[i]).toBe(ok ? hit.t : Infinity);
        }
      });
      it(`scale/${scene.name}/edge and vertex rays from inside/${cfg.name}`, () => {
        const bvh = treeFor(scene.mesh, cfg.strategy);
        const hit = newHit();
        let leaks = 0,
          crossing = 0;
        const rays = scene.inside.flatMap((o) => edgeAndVertexRays(scene.mesh, o, [0.5, 1 / 3]));
        for (const r of rays) {
          if (!crossesAtTarget(scene.mesh, r)) continue;
          crossing++;
          const ok = closestHit(bvh, scene.mesh, r, hit, { triangle: cfg.triangle });
          if (!ok || hit.t > 1 + 1e-9) leaks++;
        }
        expect(crossing).toBeGreaterThan(0.9 * rays.length);
        if (cfg.triangle === 'watertight') expect(leaks, `watertight leaks of ${crossing}`).toBe(0);
        else console.info(`[measured] scale/${scene.name}/${cfg.name}: Moller leaks ${leaks} of ${crossing}`);
      });
    }
  }
});

// The WASM batch kernels test boxes in f32 over four-wide entries when the ray's magnitudes allow it (wideRay in
// src/wasm/assembly/trace.ts) and fall back to the f64 walk otherwise; at every scale, and with one ray at a time
// or several in flight, they must give the TS core's answers bit for bit (random rays and edge/vertex rays).
describe('scale: WASM batch kernels', () => {
  let core: WasmCore;
  beforeAll(async () => {
    await ensureWasmBuilt();
    core = await createWasmCore();
  });
  const extra = [
    scaled('icosphere at 1e-20', sphere, 1e-20, [0, 0, 0], [0.1, -0.2, 0.3]),
    scaled('icosphere at 1e+20', sphere, 1e20, [0, 0, 0], [0.1, -0.2, 0.3]),
    scaled('cube at 2^-90', cube, 2 ** -90, [0, 0, 0], [0.1, -0.2, 0.3]),
  ];
  for (const scene of [...scenes, ...extra]) {
    for (const cfg of CONFIGS) {
      it(`scale/${scene.name}/WASM batch equals the TS batch/${cfg.name}`, () => {
        const { flat: random } = randomRays(scene.mesh, 300, 22);
        const edge = scene.inside.flatMap((o) => edgeAndVertexRays(scene.mesh, o, [0.5, 1 / 3]));
        const flat = new Float64Array(random.length + 6 * edge.length);
        flat.set(random);
        edge.forEach((r, i) => flat.set([r.ox, r.oy, r.oz, r.dx, r.dy, r.dz], random.length + 6 * i));
        const n = flat.length / 6;
        const bvh = treeFor(scene.mesh, cfg.strategy);
        const refT = new Float64Array(n);
        const refP = new Int32Array(n);
        traceClosestBatch(bvh, scene.mesh, flat, refT, refP, { triangle: cfg.triangle });
        expect(refP.filter((p) => p >= 0).length).toBeGreaterThan(n / 2);
        for (const interleave of [false, true]) {
          core.interleaveRays = interleave;
          const t = new Float64Array(n);
          const p = new Int32Array(n);
          const h = new Uint8Array(n);
          core.traceClosest(bvh, scene.mesh, flat, t, p, { triangle: cfg.triangle });
          core.traceAny(bvh, scene.mesh, flat, h, { triangle: cfg.triangle });
          core.interleaveRays = 'auto';
          expect(Array.from(p), `interleaved ${interleave}`).toEqual(Array.from(refP));
          expect(Array.from(t), `interleaved ${interleave}`).toEqual(Array.from(refT));
          expect(Array.from(h), `interleaved ${interleave}`).toEqual(Array.from(refP, (x) => (x >= 0 ? 1 : 0)));
        }
      });
    }
  }
});
