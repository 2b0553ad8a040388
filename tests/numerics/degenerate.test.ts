/**
 * Hard cases: degenerate input. Zero-area triangles (collinear, repeated vertices) must never be reported;
 * duplicate triangles tie and the lowest index wins (the core's documented tie rule); thousands of triangles
 * sharing one centroid (the fan) must give a shallow tree with bounded node visits; long thin slivers
 * (aspect 1e4) must be hit exactly where the float64 reference says.
 */
import { describe, expect, it } from 'vitest';
import { buildBVH, closestHit, computeMetrics } from '../../src/core/index';
import {
  F32_TOLERANCE,
  F64_TOLERANCE,
  countPiercedNodes,
  judgePrepared,
  meshFrom,
  mergeMeshes,
  prepareJudge,
  randomRays,
  sharedCentroidFan,
  slivers,
  type Tolerance,
} from '../../src/core/testing';
import type { Mesh } from '../../src/core/types';
import { runCases } from './cases';
import { CONFIGS, STRATEGIES, fmtRay, newHit, ray, treeFor } from './harness';

// Triangle 0: real, z = 0. Triangles 1..4: zero-area in z = 1 and z = 2, lying right over the rays' paths.
const zeroArea = meshFrom(
  [
    ...[-2, -2, 0, 2, -2, 0, 0, 2, 0],
    ...[0, 0, 1, 0.25, 0.125, 1, 0.5, 0.25, 1], // collinear (exact): the ray at (0.25, 0.125) passes through it
    ...[0.25, 0.125, 2, 0.25, 0.125, 2, 1, 1, 2], // repeated vertex
    ...[0.25, 0.125, 1.5, 0.25, 0.125, 1.5, 0.25, 0.125, 1.5], // all three vertices equal
    ...[0, 0.125, 1.25, 0.5, 0.125, 1.25, 0.25, 0.125, 1.25], // collinear along x, through the ray
  ],
  null,
);
runCases('degenerate/zero-area', zeroArea, [
  { name: 'through a collinear triangle', ray: ray(0.25, 0.125, 3, 0, 0, -1), expect: 'exact', t: 3, prim: 0 },
  { name: 'through a repeated-vertex triangle', ray: ray(0.25, 0.125, 5, -0, 0, -1), expect: 'exact', t: 5, prim: 0 },
  { name: 'through a point triangle', ray: ray(0.25, 0.125, 1.5, 0, 0, -1, 0), expect: 'exact', t: 1.5, prim: 0 },
  { name: 'along a collinear triangle', ray: ray(-1, 0.125, 1.25, 1, 0, 0), expect: 'exact', miss: true },
  { name: 'slanted through all', ray: ray(0, 0, 4, 0.0625, 0.03125, -1), expect: 'exact', t: 4, prim: 0 },
]);

// Duplicates: triangle 2 repeats triangle 0 by index, triangle 1 repeats it by coordinates.
const dupes = meshFrom([0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0], [3, 4, 5, 0, 1, 2, 3, 4, 5]);
runCases('degenerate/duplicates', dupes, [
  {
    name: 'hits three coincident triangles: lowest index wins',
    ray: ray(0.25, 0.25, 1, 0, 0, -1),
    expect: 'exact',
    t: 1,
    prim: 0,
  },
]);
describe('degenerate/duplicates tie rule', () => {
  for (const cfg of CONFIGS)
    it(`degenerate/duplicates/lowest index wins/${cfg.name}`, () => {
      const hit = newHit();
      expect(
        closestHit(treeFor(dupes, cfg.strategy, { maxLeafSize: 1 }), dupes, ray(0.25, 0.25, 1, 0, 0, -1), hit, cfg),
      ).toBe(true);
      expect(hit.prim).toBe(0);
    });
});

/** Random rays judged against the float64 reference, with the node-visit bound of countPiercedNodes. */
function judgeRandomRays(name: string, mesh: Mesh, count: number, seed: number, tol: Tolerance = F32_TOLERANCE): void {
  const { rays } = randomRays(mesh, count, seed);
  let summaries: ReturnType<typeof prepareJudge>[] | null = null;
  for (const cfg of CONFIGS)
    it(`${name}/random rays vs float64 reference/${cfg.name}`, () => {
      summaries ??= rays.map((r) => prepareJudge(mesh, r, tol));
      const bvh = treeFor(mesh, cfg.strategy);
      const hit = newHit();
      const wrong: string[] = [];
      for (let i = 0; i < rays.length; i++) {
        const counters = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
        const ok = closestHit(bvh, mesh, rays[i], hit, { triangle: cfg.triangle, counters });
        const why = judgePrepared(mesh, rays[i], summaries[i], { hit: ok, t: hit.t, prim: hit.prim }, tol);
        if (why) wrong.push(`${fmtRay(rays[i])}: ${why}`);
        const pierced = countPiercedNodes(bvh.f32, bvh.nodeCount, rays[i]);
        if (counters.nodesVisited > pierced)
          wrong.push(`${fmtRay(rays[i])}: visited ${counters.nodesVisited} nodes, only ${pierced} boxes are pierced`);
      }
      expect(wrong.slice(0, 5), `${wrong.length} of ${rays.length} rays`).toEqual([]);
    });
}

describe('degenerate/fan', () => {
  const n = 4096;
  const fan = sharedCentroidFan(n);
  for (const strategy of STRATEGIES)
    it(`degenerate/fan of ${n} sharing one centroid/${strategy}/tree stays shallow`, () => {
      const bvh = buildBVH(fan, { strategy, maxLeafSize: 4 });
      const m = computeMetrics(bvh);
      // A balanced split of 4096 into leaves of <= 4 has depth 10; allow a few levels of slack, nothing linear.
      expect(m.maxDepth).toBeLessThanOrEqual(2 * Math.ceil(Math.log2(n / 4)) + 2);
      expect(m.leafSizeHistogram.length - 1, 'largest leaf exceeds maxLeafSize').toBeLessThanOrEqual(4);
      expect(m.leaves).toBeGreaterThanOrEqual(n / 4);
    });
  for (const strategy of STRATEGIES)
    it(`degenerate/fan of ${n} sharing one centroid/${strategy}/node visits bounded`, () => {
      const bvh = treeFor(fan, strategy);
      const { rays } = randomRays(fan, 40, 11);
      const hit = newHit();
      for (const r of rays) {
        const counters = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
        closestHit(bvh, fan, r, hit, { counters });
        expect(counters.nodesVisited).toBeLessThanOrEqual(countPiercedNodes(bvh.f32, bvh.nodeCount, r));
        expect(counters.triangleTests).toBeLessThanOrEqual(n);
        expect(counters.boxTests).toBeLessThanOrEqual(2 * bvh.nodeCount);
      }
      // A ray that misses the root box visits nothing.
      const counters = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
      expect(closestHit(bvh, fan, ray(10, 10, 10, 1, 0, 0), hit, { counters })).toBe(false);
      expect(counters.nodesVisited).toBe(0);
      expect(counters.triangleTests).toBe(0);
    });
  judgeRandomRays('degenerate/fan of 512', sharedCentroidFan(512, 5), 150, 12);
  it('degenerate/fan/2000 duplicates of one triangle stay shallow for every strategy', () => {
    const one = [0, 0, 0, 1, 0, 0, 0, 1, 0];
    const many = meshFrom(Array.from({ length: 2000 }, () => one).flat(), null);
    for (const strategy of STRATEGIES) {
      const m = computeMetrics(buildBVH(many, { strategy, maxLeafSize: 4 }));
      expect(m.maxDepth, strategy).toBeLessThanOrEqual(2 * Math.ceil(Math.log2(2000 / 4)) + 2);
    }
  });
});

describe('degenerate/slivers', () => {
  const sl = slivers(256, 1e4);
  const cases = [0, 1, 17, 128, 255].map((k) => {
    // Centroid of sliver k, seen from above: the nearest sliver above the point is k itself... the slivers
    // are stacked in z = k and staggered in y by half a width, so aim down from z = k + 0.5 at its centroid.
    const w = 1e-4;
    const y = Math.fround(k * w * 0.5);
    return {
      name: `down onto sliver ${k}`,
      ray: ray(1 / 3, y + w / 2, k + 0.5, 0, 0, -1),
      expect: 'exact' as const,
      t: 0.5,
      // At aspect 1e4 an f32 test's barycentric error is ~1e4 ulps: only an f64 test (the TS core) is exact here.
      tol: F64_TOLERANCE,
    };
  });
  runCases('degenerate/slivers aspect 1e4', sl, cases);
  judgeRandomRays('degenerate/slivers aspect 1e4', sl, 150, 13, F64_TOLERANCE);
  judgeRandomRays('degenerate/slivers and zero-area mix', mergeMeshes([sl, zeroArea, dupes]), 150, 14, F64_TOLERANCE);
});
