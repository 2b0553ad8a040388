/**
 * Which configurations a comparison measures, and the presets (how many rays and repeats). The base configuration
 * (binned SAH, 16 bins, leaf size 4, watertight, the host's engine) answers every knob; each knob varies one setting.
 */
import type { HeatmapRequest } from '../heatmap';
import type { Strategy, TriangleTest } from '../types';
import type { EngineName, Knob, MeasureConfig, MeasureOptions, Preset } from './types';

export const ALL_KNOBS: readonly Knob[] = ['strategy', 'leaf', 'triangle', 'engine', 'refit'];
export const BASE = {
  strategy: 'sah-binned' as Strategy,
  bins: 16,
  leafSize: 4,
  triangle: 'watertight' as TriangleTest,
};

/** Rays and repeats of each preset; 'quick' is for big meshes and says it is less precise. */
export const PRESETS: Record<Preset, Omit<MeasureOptions, 'camera'> & { cameraWidth: number; cameraHeight: number }> = {
  default: {
    incoherentRays: 8192,
    cameraWidth: 96,
    cameraHeight: 72,
    leakRays: 10000,
    minRepeats: 2,
    repeats: 6,
    minTraceRepeats: 3,
    traceRepeats: 7,
    budgetMs: 4000,
    budgetMsPerTriangle: 0.1,
    deformAmplitude: 0.02,
    seed: 7,
    knobs: [...ALL_KNOBS],
    leafSizes: [1, 2, 4, 8, 16],
    binCounts: [4, 8, 16, 32, 64],
  },
  quick: {
    incoherentRays: 4096,
    cameraWidth: 64,
    cameraHeight: 48,
    leakRays: 5000,
    minRepeats: 1,
    repeats: 2,
    minTraceRepeats: 2,
    traceRepeats: 3,
    budgetMs: 2000,
    budgetMsPerTriangle: 0.03,
    deformAmplitude: 0.02,
    seed: 7,
    knobs: [...ALL_KNOBS],
    leafSizes: [1, 2, 4, 8, 16],
    binCounts: [4, 8, 16, 32, 64],
  },
};

export const PRESET_NOTE: Record<Preset, string> = {
  default:
    'default: 8,192 incoherent and 96 x 72 camera rays, 10,000 edge rays; per configuration a cold build, 2 to 6 warm ' +
    'builds and 3 to 7 trace passes, as many as a time budget of 4 s + 0.1 ms per triangle allows (one warm build ' +
    'when a build outlasts its share; the counts are shown)',
  quick:
    'quick: less precise (wider spread, fewer rays): 4,096 incoherent and 64 x 48 camera rays, 5,000 edge rays, ' +
    '1 to 2 warm builds and 2 to 3 trace passes per configuration; for big meshes',
};

/** Meshes from this size get the quick preset proposed first (the default one takes a minute or more there). */
export const QUICK_FROM_TRIANGLES = 400_000;

/** The preset the page proposes first for a mesh of `triangles` triangles. */
export function proposedPreset(triangles: number): Preset {
  return triangles >= QUICK_FROM_TRIANGLES ? 'quick' : 'default';
}

/** The time budget of a run of these options on a mesh of `triangles` triangles (Infinity: none). */
export function budgetOf(options: Pick<MeasureOptions, 'budgetMs' | 'budgetMsPerTriangle'>, triangles: number): number {
  if (options.budgetMs === undefined && options.budgetMsPerTriangle === undefined) return Infinity;
  return (options.budgetMs ?? 0) + (options.budgetMsPerTriangle ?? 0) * triangles;
}

/** Options of a preset with the given camera. */
export function presetOptions(
  preset: Preset,
  camera: HeatmapRequest | null,
): Omit<MeasureOptions, 'camera'> & {
  camera: HeatmapRequest | null;
} {
  const { cameraWidth, cameraHeight, ...rest } = PRESETS[preset];
  void cameraWidth;
  void cameraHeight;
  return { ...rest, camera };
}

export function configId(
  strategy: Strategy,
  bins: number | null,
  leafSize: number,
  triangle: TriangleTest,
  engine: EngineName,
  kind: MeasureConfig['kind'],
): string {
  return `${strategy}${bins !== null ? `-${bins}` : ''}-leaf${leafSize}-${triangle}-${engine}${kind === 'build' ? '' : `-${kind}`}`;
}

function labelOf(c: Omit<MeasureConfig, 'id' | 'label'>): string {
  const s =
    c.strategy === 'sah-binned'
      ? `binned SAH ${c.bins}`
      : c.strategy === 'sah-sweep'
        ? 'full-sweep SAH'
        : c.strategy === 'lbvh'
          ? 'LBVH'
          : 'median';
  const parts = [s, `leaf ${c.leafSize}`];
  if (c.triangle !== 'watertight') parts.push('Moller');
  parts.push(c.engine === 'wasm' ? 'WASM' : 'TS');
  if (c.kind !== 'build') parts.push(c.kind === 'refit' ? 'refit after deform' : 'rebuild after deform');
  return parts.join(', ');
}

/**
 * The configurations, in measuring order: the base first (its answers are the engine knob's reference), a
 * configuration answering several knobs listed once. `other` is the second engine (null when unavailable).
 */
export function planConfigs(
  engine: EngineName,
  other: EngineName | null,
  options: Pick<MeasureOptions, 'knobs' | 'leafSizes' | 'binCounts'>,
): MeasureConfig[] {
  const out: MeasureConfig[] = [];
  const byId = new Map<string, MeasureConfig>();
  const add = (
    knob: Knob,
    p: Partial<Omit<MeasureConfig, 'id' | 'label' | 'knobs'>> & { strategy?: Strategy },
  ): MeasureConfig => {
    const strategy = p.strategy ?? BASE.strategy;
    const c: Omit<MeasureConfig, 'id' | 'label'> = {
      knobs: [knob],
      strategy,
      bins: strategy === 'sah-binned' ? (p.bins ?? BASE.bins) : null,
      leafSize: p.leafSize ?? BASE.leafSize,
      triangle: p.triangle ?? BASE.triangle,
      engine: p.engine ?? engine,
      kind: p.kind ?? 'build',
      leaks: p.leaks ?? false,
      compareWith: p.compareWith ?? null,
      sameTreeAs: p.sameTreeAs ?? null,
    };
    const id = configId(c.strategy, c.bins, c.leafSize, c.triangle, c.engine, c.kind);
    const seen = byId.get(id);
    if (seen) {
      if (!seen.knobs.includes(knob)) seen.knobs.push(knob);
      seen.leaks ||= c.leaks;
      return seen;
    }
    const made = { ...c, id, label: labelOf(c) };
    byId.set(id, made);
    out.push(made);
    return made;
  };
  const knobs = new Set(options.knobs);
  // The base comes first when a knob compares with it (its answers and tree are kept for the next rows).
  const baseKnob = (['strategy', 'triangle', 'engine'] as const).find((k) => knobs.has(k));
  const base = baseKnob ? add(baseKnob, {}) : null;
  if (base && knobs.has('triangle')) {
    add('triangle', { leaks: true });
    add('triangle', { triangle: 'moller', leaks: true, sameTreeAs: base.id });
  }
  if (base && knobs.has('engine') && other) add('engine', { engine: other, compareWith: base.id });
  if (knobs.has('strategy')) {
    add('strategy', { strategy: 'median' });
    add('strategy', { strategy: 'lbvh' });
    for (const bins of options.binCounts) add('strategy', { bins });
    add('strategy', { strategy: 'sah-sweep' });
  }
  if (knobs.has('leaf')) for (const leafSize of options.leafSizes) add('leaf', { leafSize });
  if (knobs.has('refit')) {
    add('refit', { kind: 'refit' });
    add('refit', { kind: 'rebuild' });
  }
  return out;
}
