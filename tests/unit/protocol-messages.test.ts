/**
 * The message protocol: lanes, the transfer lists (every buffer of a message moves, none is copied, and a buffer
 * shared by two views is listed once), and the engine choice (auto picks WASM by mesh size, user override, fallback
 * to TypeScript with a message when WASM cannot load).
 */
import { describe, expect, it } from 'vitest';
import { buildBVH } from '../../src/core';
import { boxSetOf } from '../../src/worker/boxes';
import { EngineSelector } from '../../src/worker/engine';
import { meshAttributesOf } from '../../src/worker/mesh-attributes';
import type { LoadStages } from '../../src/worker/protocol';

const NO_STAGES: LoadStages = {
  fetch: 0,
  decompress: 0,
  parse: 0,
  build: 0,
  prepare: 0,
  transfer: 0,
  upload: 0,
  firstFrame: 0,
};
import { EventWriter, type EventBatch, toWire } from '../../src/worker/event-codec';
import { laneOf, requestTransferables, supersedes, transferablesOf, type FromWorker } from '../../src/worker/protocol';
import { statsOf } from '../../src/worker/runtime';
import { randomMesh } from './record-fixtures';

describe('protocol', () => {
  it('assigns requests to lanes', () => {
    expect(laneOf('load-scene')).toBe('scene');
    expect(laneOf('load-file')).toBe('scene');
    expect(laneOf('record-build')).toBe('record');
    expect(laneOf('record-ray')).toBe('record');
    expect(laneOf('heatmap')).toBe('heatmap');
    expect(supersedes('scene', 'record')).toBe(true);
    expect(supersedes('scene', 'heatmap')).toBe(true);
    expect(supersedes('record', 'record')).toBe(true);
    expect(supersedes('record', 'scene')).toBe(false);
    expect(supersedes('heatmap', 'record')).toBe(false);
    expect(supersedes('record', 'heatmap')).toBe(false);
  });

  it('scene-ready transfers the mesh and every box buffer; structuredClone detaches them all', () => {
    const mesh = randomMesh(3, 50, false, true);
    const bvh = buildBVH(mesh);
    const msg: FromWorker = {
      type: 'scene-ready',
      gen: 1,
      sceneId: 's',
      positions: mesh.positions,
      indices: mesh.indices!,
      attributes: meshAttributesOf(mesh.positions, mesh.indices!),
      boxes: boxSetOf(bvh),
      stats: statsOf(bvh, 1, 'ts'),
      stages: NO_STAGES,
      sentAt: 0,
    };
    const sent = Array.from(mesh.positions);
    const transfer = transferablesOf(msg);
    // positions, normals, indices, the box set's bounds, nodeIds, depthStart, leafStart and isLeaf, and its
    // topology's depth, parent, left, right, leafCount and boxOf.
    expect(transfer).toHaveLength(14);
    const topology = msg.boxes.topology!;
    const got = structuredClone(msg, { transfer });
    expect(mesh.positions.byteLength).toBe(0);
    expect(mesh.indices!.byteLength).toBe(0);
    expect(msg.attributes.normals.byteLength).toBe(0);
    for (const a of Object.values(topology)) expect(a.byteLength).toBe(0);
    if (got.type !== 'scene-ready') throw new Error('wrong message type');
    expect(Array.from(got.positions)).toEqual(sent);
    expect(got.indices.length).toBe(150);
  });

  it('lists a buffer shared by positions and indices once (a double listing throws DataCloneError)', () => {
    const buf = new ArrayBuffer(48);
    const mesh = randomMesh(1, 2, false, false);
    const msg: FromWorker = {
      type: 'scene-ready',
      gen: 1,
      sceneId: 's',
      positions: new Float32Array(buf, 0, 9),
      indices: new Uint32Array(buf, 36, 3),
      attributes: meshAttributesOf(new Float32Array(9), new Uint32Array([0, 1, 2])),
      boxes: boxSetOf(buildBVH(mesh)),
      stats: statsOf(buildBVH(mesh), 1, 'ts'),
      stages: NO_STAGES,
      sentAt: 0,
    };
    expect(() => structuredClone(msg, { transfer: transferablesOf(msg) })).not.toThrow();
  });

  it('event batches transfer their column buffer and their extra pool', () => {
    const batches: EventBatch[] = [];
    const w = new EventWriter((b) => batches.push(b));
    w.nodeCreated(0, -1, 0, [0, 0, 0, 1, 1, 1], 0, 1);
    w.flush();
    const msg: FromWorker = { type: 'events', gen: 1, stream: 'build', batch: toWire(batches[0]), sentAt: 0 };
    expect(transferablesOf(msg)).toEqual([batches[0].x.buffer, batches[0].extra.buffer]);
    const bytes = new ArrayBuffer(8);
    expect(
      requestTransferables({ type: 'load-file', gen: 1, fileName: 'a', bytes, build: { strategy: 'median' } }),
    ).toEqual([bytes]);
    expect(requestTransferables({ type: 'cancel', gen: 1 })).toEqual([]);
  });
});

describe('engine choice', () => {
  it('auto picks WASM at or above the threshold, TS below; the user can force either', async () => {
    const sel = new EngineSelector(async () => ({
      ...(await import('../../src/wasm/engine')),
      WASM_TRIANGLE_THRESHOLD: 1000,
    }));
    expect((await sel.pick('auto', 999)).engine.name).toBe('ts');
    expect((await sel.pick('auto', 1000)).engine.name).toBe('wasm');
    expect((await sel.pick('ts', 1e6)).engine.name).toBe('ts');
    expect((await sel.pick('wasm', 10)).engine.name).toBe('wasm');
  });

  it('falls back to TS with a message when WASM fails to load, in auto mode too (at any size)', async () => {
    const broken = new EngineSelector(async () => {
      throw new Error('CompileError: bad magic');
    });
    const p = await broken.pick('wasm', 10);
    expect(p.engine.name).toBe('ts');
    expect(p.notice).toMatch(
      /WASM engine unavailable: the WASM core failed to load \(CompileError: bad magic\); using the TypeScript core/,
    );
    // Below the 200k triangles the old code used as auto's threshold when the module could not say: no longer silent.
    for (const n of [10, 3674, 199_999, 200_000]) {
      const auto = await broken.pick('auto', n);
      expect(auto.engine.name).toBe('ts');
      expect(auto.notice).toMatch(/WASM engine unavailable: the WASM core failed to load \(CompileError: bad magic\)/);
    }
    const missing = new EngineSelector(null);
    expect((await missing.pick('wasm', 10)).notice).toMatch(/not part of this build/);
    expect((await missing.pick('auto', 10)).notice).toBeNull();
  });
});
