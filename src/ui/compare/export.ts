/** Downloads of the comparison: the JSON (every row with the fields, plus the run's summary) and the CSV. */
import { EXPORT_FIELDS, toCsv } from '../../core/measure/export';
import type { MeasureRow } from '../../core/measure/types';
import type { CompareSummary } from '../../worker/protocol';

export interface CompareExport {
  mesh: string;
  summary: CompareSummary | null;
  fields: readonly string[];
  rows: MeasureRow[];
}

export function exportJson(mesh: string, summary: CompareSummary | null, rows: MeasureRow[]): string {
  const out: CompareExport = { mesh, summary, fields: EXPORT_FIELDS, rows };
  return JSON.stringify(out, null, 1);
}

export function exportCsv(rows: MeasureRow[]): string {
  return toCsv(rows);
}

/** Saves `text` as a file through a temporary object URL. */
export function download(fileName: string, text: string, type: string): void {
  const url = URL.createObjectURL(new Blob([text], { type }));
  const a = document.createElement('a');
  a.href = url;
  a.download = fileName;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

/** A file name from the scene name: letters, digits and dashes. */
export function baseName(mesh: string): string {
  return `bvhlab-compare-${
    mesh
      .replace(/^file:/, '')
      .replace(/[^A-Za-z0-9]+/g, '-')
      .replace(/^-|-$/g, '') || 'mesh'
  }`;
}
