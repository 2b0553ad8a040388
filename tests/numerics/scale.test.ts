/**
 * Hard cases: scale. The same scenes at 1e-30 and 1e+30, and translated to 1e6 and 1e7 from the origin
 * (where f32 vertices are 1/16 and 1 unit apart). The core stores f32 vertices and boxes (rounded outward)
 * and computes in float64, so it must never miss a hit the float64 reference finds definite at the f32
 * tolerance (docs/numerics.md), and watertight edge/vertex rays from inside must still never leak.
 */
import { describe, expect, it } from 'vitest';
import { closestHit, traceClosestBatch } from '../../src/core/index';
import {
  crossesAtTarget,
  edgeAndVertexRays,
  icosphere,
  judgePrepared,
  prepareJudge,
  randomRays,
  tessellatedCube,
  transformMesh,
  type RefRay,
} from '../../src/core/testing';
import type { Mesh } from '../../src/core/types';
import { CONFIGS, fmtRay, newHit, treeFor } from './harness';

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

const cache = new Map<string, { rays: RefRay[]; summaries: ReturnType<typeof prepareJudge>[]; flat: Float32Array }>();
function randomRaysOf(scene: ScaledScene) {
  let c = cache.get(scene.name);
  if (!c) {
    const { rays, flat } = randomRays(scene.mesh, 300, 21);
    c = { rays, flat, summaries: rays.map((r) => prepareJudge(scene.mesh, r)) };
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
          const why = judgePrepared(scene.mesh, rays[i], summaries[i], { hit: ok, t: hit.t, prim: hit.prim });
          if (why) wrong.push(`${fmtRay(rays[i])}: ${why}`);
        }
        expect(wrong.slice(0, 5), `${wrong.length} of ${rays.length}`).toEqual([]);
        // The ray set is not vacuous: most rays aim at a triangle.
        expect(hits).toBeGreaterThan(rays.length / 2);
      });
      it(`scale/${scene.name}/batch (f32 rays) agrees with closestHit/${cfg.name}`, () => {
        const { rays, flat } = randomRaysOf(scene);
        const bvh = treeFor(scene.mesh, cfg.strategy);
        const outT = new Float32Array(rays.length);
        const outPrim = new Int32Array(rays.length);
        traceClosestBatch(bvh, scene.mesh, flat, outT, outPrim, { triangle: cfg.triangle });
        const hit = newHit();
        for (let i = 0; i < rays.length; i++) {
          const ok = closestHit(bvh, scene.mesh, rays[i], hit, { triangle: cfg.triangle });
          expect(outPrim[i]).toBe(ok ? hit.prim : -1);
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
