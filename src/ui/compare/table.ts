/**
 * The comparison's tables: the measured rows (one line per configuration, as they stream in, with the buttons that
 * open a tree) and the tables behind the two charts, which keyboard and screen-reader users read instead.
 */
import type { MeasureRow } from '../../core/measure/types';
import { el } from '../dom';
import type { CostLine, Crossover, EnvelopePiece } from './analysis';
import { AXIS_LABELS, fmtRays, type BuildAxis, type ParetoPoint, type TraceAxis } from './points';

export interface RowActions {
  open(row: MeasureRow, mode: 'ray' | 'heatmap'): void;
  showLeak(row: MeasureRow): void;
  hover(id: string | null): void;
}

const num = (x: number | null, digits = 1): string =>
  x === null || !Number.isFinite(x)
    ? '–'
    : x.toLocaleString('en-US', { maximumFractionDigits: digits, minimumFractionDigits: digits });

const COLUMNS: [string, string][] = [
  ['Configuration', ''],
  ['Knobs', ''],
  ['Build ms cold', 'First build in a fresh engine'],
  ['Build ms warm', 'Median of the warm builds (min – max, how many)'],
  ['SAH cost', ''],
  ['Nodes', ''],
  ['Bytes', 'Nodes + triangle indices'],
  ['Largest leaf (mean)', 'Triangles in the largest leaf, and the mean per leaf'],
  ['Box tests / ray', 'Incoherent rays'],
  ['Triangle tests / ray', 'Incoherent rays'],
  ['Mrays/s camera', 'Camera rays from the current view (median)'],
  ['Mrays/s incoherent', 'Random rays (median)'],
  ['Leaks / M', 'Rays aimed exactly at shared edges and vertices that missed or passed through'],
  ['False hits / M', 'Rays aimed just across an edge that hit the triangle anyway'],
  ['Answers', 'Engine knob: identical to the other engine'],
  ['Open', ''],
];

export function rowsTable(actions: RowActions): { root: HTMLTableElement; body: HTMLTableSectionElement } {
  const table = el('table', { class: 'compare-table', 'data-testid': 'compare-table' });
  table.append(
    el(
      'caption',
      {},
      'Every configuration measured on this mesh (times: median of repeats, range and count in brackets)',
    ),
  );
  const head = el('tr');
  for (const [name, title] of COLUMNS) {
    const th = el('th', { scope: 'col' }, name);
    if (title) th.title = title;
    head.append(th);
  }
  table.append(el('thead'));
  table.tHead!.append(head);
  const body = el('tbody');
  table.append(body);
  body.addEventListener('pointerleave', () => actions.hover(null));
  return { root: table, body };
}

export function rowLine(r: MeasureRow, actions: RowActions): HTMLTableRowElement {
  const tr = el('tr', { 'data-testid': 'compare-row', 'data-id': r.id });
  const cells: string[] = [
    r.label + (r.note ? ` (${r.note})` : ''),
    r.knobs.join(', '),
    num(r.buildMsCold, 2),
    `${num(r.buildMsWarm, 2)} (${num(r.buildMs.min, 2)} – ${num(r.buildMs.max, 2)}, n = ${r.buildMs.repeats})`,
    num(r.sahCost, 2),
    r.nodes.toLocaleString('en-US'),
    r.bytes.toLocaleString('en-US'),
    r.largestLeaf === null ? '–' : `${r.largestLeaf} (${num(r.meanLeafSize, 2)})`,
    num(r.boxTestsPerRay),
    num(r.triangleTestsPerRay),
    num(r.mraysCamera, 2),
    num(r.mraysIncoherent, 2),
    num(r.leaksPerMillion, 0),
    num(r.falseHitsPerMillion, 0),
    r.answersMatch === null ? '' : r.answersMatch ? 'identical' : `${r.mismatches.toLocaleString('en-US')} differ`,
  ];
  const th = el('th', { scope: 'row' }, cells[0]);
  tr.append(th);
  // data-label: the column's name, shown beside each value where the rows are laid out as cards (compare.css).
  cells.slice(1).forEach((c, i) => tr.append(el('td', { 'data-label': COLUMNS[i + 1][0] }, c)));
  const open = el('td', { class: 'compare-open', 'data-label': COLUMNS[COLUMNS.length - 1][0] });
  const deformed = r.kind !== 'build';
  for (const mode of ['ray', 'heatmap'] as const) {
    const b = el(
      'button',
      { type: 'button', 'data-testid': `compare-open-${mode}` },
      mode === 'ray' ? 'Ray' : 'Heatmap',
    );
    b.setAttribute('aria-label', `Open ${r.label} in ${mode} mode`);
    if (deformed) {
      b.disabled = true;
      b.title = 'Measured on the deformed mesh, which is not on screen';
    }
    b.addEventListener('click', () => actions.open(r, mode));
    open.append(b);
  }
  if (r.leakExample) {
    const b = el('button', { type: 'button', 'data-testid': 'compare-show-leak' }, 'Show me a leak');
    b.setAttribute('aria-label', `Cast a ray that leaked with ${r.label}`);
    b.addEventListener('click', () => actions.showLeak(r));
    open.append(b);
  }
  tr.append(open);
  tr.addEventListener('pointerenter', () => actions.hover(r.id));
  return tr;
}

/** A table with its caption, or (no rows yet) the caption's sentence and "No measurements yet.": never a table of
 * headers without data cells. */
function simpleTable(caption: string, headers: string[], rows: string[][], testid: string): HTMLElement {
  if (rows.length === 0) return el('p', { 'data-testid': testid }, `${caption}: no measurements yet.`);
  const t = el('table', { class: 'compare-data', 'data-testid': testid });
  t.append(el('caption', {}, caption));
  const head = el('tr');
  for (const h of headers) head.append(el('th', { scope: 'col' }, h));
  t.append(el('thead'));
  t.tHead!.append(head);
  const body = el('tbody');
  for (const r of rows) {
    const tr = el('tr');
    r.forEach((c, i) => tr.append(el(i === 0 ? 'th' : 'td', i === 0 ? { scope: 'row' } : {}, c)));
    body.append(tr);
  }
  t.append(body);
  return t;
}

export function paretoTable(points: ParetoPoint[], xKey: BuildAxis, yKey: TraceAxis): HTMLElement {
  return simpleTable(
    'The Pareto chart as a table (smaller is better on both axes)',
    ['Configuration', AXIS_LABELS[xKey], AXIS_LABELS[yKey], 'On the frontier'],
    points.map((p) => [p.label, p.x.toPrecision(3), p.y.toPrecision(3), p.frontier ? 'yes' : 'no']),
    'compare-pareto-table',
  );
}

export function totalTimeTable(lines: CostLine[], pieces: EnvelopePiece[], crossovers: Crossover[]): HTMLElement {
  const rows = lines.map((l) => {
    const wins = pieces.filter((p) => p.line.id === l.id).map((p) => `${fmtRays(p.from)} – ${fmtRays(p.to)}`);
    return [l.label, l.buildMs.toPrecision(3), (l.msPerRay * 1000).toPrecision(3), wins.join(', ') || 'never'];
  });
  const t = simpleTable(
    'Total time for N rays as a table: each configuration is build ms + N × µs per ray',
    ['Configuration', 'Build ms', 'µs per ray', 'Fastest for N in'],
    rows,
    'compare-total-table',
  );
  if (crossovers.length > 0 && t instanceof HTMLTableElement) {
    const p = el('p', { class: 'compare-crossovers' });
    p.textContent =
      'Crossovers: ' +
      crossovers.map((c) => `${c.after.label} overtakes ${c.before.label} at ${fmtRays(c.rays)} rays`).join('; ') +
      '.';
    t.caption!.append(el('br'), p);
  }
  return t;
}
