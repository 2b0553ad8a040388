/**
 * Ray placement without a pointer: numeric inputs for the origin and the direction, a Cast button, and a reset to
 * the scene's default ray. The 3D view offers the pointer ways (click to aim, drag the origin); both end up in the
 * same onCast callback.
 */
import type { WireRay } from '../worker/protocol';
import { el } from './dom';

export interface RayControlsCallbacks {
  onCast(ray: WireRay): void;
  onReset(): void;
}

const FIELDS = ['ox', 'oy', 'oz', 'dx', 'dy', 'dz'] as const;
type Field = (typeof FIELDS)[number];

export class RayControls {
  readonly root: HTMLElement;
  readonly castButton: HTMLButtonElement;
  private readonly inputs = new Map<Field, HTMLInputElement>();
  private readonly error: HTMLElement;

  constructor(callbacks: RayControlsCallbacks) {
    this.root = el('section', { class: 'ray-controls', 'aria-label': 'Ray' });
    this.castButton = el('button', { type: 'button', class: 'primary', 'data-testid': 'ray-cast' }, 'Cast a ray');
    const reset = el('button', { type: 'button', 'data-testid': 'ray-reset' }, 'Default ray');
    const hint = el(
      'p',
      { class: 'hint' },
      'Or click the mesh or the background to aim the ray there; drag the white dot to move its origin. Shift-click selects a box.',
    );
    const form = el('form', { class: 'ray-form', 'data-testid': 'ray-form' });
    const details = el('details', { class: 'ray-exact' });
    details.append(el('summary', {}, 'Exact origin and direction'), form);
    const group = (legend: string, fields: Field[]) => {
      const fs = el('fieldset');
      fs.append(el('legend', {}, legend));
      for (const f of fields) {
        const id = `ray-${f}`;
        const input = el('input', {
          type: 'number',
          step: 'any',
          id,
          'data-testid': id,
          required: '',
          inputmode: 'decimal',
        });
        const label = el('label', { for: id }, f[1]);
        fs.append(label, input);
        this.inputs.set(f, input);
      }
      return fs;
    };
    const apply = el('button', { type: 'submit', 'data-testid': 'ray-apply' }, 'Cast this ray');
    this.error = el('p', { class: 'error', role: 'alert', 'data-testid': 'ray-error' });
    form.append(group('Origin', ['ox', 'oy', 'oz']), group('Direction', ['dx', 'dy', 'dz']), apply, this.error);
    form.addEventListener('submit', (e) => {
      e.preventDefault();
      const ray = this.read();
      if (ray) callbacks.onCast(ray);
    });
    this.castButton.addEventListener('click', () => {
      const ray = this.read();
      if (ray) callbacks.onCast(ray);
    });
    reset.addEventListener('click', () => callbacks.onReset());
    const buttons = el('div', { class: 'button-row' });
    buttons.append(this.castButton, reset);
    this.root.append(buttons, hint, details);
  }

  /** The ray in the inputs, or null (with a message naming the bad field) when it is not a usable ray. */
  read(): WireRay | null {
    const v: Record<string, number> = {};
    for (const f of FIELDS) {
      const input = this.inputs.get(f)!;
      const x = input.value.trim() === '' ? NaN : Number(input.value);
      if (!Number.isFinite(x)) {
        this.error.textContent = `The ray's ${f[0] === 'o' ? 'origin' : 'direction'} ${f[1]} must be a number.`;
        input.focus();
        return null;
      }
      v[f] = x;
    }
    if (v.dx === 0 && v.dy === 0 && v.dz === 0) {
      this.error.textContent = 'The direction must not be zero.';
      return null;
    }
    this.error.textContent = '';
    return { ox: v.ox, oy: v.oy, oz: v.oz, dx: v.dx, dy: v.dy, dz: v.dz, tMin: 0, tMax: Infinity };
  }

  /** Shows a ray in the inputs (rounded for reading; the app keeps the exact values). */
  show(ray: WireRay): void {
    for (const f of FIELDS) this.inputs.get(f)!.value = String(Number(ray[f].toFixed(5)));
    this.error.textContent = '';
  }
}
