/**
 * The heatmap's per-pixel counts are the core's own counters for exactly the camera rays described by the request
 * (bilinear corner directions through pixel centres), its hit mask agrees with brute force, and bad requests fail
 * with a message naming the problem.
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { bruteForceClosestHit, buildBVH, closestHit, type Mesh } from '../../src/core';
import { icosphere, torus, transformMesh, mergeMeshes } from '../../src/core/testing';
import { checkHeatmapRequest, computeHeatmap, type HeatmapRequest } from '../../src/core/heatmap';

const mesh: Mesh = mergeMeshes([icosphere(2, 1), transformMesh(torus(16, 8), 1, 2.5, 0, 0)]);
const bvh = buildBVH(mesh, { strategy: 'sah-binned' });

function request(w: number, h: number, ox: number, oy: number, oz: number, spread: number): HeatmapRequest {
  // Looking down -z from (ox, oy, oz): corners at +-spread.
  const c = (x: number, y: number) => [x * spread - ox * 0.1, y * spread, -1];
  return { width: w, height: h, origin: [ox, oy, oz], corners: [...c(-1, 1), ...c(1, 1), ...c(-1, -1), ...c(1, -1)] };
}

describe('computeHeatmap', () => {
  it('counts what closestHit counts for each pixel ray, and hits where brute force hits', () => {
    fc.assert(
      fc.property(
        fc.integer({ min: 1, max: 12 }),
        fc.integer({ min: 1, max: 12 }),
        fc.double({ min: -3, max: 4, noNaN: true }),
        fc.double({ min: -2, max: 2, noNaN: true }),
        fc.double({ min: 0.1, max: 1.5, noNaN: true }),
        (w, h, ox, oy, spread) => {
          const req = request(w, h, ox, oy, 6, spread);
          const res = computeHeatmap(bvh, mesh, req);
          let box = 0;
          let tri = 0;
          const c = req.corners;
          for (let j = 0; j < h; j++) {
            for (let i = 0; i < w; i++) {
              const u = (i + 0.5) / w;
              const v = (j + 0.5) / h;
              const d = [0, 1, 2].map((k) => {
                const top = c[k] + (c[3 + k] - c[k]) * u;
                const bottom = c[6 + k] + (c[9 + k] - c[6 + k]) * u;
                return top + (bottom - top) * v;
              });
              const ray = { ox, oy, oz: 6, dx: d[0], dy: d[1], dz: d[2], tMin: 0, tMax: Infinity };
              const counters = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
              const hit = { t: Infinity, prim: -1, u: 0, v: 0 };
              const ok = closestHit(bvh, mesh, ray, hit, { counters });
              const k = j * w + i;
              expect(res.boxTests[k]).toBe(counters.boxTests);
              expect(res.triangleTests[k]).toBe(counters.triangleTests);
              expect(res.hit[k]).toBe(ok ? 1 : 0);
              const ref = { t: Infinity, prim: -1, u: 0, v: 0 };
              expect(ok).toBe(bruteForceClosestHit(mesh, ray, ref));
              box += counters.boxTests;
              tri += counters.triangleTests;
            }
          }
          expect(res.totals).toEqual({
            rays: w * h,
            hits: res.hit.reduce((a, b) => a + b, 0),
            boxTests: box,
            triangleTests: tri,
            triangles: bvh.triangleCount,
          });
        },
      ),
      { numRuns: 40 },
    );
  });

  it('tests far fewer triangles than brute force on a frame that sees the mesh', () => {
    const res = computeHeatmap(bvh, mesh, request(40, 30, 1, 0, 6, 0.5));
    expect(res.totals.hits).toBeGreaterThan(100);
    expect(res.totals.triangleTests * 10).toBeLessThan(res.totals.rays * res.totals.triangles);
  });

  it('rejects bad requests with a message naming the problem', () => {
    const ok = request(4, 4, 0, 0, 6, 1);
    expect(() => checkHeatmapRequest({ ...ok, width: 0 })).toThrow(/heatmap size 0 x 4/);
    expect(() => checkHeatmapRequest({ ...ok, height: 2.5 })).toThrow(/positive integers/);
    expect(() => checkHeatmapRequest({ ...ok, width: 4096, height: 4096 })).toThrow(/exceeds the limit/);
    expect(() => checkHeatmapRequest({ ...ok, corners: [1, 2, 3] })).toThrow(/4 corner directions/);
    expect(() => checkHeatmapRequest({ ...ok, origin: [0, NaN, 0] })).toThrow(/finite/);
    expect(() => computeHeatmap(bvh, mesh, { ...ok, width: -1 })).toThrow(/heatmap size/);
  });
});
