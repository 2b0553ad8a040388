/**
 * The Engine interface: what the CLI needs from a BVH core (build, metrics, batched closest/any-hit
 * traces), so the TypeScript core and the WASM core are interchangeable behind `--core ts|wasm`.
 *
 * The WASM implementation is src/wasm/engine.ts (createWasmEngine, types from this file); when its module cannot
 * load (e.g. src/wasm/build/bvh.wasm was not built), `--core wasm` fails with a one-line error saying why.
 */
import type { BVHMetrics } from '../core/metrics';
import type { BuildOptions, Mesh, Strategy, TriangleTest } from '../core/types';
import { CliError } from './errors';

export type CoreName = 'ts' | 'wasm';

export interface EngineCounters {
  boxTests: number;
  triangleTests: number;
  nodesVisited: number;
}

export interface TraceOptions {
  triangle: TriangleTest;
  /** When given, the counts of the traces are ADDED to it. */
  counters: EngineCounters | null;
}

/** A tree's metrics: both cores report the TS core's computeMetrics of the tree they built. */
export type EngineMetrics = BVHMetrics;

/** A built tree, opaque to the CLI; an engine may keep the mesh, WASM memory handles, etc. in it. */
export interface EngineTree {
  /** The strategy the tree was really built with (reported, so a fallback cannot go unnoticed). */
  readonly strategy: Strategy;
  readonly triangleCount: number;
}

export interface Engine {
  readonly name: CoreName;
  /** Builds a tree over `mesh` (which the engine may keep a reference to until dispose). */
  build(mesh: Mesh, options: BuildOptions): EngineTree;
  metrics(tree: EngineTree): EngineMetrics;
  /**
   * Closest hits: `rays` holds 6 doubles per ray (origin, direction; t in units of the direction,
   * tMin 0, tMax Infinity). Writes outT (the f64 distance, Infinity on a miss) and outPrim (input triangle
   * index, -1 on a miss); returns the number of hits.
   */
  traceClosest(
    tree: EngineTree,
    rays: Float64Array,
    outT: Float64Array,
    outPrim: Int32Array,
    options: TraceOptions,
  ): number;
  /** Any-hit (occlusion) queries: outHit[i] = 1 when ray i hits anything, else 0; returns the number of hits. */
  traceAny(tree: EngineTree, rays: Float64Array, outHit: Uint8Array, options: TraceOptions): number;
  /**
   * Makes the tree ready for queries without answering any (the WASM engine uploads it into its linear memory,
   * which holds one tree at a time, and lays out its traversal entries; the TS engine lays out its child-pair
   * entries, cached per tree). `bvhlab bench` calls it, untimed, before each timed trace, so every engine is timed
   * on a tree that is ready, as the page's one tree is.
   */
  prepare(tree: EngineTree): void;
  /** Releases what the tree holds (no-op for the TS engine). */
  dispose(tree: EngineTree): void;
}

/** Loads the engine for `--core`. */
export async function loadEngine(core: CoreName): Promise<Engine> {
  if (core === 'ts') return (await import('./ts-engine')).createTsEngine();
  try {
    return await (await import('../wasm/engine')).createWasmEngine();
  } catch (err) {
    throw new CliError(`the wasm core failed to load (${err instanceof Error ? err.message : String(err)})`, 2);
  }
}
