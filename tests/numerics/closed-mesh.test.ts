/**
 * Hard cases: rays from inside closed meshes aimed exactly (float64) at every vertex and at points of
 * every edge (midpoint, 1/4, 1/3). Every such ray must hit the surface no later than its target (t = 1):
 * the watertight test (Woop et al. 2013) must report ZERO leaks; Moller-Trumbore's leak count on the same
 * rays is measured and printed, not asserted (it is a property of that test, not a bug).
 * Every reported hit, of either test, must also satisfy the float64 judge.
 */
import { describe, expect, it } from 'vitest';
import { anyHit, bruteForceClosestHit, closestHit } from '../../src/core/index';
import { createRequire } from 'node:module';
import {
  closeHoles,
  crossesAtTarget,
  edgeAndVertexRays,
  icosphere,
  isClosedOriented,
  judgePrepared,
  F64_TOLERANCE,
  surfaceAimedRays,
  prepareJudge,
  tessellatedCube,
  torus,
  type AimedRay,
  type JudgeSummary,
} from '../../src/core/testing';
import type { Mesh } from '../../src/core/types';
import { CONFIGS, fmtRay, newHit, treeFor } from './harness';

interface ClosedScene {
  name: string;
  mesh: Mesh;
  origins: [number, number, number][];
}

const scenes: ClosedScene[] = [
  // Grid vertices exact in f32, so edge midpoints are exact too: the hardest "exactly on the edge" case.
  {
    name: 'tessellated cube 6',
    mesh: tessellatedCube(6),
    origins: [
      [0.125, -0.25, 0.375],
      [0.1, 0.2, 0.3],
    ],
  },
  {
    name: 'icosphere 2',
    mesh: icosphere(2),
    origins: [
      [0, 0, 0],
      [0.1, -0.2, 0.15],
    ],
  },
  // Origins inside the tube (major radius 1, tube radius 0.375). The torus is not convex: some targets
  // sit on reflex edges seen from inside, where the ray only touches the surface (see crossesAtTarget).
  {
    name: 'torus 16x10',
    mesh: torus(16, 10),
    origins: [
      [1, 0, 0],
      [0, -1.1, 0.1],
    ],
  },
];

/** Precomputed rays and float64 summaries per scene (shared by the 8 configs). */
interface PreparedRays {
  rays: AimedRay[];
  summaries: JudgeSummary[];
  /** The ray crosses the surface at its target, so a hit at t <= 1 is required. */
  crossing: boolean[];
}
const prepared = new Map<string, PreparedRays>();
function raysOf(scene: ClosedScene): PreparedRays {
  let p = prepared.get(scene.name);
  if (!p) {
    const rays = scene.origins.flatMap((o) => edgeAndVertexRays(scene.mesh, o));
    p = {
      rays,
      summaries: rays.map((r) => prepareJudge(scene.mesh, r, F64_TOLERANCE)),
      crossing: rays.map((r) => crossesAtTarget(scene.mesh, r)),
    };
    prepared.set(scene.name, p);
  }
  return p;
}

/** The target lies at t = 1; a hit later than that went through the surface. */
const PASSED_THROUGH = 1 + 1e-9;

/** Leaks of the core's brute-force Moller-Trumbore on the crossing rays: a tree must neither add nor hide any. */
const bruteLeaks = new Map<string, number>();
function bruteMollerLeaks(scene: ClosedScene): number {
  let n = bruteLeaks.get(scene.name);
  if (n === undefined) {
    const { rays, crossing } = raysOf(scene);
    const hit = newHit();
    n = 0;
    for (let i = 0; i < rays.length; i++) {
      if (!crossing[i]) continue;
      const ok = bruteForceClosestHit(scene.mesh, rays[i], hit, 'moller');
      if (!ok || hit.t > PASSED_THROUGH) n++;
    }
    bruteLeaks.set(scene.name, n);
  }
  return n;
}

describe('closed-mesh', () => {
  for (const scene of scenes) {
    it(`closed-mesh/${scene.name}/generator is closed and oriented`, () => {
      expect(isClosedOriented(scene.mesh)).toBe(true);
    });
    for (const cfg of CONFIGS) {
      it(`closed-mesh/${scene.name}/edge and vertex rays from inside/${cfg.name}`, () => {
        const { rays, summaries, crossing } = raysOf(scene);
        const bvh = treeFor(scene.mesh, cfg.strategy, { maxLeafSize: 2 });
        const hit = newHit();
        const wrong: string[] = [];
        const leaks: string[] = [];
        let anyLeaks = 0;
        for (let i = 0; i < rays.length; i++) {
          const r = rays[i];
          const ok = closestHit(bvh, scene.mesh, r, hit, { triangle: cfg.triangle });
          if (crossing[i] && !anyHit(bvh, scene.mesh, r, { triangle: cfg.triangle })) anyLeaks++;
          if (crossing[i] && (!ok || hit.t > PASSED_THROUGH)) {
            leaks.push(`${r.kind} ${r.a}${r.b >= 0 ? `-${r.b}` : ''}: ${fmtRay(r)} -> ${ok ? `t=${hit.t}` : 'miss'}`);
            continue;
          }
          const why = judgePrepared(scene.mesh, r, summaries[i], { hit: ok, t: hit.t, prim: hit.prim }, F64_TOLERANCE);
          if (why) wrong.push(`${fmtRay(r)}: ${why}`);
        }
        // The crossing filter must leave the hard cases in: at least 90% of the rays are crossings.
        expect(crossing.filter(Boolean).length).toBeGreaterThan(0.9 * rays.length);
        expect(wrong.slice(0, 5), `${wrong.length} wrong hits of ${rays.length}`).toEqual([]);
        if (cfg.triangle === 'watertight') {
          expect(leaks.slice(0, 5), `${leaks.length} watertight leaks of ${rays.length} rays`).toEqual([]);
          expect(anyLeaks, 'watertight anyHit leaks').toBe(0);
        } else {
          expect(leaks.length, 'Moller leaks through the tree differ from brute-force Moller leaks').toBe(
            bruteMollerLeaks(scene),
          );
          console.info(
            `[measured] closed-mesh/${scene.name}/${cfg.name}: Moller-Trumbore leaks ${leaks.length} of ${rays.length}` +
              ` edge/vertex rays (closestHit), ${anyLeaks} (anyHit)`,
          );
        }
      });
    }
  }
});

// The npm bunny (3,674 triangles) is already closed and consistently oriented; closeHoles keeps it as it is.
// Rays: aimed exactly at random interior edges and vertices from random sides (surfaceAimedRays), crossing.
const require = createRequire(import.meta.url);
const bunnyData = require('bunny') as { positions: number[][]; cells: number[][] };
const bunny = closeHoles({
  positions: Float32Array.from(bunnyData.positions.flat()),
  indices: Uint32Array.from(bunnyData.cells.flat()),
});

describe('closed-mesh/bunny', () => {
  const rays = surfaceAimedRays(bunny, 3000, 17, 0.2);
  let summaries: JudgeSummary[] | null = null;
  const JUDGED = 400;
  it('closed-mesh/bunny/is closed and oriented (patched if needed)', () => {
    expect(isClosedOriented(bunny)).toBe(true);
    expect(bunny.indices!.length / 3).toBe(3674);
    expect(rays.length).toBe(3000);
  });
  for (const cfg of CONFIGS)
    it(`closed-mesh/bunny/edge and vertex rays/${cfg.name}`, () => {
      summaries ??= rays.slice(0, JUDGED).map((r) => prepareJudge(bunny, r, F64_TOLERANCE));
      const bvh = treeFor(bunny, cfg.strategy);
      const hit = newHit();
      let leaks = 0;
      const wrong: string[] = [];
      for (let i = 0; i < rays.length; i++) {
        const ok = closestHit(bvh, bunny, rays[i], hit, { triangle: cfg.triangle });
        if (!ok || hit.t > PASSED_THROUGH) {
          leaks++;
          continue;
        }
        if (i < JUDGED) {
          const why = judgePrepared(bunny, rays[i], summaries[i], { hit: ok, t: hit.t, prim: hit.prim }, F64_TOLERANCE);
          if (why) wrong.push(`${fmtRay(rays[i])}: ${why}`);
        }
      }
      expect(wrong.slice(0, 5)).toEqual([]);
      if (cfg.triangle === 'watertight') expect(leaks, 'watertight leaks').toBe(0);
      else console.info(`[measured] closed-mesh/bunny/${cfg.name}: Moller-Trumbore leaks ${leaks} of ${rays.length}`);
    });
});
