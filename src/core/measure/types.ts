/**
 * Types of the comparison measurement (src/core/measure): the engine it drives, the knobs it turns, the options of
 * a run and the row it reports per configuration. Pure data: no DOM, so the worker, the CLI and bench/accuracy.ts
 * share one measuring implementation.
 */
import type { HeatmapRequest } from '../heatmap';
import type { BuildOptions, Mesh, Strategy, TriangleTest } from '../types';

export type EngineName = 'ts' | 'wasm';

/** A tree built by a MeasureEngine (opaque to the measurement). */
export interface MeasureTree {
  readonly strategy: Strategy;
  readonly triangleCount: number;
}

export interface MeasureCounters {
  boxTests: number;
  triangleTests: number;
  nodesVisited: number;
}

/**
 * What the measurement needs from a core. The CLI's Engine (src/cli/engine.ts: the TS engine and the WASM engine of
 * src/wasm/engine.ts) has this shape, so the page's worker, `bvhlab compare` and bench/accuracy.ts pass the same
 * objects.
 */
export interface MeasureEngine {
  readonly name: EngineName;
  build(mesh: Mesh, options: BuildOptions): MeasureTree;
  metrics(tree: MeasureTree): {
    nodes: number;
    leaves: number;
    maxDepth: number;
    sahCost: number;
    bytes: number;
    /** leafSizeHistogram[k] = number of leaves holding k triangles (optional: an engine may not report it). */
    leafSizeHistogram?: number[];
  };
  /** 6 f64 per ray (f64 t out), tMin 0, tMax Infinity; counters (when given) are ADDED to. Returns the hit count. */
  traceClosest(
    tree: MeasureTree,
    rays: Float64Array,
    outT: Float64Array,
    outPrim: Int32Array,
    options: { triangle: TriangleTest; counters: MeasureCounters | null },
  ): number;
  /** Makes the tree ready for queries (untimed before every timed trace). */
  prepare(tree: MeasureTree): void;
  dispose(tree: MeasureTree): void;
  /** Refits the tree after the positions of the mesh it was built over changed in place. */
  refit?(tree: MeasureTree): { sahCost: number };
}

/** The knob a row belongs to (a configuration can answer several: the base one is in all of them). */
export type Knob = 'strategy' | 'leaf' | 'triangle' | 'engine' | 'refit';

/** One configuration to measure. */
export interface MeasureConfig {
  id: string;
  label: string;
  knobs: Knob[];
  strategy: Strategy;
  /** Bin count for sah-binned, else null. */
  bins: number | null;
  leafSize: number;
  triangle: TriangleTest;
  engine: EngineName;
  /** 'build': a fresh build of the undeformed mesh; 'refit' / 'rebuild': after the seeded deformation. */
  kind: 'build' | 'refit' | 'rebuild';
  /** Leak and false-hit rays are cast (the triangle-test knob). */
  leaks: boolean;
  /** Answers are compared with those of this configuration (the engine knob). */
  compareWith: string | null;
  /** Shares the tree (and build times) of this configuration (same build, another triangle test). */
  sameTreeAs: string | null;
}

/** A ray, as the page's ray mode takes it. */
export interface PlainRay {
  origin: [number, number, number];
  direction: [number, number, number];
}

/** Median of repeats with the spread (min, max) and the count, so noise shows. */
export interface Timing {
  median: number;
  min: number;
  max: number;
  repeats: number;
}

/** What is measured for one configuration: the JSON export's row. */
export interface MeasureRow {
  id: string;
  label: string;
  knobs: Knob[];
  kind: MeasureConfig['kind'];
  strategy: Strategy;
  bins: number | null;
  leafSize: number;
  triangle: TriangleTest;
  engine: EngineName;
  /** The core that really built the tree (WASM hands strategies it lacks to the TS builder). */
  builder: EngineName | 'unknown';
  /** First build of this configuration in a fresh engine (refit rows: the first refit). */
  buildMsCold: number;
  /** Median of the warm repeats (refit rows: refit ms). */
  buildMsWarm: number;
  buildMs: Timing;
  sahCost: number;
  nodes: number;
  leaves: number;
  maxDepth: number;
  bytes: number;
  /** Triangles in the largest leaf, and the mean per leaf (null when the engine does not report leaf sizes). */
  largestLeaf: number | null;
  meanLeafSize: number | null;
  /** Incoherent rays. */
  boxTestsPerRay: number;
  triangleTestsPerRay: number;
  boxTestsPerRayCamera: number;
  triangleTestsPerRayCamera: number;
  mraysCamera: number;
  mraysIncoherent: number;
  traceMsCamera: Timing;
  traceMsIncoherent: Timing;
  /** Microseconds per incoherent ray: the slope of the "total time for N rays" line. */
  usPerRay: number;
  hitFractionIncoherent: number;
  /** Rays aimed exactly at shared edges/vertices that should hit and did not (or passed through), per million. */
  leaksPerMillion: number | null;
  leakRays: number;
  /** Rays aimed just across an edge of a triangle (in its plane) that hit that triangle anyway, per million. */
  falseHitsPerMillion: number | null;
  missRays: number;
  /** One ray that leaked (for "show me a leak"), or null. */
  leakExample: PlainRay | null;
  /** Engine knob: every answer (t bit for bit, triangle) equals the compared configuration's; null if not checked. */
  answersMatch: boolean | null;
  mismatches: number;
  /** Deformation amplitude (fraction of the diagonal) for refit/rebuild rows, else null. */
  deformAmplitude: number | null;
  note: string | null;
}

export interface MeasureProgress {
  fraction: number;
  /** What is being measured now. */
  label: string;
  /** Estimated ms left (from the work done so far), or null at the start. */
  etaMs: number | null;
  elapsedMs: number;
}

export interface MeasureOptions {
  /** Rays per timed pass of incoherent rays. */
  incoherentRays: number;
  /** Camera rays: a HeatmapRequest-shaped pinhole camera (the page's current view); width * height rays. */
  camera: HeatmapRequest;
  /** Rays aimed at shared edges/vertices (should hit), and just across edges (should miss that triangle). */
  leakRays: number;
  /** Warm build repeats (after the cold one) and timed trace passes: at most these many ... */
  repeats: number;
  traceRepeats: number;
  /**
   * ... and at least these many (default: the maxima, a fixed count), unless one build takes more than half a
   * configuration's even share of the time budget; between the two, while the budget lasts (see budgetMs). One warm
   * build and minTraceRepeats trace passes are always made.
   */
  minRepeats?: number;
  minTraceRepeats?: number;
  /**
   * Time budget of the run: budgetMs + budgetMsPerTriangle x triangles (default: none, always the maxima). Each
   * configuration's share is what is left of it over the configurations left. Past minRepeats another warm build
   * is made while the configuration's time plus one more build stays within half its share, another trace pass past
   * minTraceRepeats while it stays within the share. The counts made are reported with each
   * timing (Timing.repeats), so a run on a slow or busy machine shows fewer repeats, not a narrower spread.
   */
  budgetMs?: number;
  budgetMsPerTriangle?: number;
  /** Deformation for refit vs rebuild: amplitude as a fraction of the bounding-box diagonal. */
  deformAmplitude: number;
  seed: number;
  /** Which knobs to measure (default: all). */
  knobs: Knob[];
  /** Leaf sizes of the leaf knob. */
  leafSizes: number[];
  /** Bin counts of the binned SAH rows of the strategy knob. */
  binCounts: number[];
}

/** Host hooks: engines, progress, cancellation. */
export interface MeasureHost {
  /** The engine the knobs are measured on (the page's engine). */
  engine: EngineName;
  /** A fresh engine of that name (a new WASM instance: the cold build); null when unavailable. */
  makeEngine(name: EngineName): Promise<MeasureEngine | null>;
  onProgress?(p: MeasureProgress): void;
  onRow?(row: MeasureRow): void;
  /** Polled at every checkpoint; when true the run stops with MeasureCancelled. */
  cancelled?(): boolean;
  /** Lets the host handle its messages (a cancel); called at checkpoints at most every ~30 ms. */
  yieldToHost?(): Promise<void>;
  now?(): number;
}

export class MeasureCancelled extends Error {
  constructor() {
    super('the comparison was cancelled');
    this.name = 'MeasureCancelled';
  }
}

export type Preset = 'default' | 'quick';

export type { BuildOptions };
