/**
 * The lesson's own algorithms against independent oracles:
 *  - the textbook slab test (slab.ts) agrees with the core's padded box test on random rays and boxes away from
 *    the faces, and its trace matches a hand-computed case (the swap, the miss, the axis-parallel branch);
 *  - the naive O(n^2) SAH search and the sorted sweep give the same cost for every plane, binning with one bucket
 *    per distinct centroid gap finds the same minimum on a hand-made row, and the sweep's minimum over the three axes is
 *    the split the core's sah-sweep builder makes at the root of the bunny.
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { buildBVH } from '../../src/core';
import { computePrimData } from '../../src/core/build/common';
import { intersectRayAABB } from '../../src/core/query/primitives';
import { PreparedRay, prepareRay } from '../../src/core/query/ray';
import { subtreeTriangleCounts } from '../../src/core/record/traverse';
import { bestSweepAxis, sahCurveBinned, sahCurveNaive, sahCurveSweep } from '../../src/lessons/sah';
import { SLAB_LINES, slabIntervals, slabTrace } from '../../src/lessons/slab';
import { loadSceneMesh } from '../../src/scenes/load';

/** Coordinates on a 1/8 grid (exact in f32), so faces and zero direction components come up often. */
const coord = fc.integer({ min: -40, max: 40 }).map((v) => v / 8);

describe('slab test (lesson code)', () => {
  it('agrees with the core box test away from the faces', () => {
    const checked = { hit: 0, miss: 0 };
    fc.assert(
      fc.property(
        fc.tuple(coord, coord, coord),
        fc.tuple(coord, coord, coord),
        fc.tuple(coord, coord, coord),
        fc.tuple(coord, coord, coord),
        (o, d, a, b) => {
          if (d.every((v) => v === 0)) return;
          if (a.some((v, i) => v === b[i])) return; // flat boxes: the core pads them, the textbook test does not
          const min = [Math.min(a[0], b[0]), Math.min(a[1], b[1]), Math.min(a[2], b[2])].map(Math.fround);
          const max = [Math.max(a[0], b[0]), Math.max(a[1], b[1]), Math.max(a[2], b[2])].map(Math.fround);
          const trace = slabTrace(o, d, min, max);
          const last = trace[trace.length - 1];
          // Skip near-touching cases: the core pads its boxes, the textbook test does not.
          if (last.result === 'hit' && last.tExit - last.tEnter < 1e-3) return;
          const f32 = new Float32Array([...min, ...max, 0, 0]);
          const pr = new PreparedRay();
          prepareRay(pr, o[0], o[1], o[2], d[0], d[1], d[2], 0, Infinity);
          const core = intersectRayAABB(pr, f32, 0, Number.MAX_VALUE);
          if (last.result === 'miss') {
            // A miss by a clear margin must be a core miss: grow the box by 1e-3 and test again.
            const grow = slabTrace(
              o,
              d,
              min.map((v) => v - 1e-3),
              max.map((v) => v + 1e-3),
            );
            if (grow[grow.length - 1].result === 'miss') {
              expect(core).toBe(Infinity);
              checked.miss++;
            }
          } else {
            expect(core).not.toBe(Infinity);
            checked.hit++;
          }
        },
      ),
      { numRuns: 2000 },
    );
    expect(checked.hit).toBeGreaterThan(100);
    expect(checked.miss).toBeGreaterThan(100);
  });

  it('hand case: a ray toward -x swaps, then hits; a ray beside a parallel slab misses on that line', () => {
    const min = [0, 0, 0];
    const max = [2, 1, 1];
    const iv = slabIntervals([3, 0.5, 0.5], [-1, 0, 0], min, max);
    expect(iv[0]).toMatchObject({ tNear: 1, tFar: 3, swapped: true, parallel: false });
    expect(iv[1]).toMatchObject({ parallel: true, inside: true });
    const t = slabTrace([3, 0.5, 0.5], [-1, 0, 0], min, max);
    expect(t[t.length - 1]).toMatchObject({ result: 'hit', tEnter: 1, tExit: 3, line: SLAB_LINES.hit });
    expect(t.some((s) => s.line === SLAB_LINES.swap && s.swapped)).toBe(true);
    const m = slabTrace([3, 2, 0.5], [-1, 0, 0], min, max);
    expect(m[m.length - 1]).toMatchObject({ result: 'miss', line: SLAB_LINES.parallelMiss, axis: 1 });
    // x interval [1, 3] and z interval: origin z = -1, dz = 0.25 -> [4, 8]: no overlap.
    const n = slabTrace([3, 0.5, -1], [-1, 0, 0.25], min, max);
    expect(n[n.length - 1]).toMatchObject({ result: 'miss', line: SLAB_LINES.check, axis: 2, tEnter: 4, tExit: 3 });
  });
});

describe('SAH split search (lesson code)', () => {
  it('naive and sorted sweep give the same cost at every plane', async () => {
    const mesh = await loadSceneMesh('cluster-outlier');
    const pd = computePrimData(mesh);
    const b = Float32Array.from(pd.bounds);
    const list = Uint32Array.from({ length: pd.n }, (_v, i) => i);
    for (let a = 0; a < 3; a++) {
      const naive = sahCurveNaive(b, list, a);
      const sweep = sahCurveSweep(b, list, a);
      expect(sweep.costs).toEqual(naive.costs);
      expect(sweep.best).toBe(naive.best);
    }
  });

  it('binned search on a hand-made row: four unit boxes and one far box', () => {
    // Boxes [0,1], [1,2], [2,3], [3,4] and [20,21] on x, unit in y and z: the cheapest plane cuts the far box off.
    const xs = [0, 1, 2, 3, 20];
    const b = new Float32Array(xs.flatMap((x) => [x, 0, 0, x + 1, 1, 1]));
    const list = Uint32Array.of(0, 1, 2, 3, 4);
    const sweep = sahCurveSweep(b, list, 0);
    expect(sweep.leftCounts[sweep.best]).toBe(4);
    // By hand: left box 4x1x1 (half area 4 + 1 + 4 = 9), 4 triangles; right 1x1x1 (3), 1; node 21x1x1 (43).
    expect(sweep.costs[sweep.best]).toBeCloseTo(1 + (9 * 4 + 3 * 1) / 43, 12);
    const binned = sahCurveBinned(b, list, 0, 16);
    expect(binned.costs[binned.best]).toBeCloseTo(sweep.costs[sweep.best], 12);
    expect(binned.leafCost).toBe(5);
  });

  it('the sweep minimum is the root split of the core sah-sweep builder on the bunny', async () => {
    const mesh = await loadSceneMesh('bunny');
    const pd = computePrimData(mesh);
    const b = Float32Array.from(pd.bounds);
    const list = Uint32Array.from({ length: pd.n }, (_v, i) => i);
    const curve = bestSweepAxis(b, list)!;
    const bvh = buildBVH(mesh, { strategy: 'sah-sweep', maxLeafSize: 4 });
    expect(bvh.u32[7] & 3).toBe(curve.axis);
    expect(subtreeTriangleCounts(bvh)[1]).toBe(curve.leftCounts[curve.best]);
  });
});
