/**
 * The traversal readouts beside the view: live counts for the current ray (box tests, triangle tests, what brute
 * force would have tested and the ratio, triangles skipped, the closest hit so far, what t means) and the
 * traversal stack. The key to the 3D view's colours is the page's (src/ui/legend.ts), made from what is drawn.
 */
import type { RayStepState } from '../app/ray-timeline';
import type { RayResult } from '../worker/protocol';
import type { Agreement } from './agreement';
import { el, fmtInt, fmtRatio } from './dom';
import { formatT } from './narrate';

const ROWS: [string, string][] = [
  ['box-tests', 'Box tests'],
  ['triangle-tests', 'Triangle tests'],
  ['brute-force', 'Brute force'],
  ['ratio', 'Saved'],
  ['skipped', 'Triangles skipped'],
  ['nodes-visited', 'Nodes visited'],
  ['hit', 'Closest hit'],
];

export class TracePanel {
  readonly root: HTMLElement;
  private readonly cells = new Map<string, HTMLElement>();
  private readonly stack: HTMLOListElement;
  private readonly stackEmpty: HTMLElement;
  private readonly agreement: HTMLElement;

  constructor() {
    this.root = el('section', { class: 'trace-panel', 'aria-label': 'This ray' });
    const dl = el('dl', { class: 'stats', 'data-testid': 'ray-counts' });
    for (const [key, label] of ROWS) {
      const dd = el('dd', { 'data-testid': `ray-${key}` }, '–');
      dl.append(el('dt', {}, label), dd);
      this.cells.set(key, dd);
    }
    this.stack = el('ol', { class: 'stack', 'data-testid': 'stack', 'aria-label': 'Traversal stack, top first' });
    this.stack.tabIndex = 0;
    this.stackEmpty = el('p', { class: 'hint' }, 'empty');
    this.agreement = el('p', { class: 'agreement', 'data-testid': 'ray-agreement' });
    // t is the ray's parameter: the hit point is origin + t × direction (a unit direction: t scene units away).
    const tNote = el(
      'p',
      { class: 'hint', 'data-testid': 'ray-t-note' },
      't: how far along the ray, in scene units (the point origin + t × direction; the direction has length 1 unless typed otherwise).',
    );
    this.root.append(
      el('h2', {}, 'This ray'),
      dl,
      tNote,
      this.agreement,
      el('h2', {}, 'Stack'),
      this.stack,
      this.stackEmpty,
    );
    this.clear();
  }

  private put(k: string, v: string): void {
    this.cells.get(k)!.textContent = v;
  }

  /** The fast answer checked against the recording (agreement.ts); a disagreement is announced as an alert. */
  showAgreement(a: Agreement | null): void {
    this.agreement.textContent = a ? a.text : '';
    this.agreement.hidden = a === null;
    this.agreement.classList.toggle('warning', a !== null && !a.agree);
    if (a && !a.agree) this.agreement.setAttribute('role', 'alert');
    else this.agreement.removeAttribute('role');
  }

  clear(): void {
    this.showAgreement(null);
    for (const [k] of ROWS) this.put(k, '–');
    this.stack.replaceChildren();
    this.stackEmpty.hidden = false;
  }

  /** The counts at the cursor; `final` is the whole traversal's result (shown as "of N"). */
  show(s: RayStepState, final: RayResult, triangles: number, depthOf: (node: number) => number): void {
    const c = s.counters;
    this.put('box-tests', `${fmtInt(c.boxTests)} of ${fmtInt(final.boxTests)}`);
    this.put('triangle-tests', `${fmtInt(c.triangleTests)} of ${fmtInt(final.triangleTests)}`);
    this.put('brute-force', `${fmtInt(triangles)} triangle tests`);
    this.put(
      'ratio',
      final.triangleTests === 0
        ? 'no triangle tested at all'
        : s.done
          ? `${fmtRatio(triangles, c.triangleTests)} fewer triangle tests`
          : `${fmtRatio(triangles, final.triangleTests)} at the end`,
    );
    this.put('skipped', fmtInt(c.trianglesSkipped));
    this.put('nodes-visited', fmtInt(c.nodesVisited));
    this.put(
      'hit',
      s.best ? `triangle ${s.best.prim}, t = ${formatT(s.best.t)}` : s.done ? 'none: the ray misses' : 'none yet',
    );
    const items: HTMLElement[] = [];
    for (let i = s.stack.length - 1; i >= 0; i--) {
      const n = s.stack[i];
      items.push(el('li', { 'data-testid': 'stack-item' }, `node ${n} · depth ${depthOf(n)}`));
    }
    this.stack.replaceChildren(...items);
    this.stackEmpty.hidden = items.length > 0;
  }
}
