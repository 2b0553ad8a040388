/**
 * Messages between the page and the effect worker (host.ts). One simulation runs at a time; `start` replaces it.
 * Frames carry the simulation's data with its buffers transferred.
 */
import type { EffectFrameData, EffectParams, EffectScene } from '../types';

export type ToEffectWorker =
  | { type: 'start'; run: number; simulation: string; scene: EffectScene }
  | { type: 'params'; run: number; params: EffectParams }
  | { type: 'step'; run: number; frame: number }
  /** Query effects: frame `frame` with its query's recorded step events (EffectSimulation.record). */
  | { type: 'record'; run: number; frame: number }
  | { type: 'stop'; run: number };

export type FromEffectWorker =
  | { type: 'started'; run: number }
  | { type: 'frame'; run: number; frame: number; data: EffectFrameData; ms: number }
  | { type: 'recorded'; run: number; frame: number; data: EffectFrameData; ms: number }
  | { type: 'error'; run: number; frame: number; message: string };
