/**
 * The typed message protocol between the page and the BVH worker: one discriminated union each way,
 * shared by both sides. Every request carries a generation id; replies echo it, and the page drops
 * replies of any generation older than the newest it asked for.
 */
import type { BuildOptions, Strategy } from '../core/types';

/** Build settings that can cross the worker boundary (no callbacks). */
export type WireBuildOptions = Omit<BuildOptions, 'onProgress' | 'recorder'> & { strategy: Strategy };

export type ToWorker =
  { type: 'load-scene'; gen: number; sceneId: string; build: WireBuildOptions } | { type: 'cancel'; gen: number };

/** What the view needs to draw a tree's boxes, without knowing the node format. */
export interface BoxSet {
  /** 6 floats per box (min xyz, max xyz), ordered by depth (all depth-0 boxes, then depth 1, ...). */
  bounds: Float32Array;
  /** Node index of each box, same order. */
  nodeIds: Uint32Array;
  /** depthStart[d] = index of the first box at depth d; depthStart[maxDepth + 1] = box count. */
  depthStart: Uint32Array;
  /** 1 where the box is a leaf. */
  isLeaf: Uint8Array;
}

export interface TreeStats {
  triangles: number;
  nodes: number;
  leaves: number;
  maxDepth: number;
  meanLeafDepth: number;
  sahCost: number;
  /** Every byte the tree uses (nodes, primitive indices, derived per-tree arrays). */
  bytes: number;
  /** Bytes of the node array alone (the 32 B/node format). */
  nodeBytes: number;
  buildMs: number;
  strategy: Strategy;
  engine: 'ts' | 'wasm';
}

export type FromWorker =
  | { type: 'progress'; gen: number; phase: 'load' | 'build'; fraction: number }
  | {
      type: 'scene-ready';
      gen: number;
      sceneId: string;
      positions: Float32Array;
      indices: Uint32Array;
      boxes: BoxSet;
      stats: TreeStats;
    }
  | { type: 'error'; gen: number; message: string };

/** The buffers of a message that should be transferred rather than copied. */
export function transferablesOf(msg: FromWorker): Transferable[] {
  if (msg.type !== 'scene-ready') return [];
  const b = msg.boxes;
  return [
    msg.positions.buffer,
    msg.indices.buffer,
    b.bounds.buffer,
    b.nodeIds.buffer,
    b.depthStart.buffer,
    b.isLeaf.buffer,
  ];
}
