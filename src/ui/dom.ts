/** Tiny DOM helpers shared by the UI modules (no framework: the UI is a handful of panels). */
export function el<K extends keyof HTMLElementTagNameMap>(
  tag: K,
  attrs: Record<string, string> = {},
  text?: string,
): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

export const numberFormat = new Intl.NumberFormat('en-US');

export function fmtInt(n: number): string {
  return numberFormat.format(n);
}

/** "12.3×" style ratio, or "–" when undefined. */
export function fmtRatio(brute: number, actual: number): string {
  if (!(actual > 0)) return brute > 0 ? '∞×' : '–';
  const r = brute / actual;
  return `${r >= 100 ? Math.round(r).toLocaleString('en-US') : r.toFixed(1)}×`;
}

/** Whether a key pressed on `target` belongs to that control (so the page-wide player keys must not take it). */
export function isEditing(target: EventTarget | null, key: string): boolean {
  const t = target as HTMLElement | null;
  if (!t || !t.tagName) return false;
  const tag = t.tagName;
  if (tag === 'TEXTAREA' || tag === 'SELECT' || t.isContentEditable) return true;
  if (tag === 'INPUT') {
    const type = (t as HTMLInputElement).type;
    // A range owns the arrows and Home/End, a radio group the arrows; Space toggles a checkbox or radio.
    if (type === 'range' || type === 'radio') return key !== ' ' || type === 'radio';
    if (type === 'checkbox') return key === ' ';
    return true;
  }
  // Enter presses a button; Space plays and pauses wherever the focus is, as the Play button's label says (a
  // button the player does not take Space from, with nothing to play, still gets its Space).
  if ((tag === 'BUTTON' || tag === 'SUMMARY' || tag === 'A') && key === 'Enter') return true;
  return false;
}
