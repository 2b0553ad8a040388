/**
 * The load of a scene, stage by stage, as the stats panel shows it ("Loaded in 2.9 s: fetch 0.3, parse 0.6, ...").
 * The worker measures fetch, decompress, parse, build and prepare; the page adds transfer (the scene-ready message
 * from its posting to its handling), upload (creating the GPU buffers and the first draw call) and first frame (from
 * there to the next animation frame, when the picture is on screen). Whatever the stages do not cover (waiting in
 * queues, messages, the page's own bookkeeping) is shown as "other", so the parts add up to the total measured on
 * the page from the request to the first frame. Pure formatting and arithmetic: no DOM.
 */
import type { LoadStages } from '../worker/protocol';

export const STAGE_LABELS: readonly [keyof LoadStages, string][] = [
  ['fetch', 'fetch'],
  ['decompress', 'decompress'],
  ['parse', 'parse'],
  ['build', 'build'],
  ['prepare', 'prepare'],
  ['transfer', 'transfer'],
  ['upload', 'upload'],
  ['firstFrame', 'first frame'],
];

export interface LoadReport {
  totalMs: number;
  /** Every stage, then 'other' (total minus the stages, never below 0). */
  parts: { name: string; ms: number }[];
}

export function loadReport(stages: LoadStages, totalMs: number): LoadReport {
  const parts = STAGE_LABELS.map(([k, name]) => ({ name, ms: Math.max(0, stages[k]) }));
  const covered = parts.reduce((s, p) => s + p.ms, 0);
  // Clocks of two threads: a stage sum can exceed the page's total by a rounding hair; the total is then the sum.
  const total = Math.max(totalMs, covered);
  parts.push({ name: 'other', ms: total - covered });
  return { totalMs: total, parts };
}

/** Seconds with two decimals; stages under 5 ms are left out of the text (they are still in the data). */
export function formatLoadReport(r: LoadReport): string {
  const s = (ms: number) => (ms / 1000).toFixed(2);
  const shown = r.parts.filter((p) => p.ms >= 5).map((p) => `${p.name} ${s(p.ms)}`);
  return `Loaded in ${s(r.totalMs)} s${shown.length ? `: ${shown.join(', ')}` : ''}`;
}
