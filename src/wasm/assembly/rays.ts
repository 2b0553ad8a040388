// Exact per-ray queries for the page: rays in doubles (the page's rays are f64 and are never rounded to f32), and per
// ray the answer (t, input triangle, barycentrics u, v) plus that ray's own traversal counters. The worker compares
// these with the recorded TypeScript traversal (src/core/record/), so everything here must equal the TS core's
// closestHit / anyHit with counters exactly: the traversal is trace.ts's (the same loop as the batch kernels, which
// mirrors src/core/query/traverse.ts step for step), only the ray input and the outputs differ.
//
// heatmapRows generates the camera rays of src/core/heatmap.ts inside WASM (same f64 expressions in the same order,
// so the same directions bit for bit) and writes per-pixel box/triangle test counts and a hit mask: one call per
// chunk of rows, no per-ray JS call.

import {
  counter,
  hitBarycentrics,
  lastHitSlot,
  lastHitT,
  lastHitU,
  lastHitV,
  setSceneScale,
  setupRay64,
  traverseOneCounted,
} from './trace';

/** Bytes per input ray of traceRays: origin, direction, tMin, tMax as f64. */
const RAY64_BYTES: usize = 64;

/**
 * Rays [0, rayCount) at `rays` (8 f64 each). Per ray r: outT[r] (f64, Infinity on a miss), outPrim[r] (input triangle
 * index, -1 on a miss), outU/outV[r] (f64 barycentrics of vertices 1 and 2, 0 on a miss), outBox/outTri/outNodes[r]
 * (u32 counters of that ray). `anyHit` != 0 stops at the first accepted hit (then t, prim, u, v are that hit's).
 * A ray the TS core rejects (non-finite, zero direction, tMin > tMax) is a miss with zero counts, as closestHit
 * adds nothing to the counters then. Returns the number of hits.
 */
export function traceRays(
  nodes: usize,
  nodeCount: u32,
  prims: usize,
  tri: usize,
  rays: usize,
  rayCount: u32,
  outT: usize,
  outPrim: usize,
  outU: usize,
  outV: usize,
  outBox: usize,
  outTri: usize,
  outNodes: usize,
  stack: usize,
  test: i32,
  anyHit: i32,
  scale: f64,
): u32 {
  setSceneScale(scale);
  let hits: u32 = 0;
  for (let r: u32 = 0; r < rayCount; r++) {
    const p = rays + <usize>r * RAY64_BYTES;
    const tMax = load<f64>(p, 56);
    let t: f64 = Infinity;
    let prim: i32 = -1;
    let u: f64 = 0,
      v: f64 = 0;
    let nBox: u32 = 0,
      nTri: u32 = 0,
      nNodes: u32 = 0;
    const ok = setupRay64(
      load<f64>(p),
      load<f64>(p, 8),
      load<f64>(p, 16),
      load<f64>(p, 24),
      load<f64>(p, 32),
      load<f64>(p, 40),
      load<f64>(p, 48),
      tMax,
    );
    if (ok) {
      traverseOneCounted(nodes, nodeCount, prims, tri, stack, test, tMax, anyHit != 0);
      nBox = <u32>counter(0);
      nTri = <u32>counter(1);
      nNodes = <u32>counter(2);
      const k = lastHitSlot();
      if (k >= 0) {
        hitBarycentrics(tri, test);
        t = lastHitT();
        prim = load<i32>(prims + ((<usize>k) << 2));
        u = lastHitU();
        v = lastHitV();
        hits++;
      }
    }
    const o4 = (<usize>r) << 2;
    const o8 = (<usize>r) << 3;
    store<f64>(outT + o8, t);
    store<i32>(outPrim + o4, prim);
    store<f64>(outU + o8, u);
    store<f64>(outV + o8, v);
    store<u32>(outBox + o4, nBox);
    store<u32>(outTri + o4, nTri);
    store<u32>(outNodes + o4, nNodes);
  }
  return hits;
}

/**
 * Heatmap rows [row0, row0 + rows) of a width x height image (src/core/heatmap.ts): `cam` holds 15 f64, the origin and
 * the directions through the top-left, top-right, bottom-left and bottom-right image corners. Pixel (i, j) gets the
 * closest-hit ray (tMin 0, tMax Infinity, test `test`) through its centre, the bilinear corner blend computed exactly
 * as computeHeatmap does. Writes, from index 0 for the first row of the chunk, outBox/outTri (u32 counts) and outHit
 * (u8, 1 on a hit). Returns the number of hits in the chunk.
 */
export function heatmapRows(
  nodes: usize,
  nodeCount: u32,
  prims: usize,
  tri: usize,
  stack: usize,
  test: i32,
  scale: f64,
  cam: usize,
  width: u32,
  height: u32,
  row0: u32,
  rows: u32,
  outBox: usize,
  outTri: usize,
  outHit: usize,
): u32 {
  setSceneScale(scale);
  const rox = load<f64>(cam),
    roy = load<f64>(cam, 8),
    roz = load<f64>(cam, 16);
  const c0 = load<f64>(cam, 24),
    c1 = load<f64>(cam, 32),
    c2 = load<f64>(cam, 40),
    c3 = load<f64>(cam, 48),
    c4 = load<f64>(cam, 56),
    c5 = load<f64>(cam, 64),
    c6 = load<f64>(cam, 72),
    c7 = load<f64>(cam, 80),
    c8 = load<f64>(cam, 88),
    c9 = load<f64>(cam, 96),
    c10 = load<f64>(cam, 104),
    c11 = load<f64>(cam, 112);
  const w = <f64>width,
    h = <f64>height;
  let hits: u32 = 0;
  let px: usize = 0;
  for (let j: u32 = row0; j < row0 + rows; j++) {
    const v = (<f64>j + 0.5) / h;
    // Left and right edge directions of this row (computeHeatmap's expressions, same order).
    const lx = c0 + (c6 - c0) * v;
    const ly = c1 + (c7 - c1) * v;
    const lz = c2 + (c8 - c2) * v;
    const rx = c3 + (c9 - c3) * v;
    const ry = c4 + (c10 - c4) * v;
    const rz = c5 + (c11 - c5) * v;
    for (let i: u32 = 0; i < width; i++) {
      const u = (<f64>i + 0.5) / w;
      let nBox: u32 = 0,
        nTri: u32 = 0;
      let hit: u8 = 0;
      if (setupRay64(rox, roy, roz, lx + (rx - lx) * u, ly + (ry - ly) * u, lz + (rz - lz) * u, 0, Infinity)) {
        traverseOneCounted(nodes, nodeCount, prims, tri, stack, test, Infinity, false);
        nBox = <u32>counter(0);
        nTri = <u32>counter(1);
        if (lastHitSlot() >= 0) {
          hit = 1;
          hits++;
        }
      }
      store<u32>(outBox + (px << 2), nBox);
      store<u32>(outTri + (px << 2), nTri);
      store<u8>(outHit + px, hit);
      px++;
    }
  }
  return hits;
}
