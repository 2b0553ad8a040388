/**
 * The effect worker's host (src/effects/worker/host.ts) driven in-process with the motion simulation: steps answer
 * in order with their buffers listed for transfer; the refit / rebuild policy decides rebuilds exactly as specified
 * (always refit: none, and the quality ratio climbs; always rebuild: every frame; a lower threshold rebuilds at
 * least as often as a higher one, and only when the ratio crossed it); the same frame sequence gives the same boxes;
 * a displacement that produces a NaN vertex is refused naming the vertex, and the simulation keeps going afterwards.
 */
import { describe, expect, it } from 'vitest';
import { buildBVH } from '../../src/core/index';
import { torus } from '../../src/core/testing/scenes';
import { createEffectHost } from '../../src/effects/worker/host';
import type { FromEffectWorker } from '../../src/effects/worker/protocol';
import type { EffectParams } from '../../src/effects/types';

const mesh = torus(32, 16);
const indices = mesh.indices as Uint32Array;

interface Frame {
  rebuilt: boolean;
  rebuilds: number;
  quality: number;
  boxes: { bounds: Float32Array; nodeIds: Uint32Array };
  positions: Float32Array;
}

async function runFrames(params: EffectParams, frames: number): Promise<{ frames: Frame[]; transfers: number[] }> {
  const got: FromEffectWorker[] = [];
  const transfers: number[] = [];
  const host = createEffectHost((msg, transfer) => {
    got.push(msg);
    if (msg.type === 'frame') transfers.push(transfer.length);
  });
  await host.handle({
    type: 'start',
    run: 1,
    simulation: 'motion',
    scene: { sceneId: 't', positions: mesh.positions.slice(), indices, params },
  });
  for (let k = 1; k <= frames; k++) await host.handle({ type: 'step', run: 1, frame: k });
  expect(got[0]).toEqual({ type: 'started', run: 1 });
  const out = got.slice(1).map((m) => {
    if (m.type !== 'frame') throw new Error(`unexpected ${m.type}: ${'message' in m ? m.message : ''}`);
    return m.data as unknown as Frame;
  });
  expect(got.slice(1).map((m) => (m as { frame: number }).frame)).toEqual(
    Array.from({ length: frames }, (_, i) => i + 1),
  );
  return { frames: out, transfers };
}

describe('effect host + motion simulation', () => {
  it('always refit never rebuilds and its quality ratio drifts up; always rebuild rebuilds every frame', async () => {
    const refitOnly = await runFrames({ policy: 'refit', threshold: 1.3 }, 20);
    expect(refitOnly.frames.every((f) => !f.rebuilt)).toBe(true);
    expect(Math.max(...refitOnly.frames.map((f) => f.quality))).toBeGreaterThan(1.05);
    expect(refitOnly.transfers.every((n) => n === 5)).toBe(true);
    const rebuildAll = await runFrames({ policy: 'rebuild', threshold: 1.3 }, 6);
    expect(rebuildAll.frames.map((f) => f.rebuilds)).toEqual([1, 2, 3, 4, 5, 6]);
  });

  it('threshold: rebuilds exactly when the refitted ratio exceeds it; lower thresholds rebuild at least as often', async () => {
    const counts: number[] = [];
    for (const threshold of [1.02, 1.1, 1.3, 5]) {
      const { frames } = await runFrames({ policy: 'threshold', threshold }, 30);
      for (const f of frames) expect(f.rebuilt).toBe(f.quality > threshold);
      counts.push(frames[frames.length - 1].rebuilds);
    }
    expect(counts[0]).toBeGreaterThan(0);
    expect(counts[3]).toBe(0);
    for (let i = 1; i < counts.length; i++) expect(counts[i]).toBeLessThanOrEqual(counts[i - 1]);
  });

  it('frames are fixed time steps: the same sequence gives the same boxes, and they bound the moved mesh', async () => {
    const a = await runFrames({ policy: 'threshold', threshold: 1.2 }, 8);
    const b = await runFrames({ policy: 'threshold', threshold: 1.2 }, 8);
    expect(a.frames[7].boxes.bounds).toEqual(b.frames[7].boxes.bounds);
    // The frame's tree is a valid tree over the frame's positions: a fresh build over them has the same root box.
    const last = a.frames[7];
    const fresh = buildBVH({ positions: last.positions, indices });
    expect(Array.from(last.boxes.bounds.subarray(0, 6))).toEqual(Array.from(fresh.f32.subarray(0, 6)));
  });

  it('a scene with a NaN vertex is refused naming it, and the host starts the next run', async () => {
    const got: FromEffectWorker[] = [];
    const host = createEffectHost((msg) => got.push(msg));
    const positions = mesh.positions.slice();
    positions[3 * 7 + 2] = NaN;
    await host.handle({
      type: 'start',
      run: 1,
      simulation: 'motion',
      scene: { sceneId: 't', positions, indices, params: {} },
    });
    await host.handle({ type: 'step', run: 1, frame: 1 });
    expect(got).toEqual([
      { type: 'error', run: 1, frame: -1, message: expect.stringMatching(/vertex 7 has a NaN coordinate/) },
    ]);
    await host.handle({
      type: 'start',
      run: 2,
      simulation: 'nope',
      scene: { sceneId: 't', positions, indices, params: {} },
    });
    expect(got[1]).toMatchObject({ type: 'error', run: 2, message: 'unknown effect simulation "nope"' });
    await host.handle({
      type: 'start',
      run: 3,
      simulation: 'motion',
      scene: { sceneId: 't', positions: mesh.positions.slice(), indices, params: {} },
    });
    await host.handle({ type: 'step', run: 3, frame: 1 });
    await host.handle({ type: 'step', run: 2, frame: 1 }); // a stale run is ignored
    expect(got.slice(2).map((m) => m.type)).toEqual(['started', 'frame']);
  });
});
