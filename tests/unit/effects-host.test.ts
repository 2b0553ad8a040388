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
import { loadSceneMesh } from '../../src/scenes/load';
import { triangleSoup } from '../../src/scenes/moving';

const mesh = torus(32, 16);
const indices = mesh.indices as Uint32Array;

interface Frame {
  rebuilt: boolean;
  rebuilds: number;
  quality: number;
  boxTestsPerRay: number;
  /** A whole box set (a rebuild or the first frame), else null and `bounds` updates the page's boxes in place. */
  boxes: { bounds: Float32Array; nodeIds: Uint32Array } | null;
  bounds: Float32Array | null;
  positions: Float32Array;
  /** The boxes the page shows after this frame (test side: the last box set, its bounds patched by refits). */
  shown: { bounds: Float32Array; nodeIds: Uint32Array };
}

async function runFrames(
  params: EffectParams,
  frames: number | number[],
  scene: { sceneId: string; positions: Float32Array; indices: Uint32Array } = {
    sceneId: 't',
    positions: mesh.positions,
    indices,
  },
): Promise<{ frames: Frame[]; transfers: number[] }> {
  const list = typeof frames === 'number' ? Array.from({ length: frames }, (_, i) => i + 1) : frames;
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
    scene: { ...scene, positions: scene.positions.slice(), params },
  });
  for (const k of list) await host.handle({ type: 'step', run: 1, frame: k });
  expect(got[0]).toEqual({ type: 'started', run: 1 });
  let shown: Frame['shown'] | null = null;
  const out = got.slice(1).map((m) => {
    if (m.type !== 'frame') throw new Error(`unexpected ${m.type}: ${'message' in m ? m.message : ''}`);
    const f = m.data as unknown as Frame;
    if (f.boxes) shown = { bounds: f.boxes.bounds.slice(), nodeIds: f.boxes.nodeIds };
    else {
      expect(f.bounds!.length).toBe(shown!.bounds.length);
      shown = { bounds: f.bounds!.slice(), nodeIds: shown!.nodeIds };
    }
    f.shown = shown;
    return f;
  });
  expect(got.slice(1).map((m) => (m as { frame: number }).frame)).toEqual(list);
  return { frames: out, transfers };
}

describe('effect host + motion simulation', () => {
  it('always refit never rebuilds and its quality ratio drifts up; always rebuild rebuilds every frame', async () => {
    const refitOnly = await runFrames({ policy: 'refit', threshold: 1.3 }, 20);
    expect(refitOnly.frames.every((f) => !f.rebuilt)).toBe(true);
    expect(Math.max(...refitOnly.frames.map((f) => f.quality))).toBeGreaterThan(1.05);
    // The first frame brings the whole box set (5 buffers); refits only positions and bounds (2).
    expect(refitOnly.transfers).toEqual([5, ...new Array(19).fill(2)]);
    expect(refitOnly.frames.slice(1).every((f) => f.boxes === null && f.bounds !== null)).toBe(true);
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
    expect(a.frames[7].shown.bounds).toEqual(b.frames[7].shown.bounds);
    // The frame's tree is a valid tree over the frame's positions: a fresh build over them has the same root box.
    const last = a.frames[7];
    const fresh = buildBVH({ positions: last.positions, indices });
    expect(Array.from(last.shown.bounds.subarray(0, 6))).toEqual(Array.from(fresh.f32.subarray(0, 6)));
  });

  it('a frame asked for out of sequence (a seek) is the frame a run from the start shows', async () => {
    for (const policy of ['refit', 'threshold']) {
      const seq = await runFrames({ policy, threshold: 1.1 }, 12);
      // Straight to 12, then back to 5 and on to 6: each equals the sequential run's frame, boxes patched or whole.
      const seek = await runFrames({ policy, threshold: 1.1 }, [12, 5, 6]);
      for (const [i, k] of [
        [0, 12],
        [1, 5],
        [2, 6],
      ]) {
        const want = seq.frames[k - 1];
        const got = seek.frames[i];
        expect(got.positions).toEqual(want.positions);
        expect(got.rebuilds).toBe(want.rebuilds);
        expect(got.quality).toBe(want.quality);
        expect(got.shown.nodeIds).toEqual(want.shown.nodeIds);
        // A seek sends a whole box set (boxSetOf); the sequential run patched bounds in place: the same boxes.
        expect(got.shown.bounds).toEqual(want.shown.bounds);
      }
      expect(seek.frames[0].boxes).not.toBeNull();
      expect(seek.frames[2].boxes === null).toBe(!seek.frames[2].rebuilt);
    }
  });

  it('drift-apart: refitting forever costs the fixed rays more and more box tests; rebuilding keeps them low', async () => {
    const soup = triangleSoup(await loadSceneMesh('bunny'));
    const scene = { sceneId: 'drift-apart', positions: soup.positions, indices: soup.indices as Uint32Array };
    // Frames 1..150 (5 s: the parts are near their farthest at 6 s); always rebuild straight at 150 (a seek).
    const refitOnly = await runFrames({ policy: 'refit', threshold: 1.3 }, 150, scene);
    const rebuild = await runFrames({ policy: 'rebuild', threshold: 1.3 }, [150], scene);
    const q = refitOnly.frames.filter((_, i) => (i + 1) % 30 === 0).map((f) => f.quality);
    for (let i = 1; i < q.length; i++) expect(q[i]).toBeGreaterThan(q[i - 1]);
    expect(q[q.length - 1]).toBeGreaterThan(1.5);
    expect(rebuild.frames[0].rebuilds).toBe(150);
    expect(refitOnly.frames[149].boxTestsPerRay).toBeGreaterThan(3 * rebuild.frames[0].boxTestsPerRay);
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
