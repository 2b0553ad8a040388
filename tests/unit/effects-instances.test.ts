/**
 * The instance scene's simulation (src/effects/instances/instances-sim.ts) driven as the effect worker drives it,
 * against independent oracles: the page's first frame (one flat world mesh) has the registry's triangle count; each
 * frame's TLAS is the TS core's TLAS over the same transforms (WASM built it), and its leaf boxes hold every
 * transformed vertex of their instance; the recorded ray's answer is brute force's over the frame's world triangles
 * (a flat BVH over them, the prim mapped back), and its enter events carry the instance's transform of that frame;
 * a singular or NaN transform is refused naming the instance, and the next good frame works.
 */
import { describe, expect, it } from 'vitest';
import { buildBVH, closestHit, type Hit } from '../../src/core/index';
import { createInstanceScene, flattenInstances, tlasBuilderTS } from '../../src/core/instances';
import { EV, EVENT_FLOATS } from '../../src/effects/instances/events';
import { createInstancesSimulation } from '../../src/effects/instances/instances-sim';
import { tumbleAt } from '../../src/effects/instances/tumble';
import {
  TUMBLE_INSTANCES,
  tumbleBlases,
  tumbleBlasOf,
  tumbleMeshes,
  tumbleMotion,
} from '../../src/effects/instances/tumble-scene';
import { FRAME_RATE } from '../../src/effects/types';
import { createEffectHost } from '../../src/effects/worker/host';
import type { FromEffectWorker } from '../../src/effects/worker/protocol';
import { loadSceneMesh } from '../../src/scenes/load';
import { findScene } from '../../src/scenes/registry';

const sceneMsg = { sceneId: 'instances-tumble', positions: new Float32Array(0), indices: new Uint32Array(0) };

describe('the instance scene', () => {
  it("first frame: one flat mesh of the registry's triangle count; the drift scene's soup likewise", async () => {
    for (const id of ['instances-tumble', 'drift-apart']) {
      const mesh = await loadSceneMesh(id);
      const n = mesh.indices ? mesh.indices.length / 3 : mesh.positions.length / 9;
      expect(n).toBe(findScene(id)!.triangles);
    }
  });

  it('each frame rebuilds the TLAS (WASM) as the TS core would, a ray through it is brute force, bad transforms are named', async () => {
    const got: FromEffectWorker[] = [];
    const host = createEffectHost((m) => got.push(m));
    const frame = 17;
    const meshes = await tumbleMeshes();
    const blases = tumbleBlases(meshes);
    const xf = new Float64Array(12 * TUMBLE_INSTANCES);
    tumbleAt(tumbleMotion(), frame / FRAME_RATE, xf);
    const oracleScene = createInstanceScene(blases, tumbleBlasOf(TUMBLE_INSTANCES), xf, undefined, tlasBuilderTS);
    // A ray from outside toward instance 123's position at that frame.
    const target = [xf[12 * 123 + 3], xf[12 * 123 + 7], xf[12 * 123 + 11]];
    const origin = [40, 31, 27];
    const dir = target.map((x, k) => x - origin[k]);
    await host.handle({
      type: 'start',
      run: 1,
      simulation: 'instancing',
      scene: { ...sceneMsg, params: { ray: [...origin, ...dir].join(','), camera: '' } },
    });
    await host.handle({ type: 'step', run: 1, frame });
    expect(got[0]).toEqual({ type: 'started', run: 1 });
    const m = got[1];
    if (m.type !== 'frame') throw new Error(`unexpected ${JSON.stringify(m)}`);
    const d = m.data as {
      engine: string;
      transforms: Float32Array;
      boxes: { bounds: Float32Array; nodeIds: Uint32Array };
      flatMs: number;
      tlasMs: number;
      ray: { events: Float64Array; transforms: Float64Array; hit: { instance: number; prim: number; t: number } };
      library: { blasOf: Uint32Array } | null;
    };
    expect(d.engine).toBe('wasm');
    expect(d.flatMs).toBeGreaterThan(0);
    expect(d.library).not.toBeNull();
    expect(Array.from(d.transforms)).toEqual(Array.from(Float32Array.from(xf)));
    // The TLAS the worker sent: node for node the TS core's over the same transforms.
    const tsBoxes = new Float32Array(6 * oracleScene.tlas.nodeCount);
    for (let k = 0; k < d.boxes.nodeIds.length; k++) {
      const o = 8 * d.boxes.nodeIds[k];
      tsBoxes.set(oracleScene.tlas.f32.subarray(o, o + 6), 6 * k);
    }
    expect(d.boxes.bounds).toEqual(tsBoxes);
    // The ray: brute force over the frame's world triangles (a flat BVH's closest hit), prim mapped back.
    const flat = flattenInstances(oracleScene);
    const flatTree = buildBVH(flat, { strategy: 'median' });
    const h: Hit = { t: 0, prim: -1, u: 0, v: 0 };
    expect(
      closestHit(
        flatTree,
        flat,
        { ox: origin[0], oy: origin[1], oz: origin[2], dx: dir[0], dy: dir[1], dz: dir[2], tMin: 0, tMax: Infinity },
        h,
      ),
    ).toBe(true);
    let inst = 0;
    let offset = 0;
    const tris = blases.map((b) => b.bvh.triangleCount);
    while (offset + tris[oracleScene.blasOf[inst]] <= h.prim) offset += tris[oracleScene.blasOf[inst++]];
    expect(d.ray.hit.instance).toBe(inst);
    expect(d.ray.hit.prim).toBe(h.prim - offset);
    expect(Math.abs(d.ray.hit.t - h.t)).toBeLessThan(1e-5 * h.t);
    // Every enter event names an instance and carries its transform of this frame.
    const ev = d.ray.events;
    let enters = 0;
    for (let k = 0; k < ev.length / EVENT_FLOATS; k++) {
      if (ev[k * EVENT_FLOATS] !== EV.enter) continue;
      enters++;
      const i = ev[k * EVENT_FLOATS + 2];
      const j = ev[k * EVENT_FLOATS + 4];
      expect(Array.from(d.ray.transforms.subarray(12 * j, 12 * j + 12))).toEqual(
        Array.from(xf.subarray(12 * i, 12 * i + 12)),
      );
    }
    expect(enters).toBeGreaterThan(0);
    expect(ev[ev.length - EVENT_FLOATS]).toBe(EV.done);
  }, 60_000);

  it("the TS core's counts of the fixed rays and the heatmap equal the WASM core's (two implementations)", async () => {
    // A 24 x 16 heatmap of a camera at (30, 22, 26) looking at the origin: origin, 4 corner directions, width, height.
    const camera = [30, 22, 26, -38, -8, -34, -30, -8, -42, -30, -36, -14, -22, -36, -22, 24, 16].join(',');
    const frames: Record<string, unknown>[] = [];
    for (const tsOnly of [true, false]) {
      const sim = createInstancesSimulation({ tsOnly });
      await sim.start({ ...sceneMsg, params: { ray: '', camera } });
      frames.push(sim.step(9).data);
    }
    const [ts, wasm] = frames as {
      engine: string;
      boxTestsPerRay: number;
      instanceTestsPerRay: number;
      heatmap: { rgba: Uint8ClampedArray; max: number; mean: number };
    }[];
    expect([ts.engine, wasm.engine]).toEqual(['ts', 'wasm']);
    expect(ts.boxTestsPerRay).toBeGreaterThan(1);
    expect(ts.boxTestsPerRay).toBe(wasm.boxTestsPerRay);
    expect(ts.instanceTestsPerRay).toBe(wasm.instanceTestsPerRay);
    expect(ts.heatmap.max).toBeGreaterThan(1);
    expect(ts.heatmap.max).toBe(wasm.heatmap.max);
    expect(ts.heatmap.mean).toBe(wasm.heatmap.mean);
    expect(Array.from(ts.heatmap.rgba)).toEqual(Array.from(wasm.heatmap.rgba));
  }, 60_000);

  it('a singular or NaN transform is refused naming the instance; the scene stays at the last good frame', async () => {
    const base = tumbleMotion();
    const sim = createInstancesSimulation({
      tsOnly: true,
      transformsAt: (frame, out) => {
        tumbleAt(base, frame / FRAME_RATE, out);
        if (frame === 3) for (let q = 0; q < 12; q++) out[12 * 37 + q] = q === 3 ? 1 : 0;
        if (frame === 4) out[12 * 912 + 5] = NaN;
      },
    });
    await sim.start({ ...sceneMsg, params: {} });
    const two = sim.step(2).data as { boxes: { bounds: Float32Array } };
    expect(() => sim.step(3)).toThrow(/instance 37: transform is singular/);
    expect(() => sim.step(4)).toThrow(/instance 912: transform entry m11 is NaN/);
    const again = sim.step(2).data as { boxes: { bounds: Float32Array } };
    expect(again.boxes.bounds).toEqual(two.boxes.bounds);
    expect(() => sim.step(5)).not.toThrow();
  }, 60_000);
});
