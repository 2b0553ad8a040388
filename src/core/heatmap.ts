/**
 * The per-pixel cost heatmap: one primary ray per pixel of a small camera image, traced with the core's closestHit,
 * recording how many box and triangle tests each ray cost (the core's own counters, so the picture shows exactly
 * what the traversal did). Pure computation over the core: no DOM, no three.js; the worker runs it.
 *
 * Camera rays are described by the origin and the (unnormalised) directions through the four image corners; the
 * direction through a pixel centre is their bilinear blend, which is exact for a pinhole camera because the image
 * plane is planar.
 */
import { closestHit, type Hit, type Ray, type TraversalCounters } from './index';
import type { BVH, Mesh } from './types';

export interface HeatmapRequest {
  width: number;
  height: number;
  origin: [number, number, number];
  /** 12 numbers: directions through the top-left, top-right, bottom-left and bottom-right image corners. */
  corners: number[];
}

export interface HeatmapTotals {
  rays: number;
  hits: number;
  boxTests: number;
  triangleTests: number;
  /** Triangles of the mesh: brute force would test rays * triangles. */
  triangles: number;
}

export interface HeatmapResult {
  width: number;
  height: number;
  /** Per pixel, row 0 = top. */
  boxTests: Uint32Array;
  triangleTests: Uint32Array;
  hit: Uint8Array;
  totals: HeatmapTotals;
}

/** Largest image the worker accepts (keeps one request well under a second on the biggest meshes). */
export const MAX_HEATMAP_PIXELS = 512 * 512;

export function checkHeatmapRequest(req: HeatmapRequest): void {
  const { width, height } = req;
  if (!Number.isInteger(width) || !Number.isInteger(height) || width < 1 || height < 1) {
    throw new RangeError(`heatmap size ${width} x ${height} must be positive integers`);
  }
  if (width * height > MAX_HEATMAP_PIXELS) {
    throw new RangeError(`heatmap of ${width} x ${height} pixels exceeds the limit of ${MAX_HEATMAP_PIXELS}`);
  }
  if (req.origin.length !== 3 || req.corners.length !== 12) {
    throw new RangeError('heatmap request needs an origin of 3 numbers and 4 corner directions (12 numbers)');
  }
  for (const v of [...req.origin, ...req.corners]) {
    if (!Number.isFinite(v)) throw new RangeError('heatmap origin and corner directions must be finite numbers');
  }
}

const ray: Ray = { ox: 0, oy: 0, oz: 0, dx: 0, dy: 0, dz: 1, tMin: 0, tMax: Infinity };
const hit: Hit = { t: Infinity, prim: -1, u: 0, v: 0 };
const counters: TraversalCounters = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };

export function computeHeatmap(
  bvh: BVH,
  mesh: Mesh,
  req: HeatmapRequest,
  onProgress?: (fraction: number) => void,
): HeatmapResult {
  checkHeatmapRequest(req);
  const { width: w, height: h } = req;
  const c = req.corners;
  const boxTests = new Uint32Array(w * h);
  const triangleTests = new Uint32Array(w * h);
  const hitMask = new Uint8Array(w * h);
  ray.ox = req.origin[0];
  ray.oy = req.origin[1];
  ray.oz = req.origin[2];
  let hits = 0;
  let sumBox = 0;
  let sumTri = 0;
  for (let j = 0; j < h; j++) {
    const v = (j + 0.5) / h;
    // Left and right edge directions of this row.
    const lx = c[0] + (c[6] - c[0]) * v;
    const ly = c[1] + (c[7] - c[1]) * v;
    const lz = c[2] + (c[8] - c[2]) * v;
    const rx = c[3] + (c[9] - c[3]) * v;
    const ry = c[4] + (c[10] - c[4]) * v;
    const rz = c[5] + (c[11] - c[5]) * v;
    for (let i = 0; i < w; i++) {
      const u = (i + 0.5) / w;
      ray.dx = lx + (rx - lx) * u;
      ray.dy = ly + (ry - ly) * u;
      ray.dz = lz + (rz - lz) * u;
      counters.boxTests = 0;
      counters.triangleTests = 0;
      counters.nodesVisited = 0;
      const k = j * w + i;
      if (closestHit(bvh, mesh, ray, hit, { counters })) {
        hitMask[k] = 1;
        hits++;
      }
      boxTests[k] = counters.boxTests;
      triangleTests[k] = counters.triangleTests;
      sumBox += counters.boxTests;
      sumTri += counters.triangleTests;
    }
    if (onProgress && (j & 15) === 15) onProgress((j + 1) / h);
  }
  return {
    width: w,
    height: h,
    boxTests,
    triangleTests,
    hit: hitMask,
    totals: { rays: w * h, hits, boxTests: sumBox, triangleTests: sumTri, triangles: bvh.triangleCount },
  };
}
