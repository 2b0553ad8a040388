/**
 * The WASM engine (src/wasm/engine.ts) behind the CLI's Engine interface: same answers as the TS engine, a clear
 * error (not a trap) when a mesh does not fit the memory the page can get, and the core stays usable afterwards.
 */
import bunny from 'bunny';
import { beforeAll, describe, expect, it } from 'vitest';
import { createTsEngine } from '../../src/cli/ts-engine';
import type { Mesh } from '../../src/core/types';
import { bruteForceClosestHit } from '../../src/core/index';
import { createWasmEngine, WASM_TRIANGLE_THRESHOLD, type WasmEngine } from '../../src/wasm/engine';
import { ensureWasmBuilt } from '../../src/wasm/ensure-built.mjs';
import { createWasmCore } from '../../src/wasm/wasm-core';

const b = bunny as unknown as { positions: number[][]; cells: number[][] };
const bunnyMesh: Mesh = { positions: new Float32Array(b.positions.flat()), indices: new Uint32Array(b.cells.flat()) };

/** A non-indexed strip of n thin triangles along x (n * 36 bytes of positions). */
function strip(n: number): Mesh {
  const p = new Float32Array(9 * n);
  for (let i = 0; i < n; i++) p.set([i, 0, 0, i + 1, 0, 0, i, 1, 0.5], 9 * i);
  return { positions: p, indices: null };
}

let engine: WasmEngine;
beforeAll(async () => {
  await ensureWasmBuilt();
  engine = await createWasmEngine();
}, 120_000);

/** The npm bunny spans about 10 units ([-5, 5] x [0, 9.7] x [-3.7, 3.8]): rays are aimed by its bounds. */
function boundsOf(mesh: Mesh): { lo: number[]; hi: number[]; mid: number[] } {
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < mesh.positions.length; i++) {
    lo[i % 3] = Math.min(lo[i % 3], mesh.positions[i]);
    hi[i % 3] = Math.max(hi[i % 3], mesh.positions[i]);
  }
  return { lo, hi, mid: [0, 1, 2].map((k) => (lo[k] + hi[k]) / 2) };
}
const box = boundsOf(bunnyMesh);

describe('WASM engine', () => {
  it('answers like the TS engine (build, metrics, closest and any hits)', () => {
    const ts = createTsEngine();
    const rays = new Float64Array(6 * 64);
    // A row of rays across the bunny's middle (x from side to side at mid height), from in front of it.
    let bruteHits = 0;
    for (let i = 0; i < 64; i++) {
      const x = box.lo[0] + ((i + 0.5) / 64) * (box.hi[0] - box.lo[0]);
      rays.set([x, box.mid[1], box.hi[2] + 1, 0, 0, -1], 6 * i);
      const h = { t: Infinity, prim: -1, u: 0, v: 0 };
      if (
        bruteForceClosestHit(
          bunnyMesh,
          { ox: x, oy: box.mid[1], oz: box.hi[2] + 1, dx: 0, dy: 0, dz: -1, tMin: 0, tMax: Infinity },
          h,
        )
      )
        bruteHits++;
    }
    expect(bruteHits).toBeGreaterThan(20);
    for (const strategy of ['median', 'sah-binned', 'sah-sweep', 'lbvh'] as const) {
      const wt = engine.build(bunnyMesh, { strategy });
      const tt = ts.build(bunnyMesh, { strategy });
      expect(wt.strategy).toBe(strategy);
      expect(engine.metrics(wt)).toEqual(ts.metrics(tt));
      const opts = { triangle: 'watertight' as const, counters: null };
      const [t1, p1, t2, p2] = [new Float64Array(64), new Int32Array(64), new Float64Array(64), new Int32Array(64)];
      const hits = engine.traceClosest(wt, rays, t1, p1, opts);
      expect(hits).toBe(ts.traceClosest(tt, rays, t2, p2, opts));
      expect(hits).toBe(bruteHits);
      expect(Array.from(p1)).toEqual(Array.from(p2));
      expect(Array.from(t1)).toEqual(Array.from(t2));
      const [h1, h2] = [new Uint8Array(64), new Uint8Array(64)];
      expect(engine.traceAny(wt, rays, h1, opts)).toBe(ts.traceAny(tt, rays, h2, opts));
      expect(Array.from(h1)).toEqual(Array.from(h2));
      engine.dispose(wt);
    }
  });

  it('refits a tree after its mesh moved in place', () => {
    const mesh: Mesh = { positions: bunnyMesh.positions.slice(), indices: bunnyMesh.indices };
    const tree = engine.build(mesh, { strategy: 'sah-binned' });
    for (let i = 1; i < mesh.positions.length; i += 3) mesh.positions[i] += 10;
    const r = engine.refit(tree);
    // A pure translation keeps the tree as good as built (up to f32 rounding of the moved coordinates).
    expect(r.qualityRatio).toBeCloseTo(1, 5);
    const t = new Float64Array(1);
    const p = new Int32Array(1);
    // A ray through the moved bunny's middle, above the unmoved one (which it misses: brute force).
    const ray = {
      ox: box.mid[0],
      oy: box.mid[1] + 10,
      oz: box.hi[2] + 1,
      dx: 0,
      dy: 0,
      dz: -1,
      tMin: 0,
      tMax: Infinity,
    };
    expect(bruteForceClosestHit(bunnyMesh, ray, { t: 0, prim: -1, u: 0, v: 0 })).toBe(false);
    const want = { t: 0, prim: -1, u: 0, v: 0 };
    expect(bruteForceClosestHit(mesh, ray, want)).toBe(true);
    const rays = new Float64Array([ray.ox, ray.oy, ray.oz, 0, 0, -1]);
    expect(engine.traceClosest(tree, rays, t, p, { triangle: 'watertight', counters: null })).toBe(1);
    expect(p[0]).toBe(want.prim);
    expect(t[0]).toBe(want.t);
  });

  it('exports a positive triangle threshold for the worker', () => {
    expect(Number.isInteger(WASM_TRIANGLE_THRESHOLD)).toBe(true);
    expect(WASM_TRIANGLE_THRESHOLD).toBeGreaterThan(0);
  });
});

describe('WASM memory limits', () => {
  it('a mesh too big for the memory cap is a clear error, and the core still works afterwards', async () => {
    const core = await createWasmCore({ maxMemoryMiB: 16 });
    // 200k triangles: 7 MiB of positions plus the tree and scratch, well over 16 MiB.
    expect(() => core.build(strip(200_000))).toThrow(/^mesh too large for WASM memory: needs \d+ MiB$/);
    const small = strip(1000);
    const tree = core.build(small, { strategy: 'sah-binned' });
    expect(tree.nodeCount).toBeGreaterThan(0);
    const t = new Float64Array(1);
    const p = new Int32Array(1);
    expect(core.traceClosest(tree, small, new Float64Array([10.25, 0.25, 5, 0, 0, -1]), t, p)).toBe(1);
    expect(p[0]).toBe(10);
  });

  it('the error names the MiB needed, which grows with the mesh', async () => {
    const core = await createWasmCore({ maxMemoryMiB: 4 });
    const need = (n: number): number => {
      try {
        core.build(strip(n));
      } catch (e) {
        return Number(/needs (\d+) MiB/.exec((e as Error).message)?.[1]);
      }
      return 0;
    };
    const a = need(100_000);
    const c = need(400_000);
    expect(a).toBeGreaterThan(4);
    expect(c).toBeGreaterThan(3 * a);
  });
});
