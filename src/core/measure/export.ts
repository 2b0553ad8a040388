/**
 * The comparison's exports: the fields every JSON row carries first (those the issue names) and the CSV of the
 * rows (one line per configuration, RFC 4180 quoting, timings as their medians with min/max columns).
 */
import type { MeasureRow } from './types';

export const EXPORT_FIELDS = [
  'strategy',
  'bins',
  'leafSize',
  'triangle',
  'engine',
  'buildMsCold',
  'buildMsWarm',
  'sahCost',
  'nodes',
  'bytes',
  'boxTestsPerRay',
  'triangleTestsPerRay',
  'mraysCamera',
  'mraysIncoherent',
  'leaksPerMillion',
] as const;

const EXTRA_FIELDS = [
  'id',
  'label',
  'kind',
  'knobs',
  'builder',
  'buildMsMin',
  'buildMsMax',
  'buildRepeats',
  'leaves',
  'maxDepth',
  'boxTestsPerRayCamera',
  'triangleTestsPerRayCamera',
  'usPerRay',
  'traceMsIncoherentMin',
  'traceMsIncoherentMax',
  'falseHitsPerMillion',
  'leakRays',
  'missRays',
  'answersMatch',
  'deformAmplitude',
  'note',
] as const;

function cell(v: unknown): string {
  if (v === null || v === undefined) return '';
  const s = Array.isArray(v) ? v.join(' ') : String(v);
  return /[",\n]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
}

/** CSV of the rows: a header line, then one line per configuration. */
export function toCsv(rows: MeasureRow[]): string {
  const header = [...EXPORT_FIELDS, ...EXTRA_FIELDS];
  const lines = [header.join(',')];
  for (const r of rows) {
    const flat: Record<string, unknown> = {
      ...r,
      buildMsMin: r.buildMs.min,
      buildMsMax: r.buildMs.max,
      buildRepeats: r.buildMs.repeats,
      traceMsIncoherentMin: r.traceMsIncoherent.min,
      traceMsIncoherentMax: r.traceMsIncoherent.max,
    };
    lines.push(header.map((k) => cell(flat[k])).join(','));
  }
  return lines.join('\n') + '\n';
}
