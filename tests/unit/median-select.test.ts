/**
 * The WASM median builder's histogram select (src/wasm/assembly/build-median.ts) against the TS median builder's
 * quickselect, on nodes big enough to take that path (hundreds to thousands of triangles), for distributions that
 * stress it: a tight cluster plus outliers (the median's bucket holds almost everything), few distinct values (ties
 * decided by triangle index), all centroids coincident, signed zeros, and a 1e30 spread around a 1e-3 cluster.
 * Every inner node of the TS tree is checked against rule 5 computed by sorting, and the WASM tree must equal it word
 * for word (also for the LBVH builders, whose Morton quantization these distributions stress as well).
 */
import fc from 'fast-check';
import { beforeAll, describe, expect, it } from 'vitest';
import { buildBVH } from '../../src/core/index';
import { mulberry32 } from '../../src/core/random';
import type { BVH, Mesh } from '../../src/core/types';
import { ensureWasmBuilt } from '../../src/wasm/ensure-built.mjs';
import { createWasmCore, type WasmCore } from '../../src/wasm/wasm-core';

let core: WasmCore;
beforeAll(async () => {
  await ensureWasmBuilt();
  core = await createWasmCore();
}, 120_000);

const KINDS = ['uniform', 'cluster-outliers', 'quantized', 'coincident', 'signed-zero', 'huge-spread'] as const;
type Kind = (typeof KINDS)[number];

function coordinate(kind: Kind, rnd: () => number, i: number): number {
  switch (kind) {
    case 'uniform':
      return rnd() * 10 - 5;
    case 'cluster-outliers':
      return i % 97 === 0 ? rnd() * 1000 : 1 + rnd() * 1e-4;
    case 'quantized':
      return Math.floor(rnd() * 6);
    case 'coincident':
      return 2.5;
    case 'signed-zero':
      return rnd() < 0.4 ? (rnd() < 0.5 ? -0 : 0) : rnd() - 0.5;
    case 'huge-spread':
      return i % 50 === 0 ? (rnd() - 0.5) * 1e30 : rnd() * 1e-3;
  }
}

function makeMesh(kind: Kind, n: number, seed: number): Mesh {
  const rnd = mulberry32(seed);
  const p = new Float32Array(9 * n);
  // Triangles are small around a per-triangle anchor, so their centroids follow the distribution.
  for (let t = 0; t < n; t++) {
    const ax = coordinate(kind, rnd, 3 * t);
    const ay = coordinate(kind, rnd, 3 * t + 1);
    const az = coordinate(kind, rnd, 3 * t + 2);
    for (let v = 0; v < 3; v++) {
      const o = 9 * t + 3 * v;
      const s = kind === 'coincident' || kind === 'quantized' ? 0 : 1e-6;
      p[o] = ax + (v === 1 ? s : 0);
      p[o + 1] = ay + (v === 2 ? s : 0);
      p[o + 2] = az;
    }
  }
  return { positions: p, indices: null };
}

function centroid(mesh: Mesh, t: number, axis: number): number {
  const p = mesh.positions;
  const a = p[9 * t + axis];
  const b = p[9 * t + 3 + axis];
  const c = p[9 * t + 6 + axis];
  return 0.5 * (Math.min(a, b, c) + Math.max(a, b, c));
}

/** Rule 5 of the median builder, by sorting, at every inner node; returns the number of inner nodes checked. */
function checkMedianRule(bvh: BVH, mesh: Mesh, leaf: number): number {
  const under = (node: number, out: number[]): number[] => {
    const o = node * 8;
    const count = bvh.u32[o + 7] >>> 2;
    if (count > 0) {
      const first = bvh.u32[o + 6];
      for (let k = first; k < first + count; k++) out.push(bvh.primIndices[k]);
    } else {
      under(node + 1, out);
      under(bvh.u32[o + 6], out);
    }
    return out;
  };
  let checked = 0;
  for (let node = 0; node < bvh.nodeCount; node++) {
    const o = node * 8;
    if (bvh.u32[o + 7] >>> 2 > 0) continue;
    const all = under(node, []);
    if (all.length <= leaf) throw new Error(`inner node ${node} has only ${all.length} triangles`);
    const ext = [0, 1, 2].map((k) => {
      let lo = Infinity;
      let hi = -Infinity;
      for (const t of all) {
        const c = centroid(mesh, t, k);
        if (c < lo) lo = c;
        if (c > hi) hi = c;
      }
      return hi - lo;
    });
    let axis = 0;
    if (ext[1] > ext[axis]) axis = 1;
    if (ext[2] > ext[axis]) axis = 2;
    if ((bvh.u32[o + 7] & 3) !== axis) throw new Error(`node ${node}: axis ${bvh.u32[o + 7] & 3}, rule says ${axis}`);
    const sorted = [...all].sort((a, b) => centroid(mesh, a, axis) - centroid(mesh, b, axis) || a - b);
    const want = sorted.slice(0, all.length >> 1).sort((a, b) => a - b);
    const got = under(node + 1, []).sort((a, b) => a - b);
    if (want.length !== got.length || want.some((t, i) => t !== got[i])) {
      throw new Error(`node ${node}: left child is not the first floor(n/2) triangles in (centroid, index) order`);
    }
    checked++;
  }
  return checked;
}

describe('median builders: histogram select on big nodes', () => {
  it('every inner node follows rule 5 and the WASM tree equals the TS tree', () => {
    fc.assert(
      fc.property(
        fc.constantFrom(...KINDS),
        fc.integer({ min: 300, max: 2500 }),
        fc.integer({ min: 1, max: 5 }),
        fc.nat(),
        (kind, n, leaf, seed) => {
          const mesh = makeMesh(kind, n, seed);
          const ts = buildBVH(mesh, { strategy: 'median', maxLeafSize: leaf });
          expect(checkMedianRule(ts, mesh, leaf)).toBeGreaterThan(0);
          const wasm = core.build(mesh, { strategy: 'median', maxLeafSize: leaf });
          expect(wasm.nodeCount).toBe(ts.nodeCount);
          expect(Array.from(new Uint32Array(wasm.buffer))).toEqual(Array.from(new Uint32Array(ts.buffer)));
          expect(Array.from(wasm.primIndices)).toEqual(Array.from(ts.primIndices));
        },
      ),
      { seed: 20261213, numRuns: 24 },
    );
  });

  it('each distribution at 20,000 triangles: WASM equals TS word for word (median and LBVH)', () => {
    for (const [kind, strategy] of KINDS.flatMap((k) => [[k, 'median'] as const, [k, 'lbvh'] as const])) {
      const mesh = makeMesh(kind, 20000, 99);
      const ts = buildBVH(mesh, { strategy });
      const wasm = core.build(mesh, { strategy });
      const a = new Uint32Array(ts.buffer);
      const b = new Uint32Array(wasm.buffer);
      expect(b.length, kind).toBe(a.length);
      let firstDiff = -1;
      for (let i = 0; i < a.length && firstDiff < 0; i++) if (a[i] !== b[i]) firstDiff = i;
      expect(firstDiff, `${kind}: first differing word`).toBe(-1);
      expect(
        Array.from(wasm.primIndices).every((t, i) => t === ts.primIndices[i]),
        kind,
      ).toBe(true);
    }
  });
});
