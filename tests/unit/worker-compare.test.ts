/**
 * The worker's 'compare' job through the real client and runtime (in-process fake worker, structuredClone): rows and
 * progress stream before the result, the rows' trees equal the core's own builds of the same mesh, and a cancel is
 * acknowledged by the worker, after which it posts nothing more of that comparison.
 */
import { describe, expect, it } from 'vitest';
import { buildBVH, sahCost } from '../../src/core';
import { defaultCamera } from '../../src/core/measure/index';
import type { MeasureProgress, MeasureRow } from '../../src/core/measure/types';
import { BVHWorkerClient, CANCELLED } from '../../src/worker/client';
import { randomMesh } from './record-fixtures';
import { makeHarness } from './worker-harness';

const BUILD = { strategy: 'sah-binned' as const, maxLeafSize: 4 };

function newClient() {
  const h = makeHarness();
  const errors: string[] = [];
  const client = new BVHWorkerClient({ onProgress: () => {}, onError: (m) => errors.push(m) }, h.spawn);
  return { h, client, errors };
}

describe("worker 'compare' job", () => {
  it('streams progress and one row per configuration, trees equal to the core building the same mesh', async () => {
    const { client, errors } = newClient();
    await client.loadScene('rand-300', BUILD, 'ts');
    const mesh = randomMesh(300, 300, false, true);
    const rows: MeasureRow[] = [];
    const progress: MeasureProgress[] = [];
    const done = await client.compare(
      { preset: 'quick', camera: defaultCamera(mesh, 8, 6), engine: 'ts', knobs: ['strategy'] },
      { onProgress: (p) => progress.push(p), onRow: (r) => rows.push(r) },
    );
    expect(errors).toEqual([]);
    expect(rows.map((r) => r.id)).toHaveLength(8);
    expect(done.summary.engine).toBe('ts');
    expect(done.summary.triangles).toBe(300);
    for (let i = 1; i < progress.length; i++)
      expect(progress[i].fraction).toBeGreaterThanOrEqual(progress[i - 1].fraction);
    expect(progress.at(-1)!.fraction).toBe(1);
    for (const r of rows) {
      const bvh = buildBVH(mesh, { strategy: r.strategy, bins: r.bins ?? undefined, maxLeafSize: r.leafSize });
      expect({ nodes: r.nodes, sah: r.sahCost }, r.label).toEqual({ nodes: bvh.nodeCount, sah: sahCost(bvh) });
    }
  });

  it('cancel is acknowledged by the worker, which posts nothing more of that comparison', async () => {
    const { h, client } = newClient();
    await client.loadScene('rand-3000', BUILD, 'ts');
    const mesh = randomMesh(3000, 3000, false, true);
    let rows = 0;
    let ack: Promise<string> | null = null;
    const run = client.compare(
      { preset: 'default', camera: defaultCamera(mesh, 32, 24), engine: 'ts' },
      {
        onProgress: () => {},
        onRow: () => {
          rows++;
          if (rows === 1) ack = client.cancelCompare();
        },
      },
    );
    await expect(run).rejects.toThrow(CANCELLED);
    expect(await ack!).toBe('acknowledged');
    const log = h.posted[0];
    const at = log.findIndex((m) => m.type === 'compare-cancelled');
    expect(at).toBeGreaterThan(0);
    expect(log.slice(at + 1).filter((m) => m.type.startsWith('compare'))).toEqual([]);
    expect(log.some((m) => m.type === 'compare-done')).toBe(false);
    expect(client.restarts).toBe(0);
    // The worker is free again: a ray answers.
    expect(
      (
        await client.heatmap({
          width: 2,
          height: 2,
          origin: [0, 0, 9],
          corners: [-1, 1, -9, 1, 1, -9, -1, -1, -9, 1, -1, -9],
        })
      ).type,
    ).toBe('heatmap-ready');
  });

  it('with no comparison running, cancelCompare says so', async () => {
    const { client } = newClient();
    expect(await client.cancelCompare()).toBe('idle');
  });
});
