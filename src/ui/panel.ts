/**
 * The side panel: scene title, status line and error banner, a slot for the current mode's controls, the box
 * filters (depth range, leaves only, only the boxes the ray touched) and the tree's stats.
 * It renders what the app state says and reports user input through callbacks; it owns no state.
 */
import type { EngineChoice, TreeStats } from '../worker/protocol';
import { formatLoadReport, type LoadReport } from './load-stages';

import { el } from './dom';
import { STAT_LABELS, statLabels, statTexts } from './stat-rows';

export interface PanelCallbacks {
  onDepthRange(min: number, max: number): void;
  /** The "leaves only" / "only boxes the ray touched" switches changed. */
  onBoxSwitches?(leavesOnly: boolean, touchedOnly: boolean): void;
  /** The user picked which core builds the tree (auto: by mesh size). */
  onEngine?(engine: EngineChoice): void;
}

/** The engine choices the panel offers, with their labels. */
const ENGINE_OPTIONS: [EngineChoice, string][] = [
  ['auto', 'Auto (by mesh size)'],
  ['ts', 'TypeScript core'],
  ['wasm', 'WebAssembly core'],
];

export class Panel {
  readonly root: HTMLElement;
  private readonly title: HTMLElement;
  private readonly purpose: HTMLElement;
  private readonly statCells = new Map<string, HTMLElement>();
  private readonly statTerms = new Map<string, HTMLElement>();
  private readonly depthMin: HTMLInputElement;
  private readonly depthMax: HTMLInputElement;
  private readonly depthMinOut: HTMLOutputElement;
  private readonly depthMaxOut: HTMLOutputElement;
  private readonly status: HTMLElement;
  /** The mode's own status (a recorded build), cleared when the mode changes. */
  private readonly modeStatus: HTMLElement;
  /** The status as a screen reader hears it: without the progress percentages, so a load is not read out 100 times. */
  private readonly statusLive: HTMLElement;
  private readonly progress: HTMLProgressElement;
  private readonly error: HTMLElement;
  /** Where the app mounts the current mode's controls (after the status and error lines). */
  readonly modeSlot: HTMLElement;
  readonly leavesOnly: HTMLInputElement;
  readonly touchedOnly: HTMLInputElement;
  readonly engineSelect: HTMLSelectElement;

  constructor(callbacks: PanelCallbacks) {
    this.root = el('aside', { 'aria-label': 'Controls and statistics' });
    this.title = el('h2', { 'data-testid': 'scene-title' });
    this.purpose = el('p', { 'data-testid': 'scene-purpose' });
    this.status = el('div', { class: 'status', 'data-testid': 'status' });
    this.modeStatus = el('div', { class: 'status', 'data-testid': 'mode-status' });
    this.statusLive = el('div', { class: 'sr-only', role: 'status' });
    this.progress = el('progress', {
      max: '1',
      'data-testid': 'progress',
      'aria-label': 'Progress',
    }) as HTMLProgressElement;
    this.progress.hidden = true;
    this.error = el('div', { class: 'error', role: 'alert', 'data-testid': 'error' });

    const stats = el('dl', { class: 'stats', 'data-testid': 'stats' });
    for (const [key, label] of STAT_LABELS) {
      const dt = el('dt', {}, label);
      const dd = el('dd', { 'data-testid': `stat-${key}` }, '–');
      stats.append(dt, dd);
      this.statCells.set(key, dd);
      this.statTerms.set(key, dt);
    }
    const loadDd = el('dd', { 'data-testid': 'stat-loadStages' }, '–');
    stats.append(el('dt', {}, 'Load'), loadDd);
    this.statCells.set('loadStages', loadDd);

    const range = (id: string, label: string) => {
      const input = el('input', {
        type: 'range',
        min: '0',
        max: '0',
        value: '0',
        step: '1',
        'data-testid': id,
        id,
      }) as HTMLInputElement;
      const out = el('output', { for: id }) as HTMLOutputElement;
      const wrap = el('label', { class: 'range' });
      wrap.append(el('span', {}, label), input, out);
      return { input, out, wrap };
    };
    const lo = range('depth-min', 'Depth from');
    const hi = range('depth-max', 'Depth to');
    this.depthMin = lo.input;
    this.depthMax = hi.input;
    this.depthMinOut = lo.out;
    this.depthMaxOut = hi.out;
    const emit = (changed: 'min' | 'max') => {
      let a = Number(this.depthMin.value);
      let b = Number(this.depthMax.value);
      if (a > b) {
        if (changed === 'min') b = a;
        else a = b;
        this.depthMin.value = String(a);
        this.depthMax.value = String(b);
      }
      this.depthMinOut.value = String(a);
      this.depthMaxOut.value = String(b);
      callbacks.onDepthRange(a, b);
    };
    this.depthMin.addEventListener('input', () => emit('min'));
    this.depthMax.addEventListener('input', () => emit('max'));

    const check = (id: string, label: string) => {
      const input = el('input', { type: 'checkbox', id, 'data-testid': id });
      const wrap = el('label', { class: 'check', for: id });
      wrap.append(input, ` ${label}`);
      return { input, wrap };
    };
    const leaves = check('boxes-leaves-only', 'Leaves only');
    const touched = check('boxes-touched-only', 'Only boxes the ray touched');
    this.leavesOnly = leaves.input;
    this.touchedOnly = touched.input;
    const switches = () => callbacks.onBoxSwitches?.(this.leavesOnly.checked, this.touchedOnly.checked);
    this.leavesOnly.addEventListener('change', switches);
    this.touchedOnly.addEventListener('change', switches);
    this.modeSlot = el('div', { class: 'mode-slot' });

    this.engineSelect = el('select', { id: 'engine-select', 'data-testid': 'engine-select' }) as HTMLSelectElement;
    for (const [value, label] of ENGINE_OPTIONS) this.engineSelect.append(el('option', { value }, label));
    this.engineSelect.addEventListener('change', () => callbacks.onEngine?.(this.engineSelect.value as EngineChoice));
    const engineRow = el('label', { class: 'engine', for: 'engine-select' });
    engineRow.append(el('span', {}, 'Built by '), this.engineSelect);

    this.root.append(
      this.title,
      this.purpose,
      this.status,
      this.modeStatus,
      this.statusLive,
      this.progress,
      this.error,
      this.modeSlot,
      el('h2', {}, 'Boxes shown'),
      lo.wrap,
      hi.wrap,
      leaves.wrap,
      touched.wrap,
      el('h2', {}, 'Tree statistics'),
      engineRow,
      stats,
    );
  }

  setEngine(engine: EngineChoice): void {
    this.engineSelect.value = engine;
  }

  setScene(title: string, purpose: string): void {
    this.title.textContent = title;
    this.purpose.textContent = purpose;
  }

  setStatus(text: string, fraction?: number): void {
    this.status.textContent = text;
    const spoken = text.replace(/\s*\d+%$/, '');
    if (this.statusLive.textContent !== spoken) this.statusLive.textContent = spoken;
    this.progress.hidden = fraction === undefined;
    if (fraction !== undefined) this.progress.value = fraction;
  }

  /** A mode's status line under the scene's (empty: none). The page clears it when the mode changes. */
  setModeStatus(text: string): void {
    this.modeStatus.textContent = text;
    this.modeStatus.hidden = text === '';
  }

  setError(message: string): void {
    this.error.textContent = message;
  }

  /** Shows the tree's measured stats (stat-rows.ts); a row with nothing to say is hidden. */
  setStats(s: TreeStats): void {
    const texts = statTexts(s);
    const labels = statLabels(s);
    for (const [key, text] of Object.entries(texts)) {
      const cell = this.statCells.get(key);
      if (!cell) continue;
      cell.textContent = text;
      cell.hidden = text === '';
      const term = this.statTerms.get(key)!;
      term.textContent = labels[key as keyof typeof labels];
      term.hidden = text === '';
    }
  }

  /** Shows the stages of the last load (measured on this load: src/ui/load-stages.ts). */
  setLoadReport(r: LoadReport | null): void {
    const cell = this.statCells.get('loadStages')!;
    cell.textContent = r ? formatLoadReport(r) : '–';
    // The exact figures, for readers that want more than two decimals (the tests check they add up).
    cell.dataset.totalMs = r ? String(r.totalMs) : '';
    cell.dataset.stages = r ? JSON.stringify(r.parts) : '';
  }

  /** Sets the depth sliders' bounds to the tree's depth and selects [min, max]. */
  setDepthBounds(maxDepth: number, min: number, max: number): void {
    for (const input of [this.depthMin, this.depthMax]) input.max = String(Math.max(0, maxDepth));
    this.depthMin.value = String(min);
    this.depthMax.value = String(max);
    this.depthMinOut.value = String(min);
    this.depthMaxOut.value = String(max);
  }
}
