/**
 * Messages between the page's SceneView and the renderer side (render-core.ts), which runs in the render worker
 * (render-worker.ts, drawing to the page canvas's OffscreenCanvas) or, as the fallback, on the page itself
 * (render-host.ts). The same messages flow on both hosts: plain data that structured clone can carry.
 */
import type { BoxFilter, DrawnBoxSet, InstanceRange } from './box-selection';
import type { MirrorOp } from './object-mirror';

export type Sphere4 = [number, number, number, number];

/**
 * One change of what the renderer draws. Applied in order, before the frame they arrive with is drawn. A command
 * with `stream` had its big arrays sent ahead as chunks (ToRenderer 'chunk', same stream id): the renderer puts the
 * assembled arrays back at their paths ('positions', 'boxes.bounds') before applying it.
 */
export type RenderCommand = (
  | { type: 'size'; width: number; height: number; ratio: number }
  | { type: 'camera'; matrix: number[]; projection: number[] }
  | {
      type: 'data';
      positions: Float32Array;
      indices: Uint32Array;
      /** Computed in the BVH worker when present; else the renderer derives them (off the page in the worker). */
      normals: Float32Array | null;
      sphere: Sphere4;
      boxes: DrawnBoxSet;
    }
  | { type: 'positions'; positions: Float32Array }
  | { type: 'boxes'; boxes: DrawnBoxSet }
  | { type: 'box-bounds'; bounds: Float32Array }
  | { type: 'box-filter'; filter: BoxFilter }
  | { type: 'boxes-visible'; visible: boolean }
  | { type: 'boxes-dimmed'; dimmed: boolean }
  | { type: 'mesh-visible'; visible: boolean }
  | { type: 'mesh-opacity'; opacity: number }
  | { type: 'heatmap'; image: { width: number; height: number; rgba: Uint8ClampedArray } | null }
  | { type: 'clear' }
  | { type: 'mirror'; ops: MirrorOp[] }
) & { stream?: number };

export type StreamedArray = Float32Array | Uint32Array | Uint8Array;

export type ToRenderer =
  | { kind: 'init'; canvas: OffscreenCanvas }
  /** `seq` increases per frame message; `probe`: report when the frame is on screen ('presented'). */
  | { kind: 'frame'; seq: number; commands: RenderCommand[]; probe: boolean }
  | { kind: 'read-pixels'; id: number }
  /**
   * A slice of a big array, copied for the message and transferred (so the page never structured-clones a whole
   * mesh in one task): elements [offset, offset + data.length) of the array at `path` of stream `stream`, which has
   * `length` elements in all.
   */
  | { kind: 'chunk'; stream: number; path: string; length: number; offset: number; data: StreamedArray }
  /** While suspended (an embed scrolled away, a hidden tab) frames are applied but not drawn until resumed. */
  | { kind: 'suspend'; suspended: boolean };

/** What the renderer says after each frame it drew. */
export interface FrameReport {
  kind: 'framed';
  /** The last frame message applied before this frame was drawn. */
  seq: number;
  /** Frames drawn so far. */
  count: number;
  /** ms in the draw (uploads of new data, draw calls). */
  renderMs: number;
  /** The box instance ranges this frame drew (after the chunks it uploaded). */
  ranges: InstanceRange[];
  /** GPU uploads still spread over frames to come. */
  uploading: boolean;
  /** The renderer has asked itself for another frame (uploads continue). */
  pending: boolean;
}

export type FromRenderer =
  | { kind: 'ready'; gpu: string }
  | FrameReport
  /** The frame of message `seq` reached the screen: `present` ms after its draw ended (next animation frame). */
  | { kind: 'presented'; seq: number; renderMs: number; present: number }
  | { kind: 'pixels'; id: number; width: number; height: number; data: Uint8Array }
  /** The renderer is holding frames back (suspended): `count` frames were drawn before, none until resumed. */
  | { kind: 'held'; count: number }
  | { kind: 'failed'; message: string };
