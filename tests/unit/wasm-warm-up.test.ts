/**
 * The WASM engine's cold-start warm-up (src/wasm/engine.ts): it grows the memory a coming build needs, and a build
 * after it gives the very tree the TypeScript core builds (oracle: buildBVH on the same mesh, node bytes equal), so
 * warming changes the speed only. The compiled module is shared: a second engine does not compile again.
 */
import { describe, expect, it } from 'vitest';
import { buildBVH } from '../../src/core';
import { icosphere } from '../../src/core/testing';
import { buildBytesFor, createWasmEngine, WARM_UP_TRIANGLES, type WasmTree } from '../../src/wasm/engine';
import { compileModule } from '../../src/wasm/load';

describe('WASM warm-up', () => {
  it('grows memory for the expected mesh, and the next build is the TS core’s tree', async () => {
    const engine = await createWasmEngine();
    const report = engine.warmUp(200_000);
    expect(report.buildsMs).toBeGreaterThanOrEqual(0);
    expect(engine.core.memoryBytes).toBeGreaterThanOrEqual(buildBytesFor(200_000));
    const mesh = icosphere(4);
    for (const strategy of ['median', 'sah-binned', 'lbvh'] as const) {
      const ours = engine.build(mesh, { strategy, maxLeafSize: 4 }) as WasmTree;
      const ref = buildBVH(mesh, { strategy, maxLeafSize: 4 });
      expect(ours.bvh.nodeCount).toBe(ref.nodeCount);
      expect(new Uint8Array(ours.bvh.buffer)).toEqual(new Uint8Array(ref.buffer));
      expect(Array.from(ours.bvh.primIndices)).toEqual(Array.from(ref.primIndices));
    }
    expect(WARM_UP_TRIANGLES).toBeGreaterThan(1000);
  });

  it('compiles the module once per process', async () => {
    const a = await compileModule();
    await createWasmEngine();
    expect(await compileModule()).toBe(a);
  });
});
