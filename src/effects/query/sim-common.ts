/**
 * What the three query simulations (collision, culling, nearest point) share in the effect worker: the scene's tree
 * built with the scene's build settings (the page's tree, node for node: the builders are deterministic and the TS
 * and WASM cores build the same trees), the scene's frame (centre and radius), and recording a query's step events
 * into transferable event batches (src/worker/event-codec.ts).
 */
import { buildBVH } from '../../core/build/index';
import type { BVH, Mesh, Strategy } from '../../core/types';
import { EventWriter, toWire, wireTransferables, type WireBatch } from '../../worker/event-codec';
import { frameOf } from '../motion/deform';
import type { EffectFrameData, EffectParams, EffectScene, EffectSimulationFactory } from '../types';

export type Vec3 = [number, number, number];

export interface QueryScene {
  mesh: Mesh;
  bvh: BVH;
  center: Vec3;
  /** Half the largest extent of the mesh's box. */
  radius: number;
  triangles: number;
}

const STRATEGIES: readonly Strategy[] = ['sah-binned', 'sah-sweep', 'median', 'lbvh'];

/** The scene's mesh and its tree, built as the page built it (params strategy, bins, leafSize). */
export function prepareQueryScene(scene: EffectScene): QueryScene {
  const p = scene.params;
  const strategy = STRATEGIES.includes(p.strategy as Strategy) ? (p.strategy as Strategy) : 'sah-binned';
  const mesh: Mesh = { positions: scene.positions, indices: scene.indices };
  const bvh = buildBVH(mesh, {
    strategy,
    bins: typeof p.bins === 'number' ? p.bins : 16,
    maxLeafSize: typeof p.leafSize === 'number' ? p.leafSize : 4,
  });
  const { center, radius } = frameOf(scene.positions);
  return { mesh, bvh, center, radius, triangles: scene.indices.length / 3 };
}

/** The point the learner placed (params px, py, pz when `probe` is true), or null: the path's. */
export function placedPoint(p: EffectParams): Vec3 | null {
  if (p.probe !== true) return null;
  const v: Vec3 = [Number(p.px), Number(p.py), Number(p.pz)];
  if (!v.every(Number.isFinite)) throw new Error(`the placed point (${v.join(', ')}) is not finite`);
  return v;
}

/** Runs `query` with a writer and returns its events as wire batches, with the buffers to transfer. */
export function recordEvents(query: (w: EventWriter) => void): { events: WireBatch[]; transfer: ArrayBuffer[] } {
  const events: WireBatch[] = [];
  const transfer: ArrayBuffer[] = [];
  const w = new EventWriter((b) => {
    const wire = toWire(b);
    events.push(wire);
    for (const t of wireTransferables(wire)) transfer.push(t as ArrayBuffer);
  });
  query(w);
  w.flush();
  return { events, transfer };
}

/** One frame of a query simulation: its data and the buffers to transfer. */
export type QueryFrame = { data: EffectFrameData; transfer: ArrayBufferLike[] };

/**
 * A query simulation from its frame function: prepares the scene's tree at the start, merges params as they come,
 * and answers step (the fast query) and record (the same plus its step events) with `frameOf(scene, params, frame,
 * record)`.
 */
export function querySimulation(
  name: string,
  frameOf: (scene: QueryScene, params: EffectParams, frame: number, record: boolean) => QueryFrame,
): EffectSimulationFactory {
  return () => {
    let q: QueryScene | null = null;
    let params: EffectParams = {};
    const run = (frame: number, record: boolean): QueryFrame => {
      if (!q) throw new Error(`the ${name} simulation has not started`);
      return frameOf(q, params, frame, record);
    };
    return {
      start(scene: EffectScene) {
        params = { ...scene.params };
        q = prepareQueryScene(scene);
      },
      setParams(p: EffectParams) {
        params = { ...params, ...p };
      },
      step: (frame) => run(frame, false),
      record: (frame) => run(frame, true),
    };
  };
}
