/**
 * The recorded traversal's teaching variants (farFirst, noClosestHitPruning: the article's pitfalls 3 and 2) give
 * the same answer as brute force, and cost what an independent count says they cost:
 *  - without closest-hit pruning, the box tests are exactly those of a recursive walk (written here) that tests
 *    both children of every inner node whose box the ray pierces within its own tMax, whatever the child order;
 *  - pruning never tests more boxes than not pruning, ray by ray;
 *  - far-first costs more box tests than near-first summed over many rays that hit the mesh.
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { bruteForceClosestHit, buildBVH, type Hit, type TraversalCounters } from '../../src/core';
import { recordTraversal } from '../../src/core/record/traverse';
import { CountingRecorder } from '../../src/core/record/counting';
import { intersectRayAABB } from '../../src/core/query/primitives';
import { farLimit, PreparedRay, prepareRay } from '../../src/core/query/ray';
import type { BVH, Mesh } from '../../src/core/types';
import type { Ray } from '../../src/core/query/traverse';
import { meshCase, randomMesh, randomRays } from './record-fixtures';

const newHit = (): Hit => ({ t: Infinity, prim: -1, u: 0, v: 0 });
const newCounters = (): TraversalCounters => ({ boxTests: 0, triangleTests: 0, nodesVisited: 0 });

function run(bvh: BVH, mesh: Mesh, ray: Ray, opts: { farFirst?: boolean; noClosestHitPruning?: boolean }) {
  const hit = newHit();
  const counters = newCounters();
  const rec = new CountingRecorder();
  recordTraversal(bvh, mesh, ray, hit, rec, { ...opts, counters });
  return { hit, counters, rec };
}

/** Box tests of an unpruned walk: 1 for the root, 2 more for every inner node whose box (and ancestors') is hit. */
function unprunedBoxTests(bvh: BVH, ray: Ray): number {
  const pr = new PreparedRay();
  if (!prepareRay(pr, ray.ox, ray.oy, ray.oz, ray.dx, ray.dy, ray.dz, ray.tMin, ray.tMax)) return 0;
  if (bvh.nodeCount === 0) return 0;
  const limit = farLimit(pr.tMax);
  const walk = (node: number): number => {
    if (intersectRayAABB(pr, bvh.f32, node << 3, limit) === Infinity) return 0;
    const meta = bvh.u32[8 * node + 7];
    if (meta >= 4) return 0;
    return 2 + walk(node + 1) + walk(bvh.u32[8 * node + 6]);
  };
  return 1 + walk(0);
}

describe('recorded traversal variants', () => {
  it('same closest hit as brute force; unpruned box tests match an independent recursive count', () => {
    fc.assert(
      fc.property(meshCase, fc.integer({ min: 0, max: 1e9 }), (mc, raySeed) => {
        const mesh = randomMesh(mc.seed, mc.n, mc.grid, mc.indexed);
        const bvh = buildBVH(mesh, { strategy: mc.strategy, maxLeafSize: mc.maxLeafSize });
        for (const ray of randomRays(raySeed, 10)) {
          const brute = newHit();
          bruteForceClosestHit(mesh, ray, brute);
          const normal = run(bvh, mesh, ray, {});
          for (const opts of [
            { farFirst: true },
            { noClosestHitPruning: true },
            { farFirst: true, noClosestHitPruning: true },
          ]) {
            const v = run(bvh, mesh, ray, opts);
            expect(v.hit.prim).toBe(brute.prim);
            if (brute.prim >= 0) expect(v.hit.t).toBe(brute.t);
            if (opts.noClosestHitPruning) {
              expect(v.counters.boxTests).toBe(unprunedBoxTests(bvh, ray));
              expect(v.rec.prunedBeyond).toBe(0);
              expect(v.counters.boxTests).toBeGreaterThanOrEqual(normal.counters.boxTests);
            }
          }
        }
      }),
      { numRuns: 120 },
    );
  });

  it('far child first tests more boxes than near child first over many hitting rays', () => {
    const mesh = randomMesh(12345, 400, false, true);
    const bvh = buildBVH(mesh, { strategy: 'sah-sweep', maxLeafSize: 2 });
    let near = 0;
    let far = 0;
    let hits = 0;
    for (const ray of randomRays(99, 400)) {
      const a = run(bvh, mesh, ray, {});
      const b = run(bvh, mesh, ray, { farFirst: true });
      expect(b.hit.prim).toBe(a.hit.prim);
      if (a.hit.prim < 0) continue;
      hits++;
      near += a.counters.boxTests;
      far += b.counters.boxTests;
    }
    expect(hits).toBeGreaterThan(50);
    expect(far).toBeGreaterThan(near);
  });
});
