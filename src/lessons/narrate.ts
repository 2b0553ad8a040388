/**
 * Narration templates: "{boxTests} boxes and {triangleTests} triangles, not {triangles|int}" becomes a sentence
 * from the live facts. A sentence naming a fact that is absent (or not finite) for the run on screen is dropped,
 * so a number that cannot be computed is never shown. Pure functions, no DOM.
 *
 * Formats: {name} (integers grouped, other numbers to 3 significant digits), {name|int}, {name|f1}, {name|f2}, {name|f4},
 * {name|pct} (one decimal and a % sign), {name|x} (a ratio: 2 significant digits and "x"), {name|axis} (x, y, z),
 * {name|sci} (1.2e12 style for huge counts), {name|words} (12 billion, 3.4 trillion).
 */
import { FACT_NAMES, type FactName, type Facts } from './facts';
import type { Sentence } from './types';

const PLACEHOLDER = /\{([a-zA-Z0-9]+)(?:\|([a-z0-9]+))?\}/g;
export const FORMATS = ['int', 'f1', 'f2', 'f4', 'pct', 'x', 'axis', 'sci', 'words'] as const;
const grouped = new Intl.NumberFormat('en-US');

function words(v: number): string {
  const units: [number, string][] = [
    [1e12, 'trillion'],
    [1e9, 'billion'],
    [1e6, 'million'],
  ];
  for (const [u, name] of units) if (Math.abs(v) >= u) return `${(v / u).toPrecision(3).replace(/\.0+$/, '')} ${name}`;
  return grouped.format(Math.round(v));
}

export function formatFact(v: number, format: string | undefined): string {
  switch (format) {
    case 'int':
      return grouped.format(Math.round(v));
    case 'f1':
      return v.toFixed(1);
    case 'f2':
      return v.toFixed(2);
    case 'f4':
      return v.toFixed(4);
    case 'pct':
      return `${v.toFixed(1)}%`;
    case 'x':
      return `${v >= 10 ? Math.round(v).toString() : v.toPrecision(2)}x`;
    case 'axis':
      return ['x', 'y', 'z'][v] ?? '?';
    case 'sci':
      return v.toExponential(1);
    case 'words':
      return words(v);
    default:
      return Number.isInteger(v)
        ? grouped.format(v)
        : Math.abs(v) >= 100
          ? grouped.format(Math.round(v))
          : v.toPrecision(3);
  }
}

/** The fact names a template uses, and any that are not facts or formats that do not exist (for validation). */
export function templateRefs(text: string): { facts: string[]; unknown: string[] } {
  const facts: string[] = [];
  const unknown: string[] = [];
  for (const m of text.matchAll(PLACEHOLDER)) {
    facts.push(m[1]);
    if (!FACT_NAMES.includes(m[1] as FactName)) unknown.push(m[1]);
    if (m[2] !== undefined && !(FORMATS as readonly string[]).includes(m[2])) unknown.push(`${m[1]}|${m[2]}`);
  }
  // Braces left over after placeholders are removed are a typo ("{boxTests" or "{box tests}").
  if (/[{}]/.test(text.replace(PLACEHOLDER, ''))) unknown.push('stray brace');
  return { facts, unknown };
}

/** One sentence, or null when it names an absent fact or its condition is false. */
export function renderSentence(s: Sentence, f: Facts): string | null {
  const text = typeof s === 'string' ? s : s.text;
  if (typeof s !== 'string') {
    try {
      if (!s.when(f)) return null;
    } catch {
      return null;
    }
  }
  let missing = false;
  const out = text.replace(PLACEHOLDER, (_m, name: string, format: string | undefined) => {
    const v = (f as Record<string, unknown>)[name];
    if (typeof v !== 'number' || !Number.isFinite(v)) {
      missing = true;
      return '';
    }
    return formatFact(v, format);
  });
  return missing ? null : out;
}

/** The sentences that can be said for these facts, joined with spaces. */
export function renderNarration(sentences: readonly Sentence[], f: Facts): string {
  const out: string[] = [];
  for (const s of sentences) {
    const r = renderSentence(s, f);
    if (r !== null) out.push(r);
  }
  return out.join(' ');
}
