/**
 * The typed message protocol between the page and the BVH worker: one discriminated union each way, shared by both
 * sides. Every request carries a generation id (increasing); replies echo it. Requests belong to a lane:
 *   scene lane:  load-scene, load-file         (a newer one cancels every older request of both lanes)
 *   record lane: record-build, record-ray      (a newer one cancels older record requests)
 *   heatmap lane: heatmap                      (a newer one cancels the older heatmap only)
 *   compare lane: compare                      (a newer one cancels the older comparison; compare-cancel stops it and
 *                                               the worker acknowledges with compare-cancelled)
 * The worker skips or abandons cancelled work at its phase boundaries; the page drops every reply, progress report
 * and event batch of a cancelled generation, so they are never applied.
 * Buffers (mesh, boxes, event batches, file bytes) are transferred, never copied: see transferablesOf.
 */
import type { BuildOptions, Strategy, TriangleTest } from '../core/types';
import { wireTransferables, type WireBatch } from './event-codec';
import type { HeatmapRequest, HeatmapResult } from '../core/heatmap';
import type { Knob, MeasureProgress, MeasureRow, Preset } from '../core/measure/types';

export type { HeatmapRequest, HeatmapResult };

/** Build settings that can cross the worker boundary (no callbacks). */
export type WireBuildOptions = Omit<BuildOptions, 'onProgress' | 'recorder'> & { strategy: Strategy };

/** Which core builds the scene's tree: 'auto' = WASM at or above WASM_TRIANGLE_THRESHOLD triangles, else TS. */
export type EngineChoice = 'auto' | 'ts' | 'wasm';
export type EngineName = 'ts' | 'wasm';

export interface WireRay {
  ox: number;
  oy: number;
  oz: number;
  dx: number;
  dy: number;
  dz: number;
  tMin: number;
  tMax: number;
}

export type ToWorker =
  | { type: 'load-scene'; gen: number; sceneId: string; build: WireBuildOptions; engine?: EngineChoice }
  /** Start fetching a gallery scene's mesh (and loading the engine) now, for a load-scene that follows; no reply. */
  | { type: 'prefetch-scene'; sceneId: string; engine?: EngineChoice }
  /** A user's file is on its way: load and warm the engine now (while the page reads the file); no reply. */
  | { type: 'preload-engine'; engine?: EngineChoice }
  | {
      type: 'load-file';
      gen: number;
      fileName: string;
      /** The file's bytes, transferred. */
      bytes: ArrayBuffer;
      build: WireBuildOptions;
      engine?: EngineChoice;
    }
  | {
      type: 'record-build';
      gen: number;
      build: WireBuildOptions;
      /** 'live' (default): batches stream while the build runs. 'after': batches are sent back to back once the
       *  build is done (measures the stream itself). */
      deliver?: 'live' | 'after';
      /** Largest batch in events (default 65536). */
      maxBatch?: number;
      /** Replace the worker's current tree by the recorded one (then record-done carries its boxes and stats). */
      commit?: boolean;
    }
  | ({ type: 'record-ray'; gen: number; ray: WireRay } & RecordRayOptions)
  /** Per-pixel traversal cost of camera rays on the current tree (src/core/heatmap.ts). */
  | { type: 'heatmap'; gen: number; req: HeatmapRequest }
  /** Measure every quality knob on the current scene's mesh (src/core/measure); rows stream as they are measured. */
  | { type: 'compare'; gen: number; req: CompareRequest }
  /** Stops the comparison of generation `gen` at its next checkpoint; the worker answers compare-cancelled. */
  | { type: 'compare-cancel'; gen: number }
  | { type: 'cancel'; gen: number }
  /** Test aid: makes the worker fail the way a bug would ('throw': an uncaught exception; 'hang' never answers). */
  | { type: 'debug-crash'; gen: number; how: 'throw' | 'hang' }
  /** Test aid: a copy of the scene tree's words (node array and leaf-order index), to compare trees exactly. */
  | { type: 'debug-tree'; gen: number };

/** How a ray is recorded: the triangle test, any-hit, and the traversal's teaching variants (recorded run only). */
export interface RecordRayOptions {
  triangle?: TriangleTest;
  anyHit?: boolean;
  /** Descend into the child entered later first (src/core/record/traverse.ts). */
  farFirst?: boolean;
  /** Test boxes against the ray's own tMax, never against the closest hit so far. */
  noClosestHitPruning?: boolean;
  /** The slab test without padding (the article's as printed): rays at a box's edge can be lost. */
  unpaddedBoxes?: boolean;
}

export interface CompareRequest {
  preset: Preset;
  /** The page's current view: camera rays (width * height of them). */
  camera: HeatmapRequest;
  engine: EngineChoice;
  knobs?: Knob[];
  /** Refit vs rebuild deformation, fraction of the diagonal (the preset's by default). */
  deformAmplitude?: number;
}

/** What a finished comparison reports besides its rows (streamed before it). */
export interface CompareSummary {
  triangles: number;
  engine: EngineName;
  otherEngine: EngineName | null;
  preset: Preset;
  elapsedMs: number;
  rayCounts: { camera: number; incoherent: number; leak: number; miss: number };
  /** Warm builds and trace passes per configuration: at least min*, at most the other, within budgetMs. */
  repeats: number;
  traceRepeats: number;
  minRepeats: number;
  minTraceRepeats: number;
  /** The run's time budget in ms (null: none, every configuration made the maximum). */
  budgetMs: number | null;
  deformAmplitude: number;
}

export type RequestType = Exclude<ToWorker['type'], 'cancel' | 'compare-cancel' | 'prefetch-scene' | 'preload-engine'>;
export type Lane = 'scene' | 'record' | 'heatmap' | 'compare';

export function laneOf(type: RequestType): Lane {
  if (type === 'load-scene' || type === 'load-file') return 'scene';
  if (type === 'compare') return 'compare';
  return type === 'heatmap' ? 'heatmap' : 'record';
}

/** True when a new request of lane `incoming` cancels a pending request of lane `pending`. */
export function supersedes(incoming: Lane, pending: Lane): boolean {
  return incoming === 'scene' || incoming === pending;
}

/**
 * What the view needs to draw a tree's boxes, without knowing the node format, in draw order (src/worker/boxes.ts):
 * by depth, and within a depth the inner nodes before the leaves. A box index is a position in this order.
 */
export interface BoxSet {
  /** 6 floats per box (min xyz, max xyz): the per-instance data of the box lines, uploaded as is. */
  bounds: Float32Array;
  /** Node index of each box, same order. */
  nodeIds: Uint32Array;
  /** depthStart[d] = index of the first box at depth d; depthStart[maxDepth + 1] = box count. */
  depthStart: Uint32Array;
  /** leafStart[d] = index of the first leaf box at depth d (= depthStart[d + 1] when depth d has no leaf). */
  leafStart: Uint32Array;
  /** 1 where the box is a leaf. */
  isLeaf: Uint8Array;
  /** The tree's shape per node id, worked out in the worker so the page does not (src/view/tree-topology.ts). */
  topology?: BoxTopology;
}

/** Per node id: depth, parent (-1 for the root), children (-1 for leaves), leaves below, index in the BoxSet. */
export interface BoxTopology {
  depth: Int32Array;
  parent: Int32Array;
  left: Int32Array;
  right: Int32Array;
  leafCount: Int32Array;
  boxOf: Int32Array;
}

/**
 * The stages of a scene load, in milliseconds, measured where they happen: fetch, decompress, parse and build in the
 * worker (before the scene-ready message), transfer from its posting to its arrival on the page, upload and first
 * frame on the page. A stage that did not happen is 0 (a generated scene is not fetched).
 */
export interface LoadStages {
  fetch: number;
  decompress: number;
  parse: number;
  build: number;
  /** Box list, normals and bounds prepared for the page (worker). */
  prepare: number;
  transfer: number;
  upload: number;
  firstFrame: number;
}

/** Derived mesh attributes the worker computes so the page does not: the page only uploads them. */
export interface MeshAttributes {
  /** Area-weighted vertex normals, 3 floats per vertex (three.js computeVertexNormals' definition). */
  normals: Float32Array;
  /** Bounding sphere: centre of the bounding box and the largest distance from it to a vertex. */
  sphere: { center: [number, number, number]; radius: number };
  /** The centroid of the triangle nearest the sphere's centre: where the default ray aims (it hits the mesh). */
  aim: [number, number, number];
}

/** The bytes a tree occupies in the worker, by part, each the byteLength of the buffer that holds it. */
export interface TreeBytes {
  /** The node array (32 B per node by the format, src/core/format.ts). */
  nodes: number;
  /** The leaf-order index: primIndices[k] = input triangle of the k-th primitive. */
  index: number;
  /** The leaf-order triangle copy the queries read (9 f32 per triangle). */
  leafTriangles: number;
  /** The traversal entries the ray engine laid out for the tree (0 until its first query). */
  traversal: number;
}

export interface TreeStats {
  /**
   * What the tree's leaves hold and `triangles` counts: triangles (a BLAS, one flat BVH; the default when absent) or
   * instances (a TLAS over a two-level scene's instances).
   */
  primitives?: 'triangles' | 'instances';
  triangles: number;
  nodes: number;
  leaves: number;
  maxDepth: number;
  meanLeafDepth: number;
  sahCost: number;
  /** The sum of bytesByPart. */
  bytes: number;
  bytesByPart: TreeBytes;
  /** The builder's leaf size limit (nodes = 2n - 1 for n triangles exactly when it is 1). */
  maxLeafSize: number;
  buildMs: number;
  strategy: Strategy;
  /** The core that built the tree. */
  engine: EngineName;
  /** The core that answers the tree's rays (heatmap, the fast answer of a recorded ray): the scene's engine. */
  rays: EngineName;
  /** Why the engine is not the one asked for or auto's pick (the WASM core failed to load), or null. */
  engineNotice: string | null;
}

export type ProgressPhase = 'load' | 'build' | 'record';

export interface RayResult {
  hit: boolean;
  prim: number;
  t: number;
  u: number;
  v: number;
  boxTests: number;
  triangleTests: number;
  nodesVisited: number;
}

export type FromWorker =
  | { type: 'progress'; gen: number; phase: ProgressPhase; fraction: number }
  | {
      type: 'scene-ready';
      gen: number;
      sceneId: string;
      positions: Float32Array;
      indices: Uint32Array;
      attributes: MeshAttributes;
      boxes: BoxSet;
      stats: TreeStats;
      /** Worker-side stages of this load (transfer, upload and first frame are filled in by the page). */
      stages: LoadStages;
      /** performance.timeOrigin + performance.now() in the worker when the message was posted. */
      sentAt: number;
    }
  | {
      type: 'events';
      gen: number;
      stream: 'build' | 'ray';
      batch: WireBatch;
      /** performance.timeOrigin + performance.now() in the worker when the batch was posted. */
      sentAt: number;
    }
  | {
      type: 'build-recorded';
      gen: number;
      eventCount: number;
      batches: number;
      stats: TreeStats;
      /** Present when the request asked to commit the tree. */
      boxes: BoxSet | null;
    }
  | {
      type: 'ray-recorded';
      gen: number;
      eventCount: number;
      /** What the recorded traversal found. */
      recorded: RayResult;
      /** What the fast path (closestHit / anyHit with counters) found for the same ray on the same tree. */
      fast: RayResult;
      /** The core that gave the fast answer. */
      fastEngine: EngineName;
    }
  /**
   * The tree's stats again once its ray engine has laid out its traversal entries (sent after scene-ready, whose
   * stats count them as 0 because the layout runs while the page draws the new scene).
   */
  | { type: 'tree-stats'; gen: number; stats: TreeStats }
  | { type: 'heatmap-ready'; gen: number; result: HeatmapResult }
  /** Reply to debug-tree: copies, so the worker's tree stays as it is. */
  | { type: 'debug-tree'; gen: number; nodes: Uint32Array; primIndices: Uint32Array }
  | { type: 'compare-progress'; gen: number; progress: MeasureProgress }
  | { type: 'compare-row'; gen: number; row: MeasureRow }
  | { type: 'compare-done'; gen: number; summary: CompareSummary }
  /** The worker stopped the comparison (a compare-cancel, or a newer request superseded it). */
  | { type: 'compare-cancelled'; gen: number }
  /** Something the user should know that is not an error (e.g. WASM unavailable, TS used instead). */
  | { type: 'notice'; gen: number; message: string }
  | { type: 'error'; gen: number; message: string };

function boxTransferables(b: BoxSet): Transferable[] {
  const t = [b.bounds.buffer, b.nodeIds.buffer, b.depthStart.buffer, b.leafStart.buffer, b.isLeaf.buffer];
  if (b.topology) for (const a of Object.values(b.topology) as Int32Array[]) t.push(a.buffer);
  return t as Transferable[];
}

/** The buffers of a message that are transferred rather than copied. */
export function transferablesOf(msg: FromWorker): Transferable[] {
  switch (msg.type) {
    case 'scene-ready': {
      const t = [
        msg.positions.buffer as Transferable,
        msg.attributes.normals.buffer as Transferable,
        ...boxTransferables(msg.boxes),
      ];
      if (msg.indices.buffer !== msg.positions.buffer) t.push(msg.indices.buffer as Transferable);
      return t;
    }
    case 'events':
      return wireTransferables(msg.batch);
    case 'build-recorded':
      return msg.boxes ? boxTransferables(msg.boxes) : [];
    case 'heatmap-ready':
      return [msg.result.boxTests.buffer, msg.result.triangleTests.buffer, msg.result.hit.buffer] as Transferable[];
    default:
      return [];
  }
}

/** The buffers of a request that are transferred. */
export function requestTransferables(msg: ToWorker): Transferable[] {
  return msg.type === 'load-file' ? [msg.bytes] : [];
}
