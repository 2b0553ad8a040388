/**
 * The WASM core behind a TypeScript API: lays out meshes, trees and ray batches in linear memory, calls the
 * AssemblyScript kernels (src/wasm/assembly/) and copies results into the same BVH objects the TypeScript core
 * makes (src/core/types.ts, node format of src/core/format.ts), so a tree built by either core can be traversed
 * by either.
 *
 * Memory layout (byte offsets from heapBase, every region 16-byte aligned), rebuilt per scene:
 *   scene:      positions (12 B/vertex) | indices (12 B/triangle, absent when non-indexed) | prims (4 B/tri)
 *               | nodes (32 B/node; capacity 2n - 1 while building) | leaf-order triangles (36 B/tri, gathered
 *               on first trace) | then, added on first use: traversal entries (node map 4 B/node + 64 B per
 *               inner node, assembly/aux.ts) and leaf-order vertex indices for refit (12 B/tri)
 *   transient:  build scratch (records 32 B/tri, work stack 16 B/tri, median keys 8 B/tri, bins + side stack)
 *               or a ray chunk (rays 48 B = 6 f64, outT 8 B f64, outPrim 4 B per ray) and the traversal stack.
 * The scene stays resident: tracing the tree that was last built, traced or refitted uploads nothing.
 * That cache is keyed on object identity (the BVH, its buffer, the mesh arrays); after changing a tree or
 * mesh in place outside this core, call invalidate().
 *
 * Growing memory: every layout asks the module for the bytes it needs (memory.grow inside WASM); when the page
 * cannot get them the call throws "mesh too large for WASM memory: needs N MiB" instead of trapping later.
 */
import { resolveOptions } from '../core/build/common';
import { computeMetrics } from '../core/metrics';
import { checkHeatmapRequest, type HeatmapRequest, type HeatmapResult } from '../core/heatmap';
import type { RefitResult } from '../core/refit';
import type { BuildOptions, BVH, Mesh, TriangleTest } from '../core/types';
import { invalidateTraversalCache, sceneScale, type Hit, type Ray } from '../core/query/traverse';
import { triangleCountOf, validateMesh } from '../core/validate';
import { loadWasm, type LoadOptions, type WasmExports } from './load';

/** The exact per-ray kernels of assembly/rays.ts (declared here, next to their only caller). */
interface RayExports {
  traceRays(
    nodes: number,
    nodeCount: number,
    prims: number,
    tri: number,
    rays: number,
    rayCount: number,
    outT: number,
    outPrim: number,
    outU: number,
    outV: number,
    outBox: number,
    outTri: number,
    outNodes: number,
    stack: number,
    test: number,
    anyHit: number,
    scale: number,
  ): number;
  heatmapRows(
    nodes: number,
    nodeCount: number,
    prims: number,
    tri: number,
    stack: number,
    test: number,
    scale: number,
    cam: number,
    width: number,
    height: number,
    row0: number,
    rows: number,
    outBox: number,
    outTri: number,
    outHit: number,
  ): number;
}

/**
 * Per-ray answers of traceRays, one entry per ray: the hit (t Infinity, prim -1, u = v = 0 on a miss; prim is the
 * input triangle index, u and v weight vertices 1 and 2 as the TS core's Hit) and that ray's own traversal counters.
 */
export interface RayAnswers {
  t: Float64Array;
  prim: Int32Array;
  u: Float64Array;
  v: Float64Array;
  boxTests: Uint32Array;
  triangleTests: Uint32Array;
  nodesVisited: Uint32Array;
}

/** Room for the answers of n rays. */
export function createRayAnswers(n: number): RayAnswers {
  return {
    t: new Float64Array(n),
    prim: new Int32Array(n),
    u: new Float64Array(n),
    v: new Float64Array(n),
    boxTests: new Uint32Array(n),
    triangleTests: new Uint32Array(n),
    nodesVisited: new Uint32Array(n),
  };
}

export interface WasmRayOptions {
  /** 'watertight' (default) or 'moller'. */
  triangle?: TriangleTest;
  /** Stop at the first accepted hit (shadow rays); the answer is then that hit, not the closest. */
  anyHit?: boolean;
}

/** Options of the single-ray queries: those of the TS core's closestHit / anyHit (counters are ADDED to). */
export interface WasmQueryOptions {
  triangle?: TriangleTest;
  counters?: WasmCounters | null;
}

/** Doubles per ray of traceRays: origin, direction, tMin, tMax. */
export const RAY64_FLOATS = 8;
/** Heatmap pixels per WASM call (bounds the transient output memory, 9 B per pixel). */
const HEATMAP_CHUNK_PIXELS = 1 << 16;

/** Traversal counters (same meaning as the TS core's TraversalCounters); counts are ADDED to it. */
export interface WasmCounters {
  boxTests: number;
  triangleTests: number;
  nodesVisited: number;
}

export interface WasmTraceOptions {
  /** When given, the traversal counts of this batch are added to it (slightly slower loop). */
  counters?: WasmCounters | null;
  /** 'watertight' (default, Woop et al. 2013) or 'moller'. */
  triangle?: TriangleTest;
  /** Ray interval; defaults 0 and Infinity like traceClosestBatch of the TS core. */
  tMin?: number;
  tMax?: number;
}

/** Bytes per batch ray in linear memory: origin and direction as 6 f64 (never rounded to f32). */
const RAY_BYTES = 48;
/** Rays per WASM call: bounds the transient memory of a batch (48 + 12 B per ray) whatever the batch size. */
const RAY_CHUNK = 1 << 16;
const MIB = 1024 * 1024;

const align16 = (x: number): number => (x + 15) & ~15;
/**
 * Whether a batch looks like camera rays: in at least 3/4 of up to 64 spread-out pairs of consecutive rays, the
 * directions are within ~0.8 degrees and the origins within 1e-3 of the larger origin magnitude (plus a small
 * absolute floor). Such rays walk nearly the same nodes one after another, which stay in cache, so the batch walks
 * one ray at a time; otherwise it keeps several rays in flight to overlap their cache misses.
 */
export function coherentBatch(rays: Float64Array, count: number): boolean {
  if (count < 2) return true;
  const samples = Math.min(64, count - 1);
  let coherent = 0;
  for (let k = 0; k < samples; k++) {
    // Golden-ratio spread, so the pairs cannot all fall on the row ends of an image of rays.
    const a = 6 * Math.floor(((k * 0.6180339887498949 + 0.5) % 1) * (count - 1));
    const b = a + 6;
    const dxa = rays[a + 3],
      dya = rays[a + 4],
      dza = rays[a + 5];
    const dxb = rays[b + 3],
      dyb = rays[b + 4],
      dzb = rays[b + 5];
    const la = Math.hypot(dxa, dya, dza),
      lb = Math.hypot(dxb, dyb, dzb);
    const cos = (dxa * dxb + dya * dyb + dza * dzb) / (la * lb);
    const ex = rays[a] - rays[b],
      ey = rays[a + 1] - rays[b + 1],
      ez = rays[a + 2] - rays[b + 2];
    const mag = Math.max(Math.abs(rays[a]), Math.abs(rays[a + 1]), Math.abs(rays[a + 2]), 1e-30);
    if (cos > 0.9999 && Math.hypot(ex, ey, ez) <= 1e-3 * mag) coherent++;
  }
  return 4 * coherent >= 3 * samples;
}

/**
 * Traversal stack of the batch kernels: the binary walks hold at most maxDepth + 1 entries; the four-wide walk
 * pushes up to four per wide level (at most maxDepth levels) and takes one back at once, so at most
 * 3 * maxDepth + 1; the rest is slack.
 */
const batchStackBytes = (maxDepth: number): number => (3 * maxDepth + 8) * 16;
const align64 = (x: number): number => (x + 63) & ~63;

interface Scene {
  bvh: BVH | null;
  /** Offsets of the mesh copy (pos 0 when the scene was uploaded from leafTriangles without the mesh). */
  pos: number;
  idx: number;
  /** False until the leaf-order triangle copy at `tri` has been gathered (done on first trace). */
  triReady: boolean;
  /** Traversal entries of assembly/aux.ts and their node -> entry map (0 until the first SIMD trace). */
  aux: number;
  map: number;
  /**
   * Four-wide traversal entries of assembly/aux.ts for the uncounted batch kernels (placed on the first such batch),
   * their capacity and count in entries (count 0 when the root is a leaf), and whether they still have to be built.
   */
  wide: number;
  /** Per wide entry, the addresses of the four nodes behind its slots (16 B; refreshWide reads them after a refit). */
  wideSrc: number;
  wideCap: number;
  wideCount: number;
  wideStale: boolean;
  /** A refit changed the boxes behind the wide entries' slots (refreshWide before the next uncounted batch). */
  wideBoxesStale: boolean;
  /** A refit changed the boxes the binary entries copy (buildAux again before the next query). */
  auxStale: boolean;
  /** Leaf-order vertex indices for fast refits (0 until the first refit of this scene). */
  lidx: number;
  buffer: ArrayBuffer | null;
  positions: Float32Array | null;
  indices: Uint32Array | null;
  nodes: number;
  nodeCount: number;
  prims: number;
  tri: number;
  triCount: number;
  maxDepth: number;
  end: number;
}

/** The single-ray region of a resident scene (see WasmCore.oneRegion), with its views. */
interface OneRay {
  scene: Scene;
  /** scene.end when the region was placed (the scene grows when traversal entries or refit data are added). */
  end: number;
  ptr: number;
  /** ray (0..7), t (8), u (9), v (10). */
  f64: Float64Array;
  /** prim (0), box tests (1), triangle tests (2), nodes visited (3). */
  i32: Int32Array;
}

export class WasmCore {
  private readonly ex: WasmExports & RayExports;
  private readonly memory: WebAssembly.Memory;
  private readonly base: number;
  private scene: Scene | null = null;
  private one: OneRay | null = null;
  /** Binned builder: SIMD bin updates (default) or the lane-by-lane version, for measuring the gain. */
  simd = true;
  /**
   * Optional clock (ms) for profiling: when set, refit() records in lastRefitKernelMs the time of the WASM refit
   * kernel alone, so a benchmark can separate it from the glue (position upload, box copy-back, SAH cost).
   */
  profileClock: (() => number) | null = null;
  /** Time of the last refit's WASM kernel by profileClock (0 while profileClock is null). */
  lastRefitKernelMs = 0;
  /** Times of the last refresh of the four-wide and of the binary entries after a refit, by profileClock. */
  lastWideRefreshMs = 0;
  lastAuxRefreshMs = 0;

  private simdTraversal = true;
  /** SIMD traversal reads the per-inner-node entries (default) or the children's nodes (for measuring the layout). */
  useAuxEntries = true;
  /** Uncounted batch queries walk the four-wide entries (default) or the binary ones (for measuring the gain). */
  useWideEntries = true;
  /**
   * The four-wide batch walk keeps several rays in flight ('auto' does for incoherent batches, see coherentBatch)
   * or walks one ray at a time. Measured on the 871k dragon: 0.70x the time for incoherent rays, 1.10x for camera
   * rays, whose nodes are in cache anyway and which only pay for switching rays.
   */
  interleaveRays: boolean | 'auto' = 'auto';

  /**
   * Traversal: SIMD (default: both children's boxes in one f64x2 slab test, read from the per-inner-node entries of
   * assembly/aux.ts) or the scalar loop over the nodes (same results; kept to measure the gain).
   */
  set simdBoxes(on: boolean) {
    this.simdTraversal = on;
    this.ex.setSimdBoxes(on ? 1 : 0);
  }

  /**
   * Selects the traversal for scene `s`, building its aux entries on first use and bringing them up to date after a
   * refit; `wide`: the batch kernel keeps no counters, so it walks the four-wide entries (the same: built on first
   * use, their boxes copied again after a refit).
   */
  private prepareTraversal(s: Scene, wide = false): void {
    if (!this.simdTraversal || !this.useAuxEntries) {
      this.ex.setAux(0);
      this.ex.setWide(0);
      return;
    }
    if (s.aux === 0) {
      const map = s.end;
      // Cache-line aligned (linear memory starts page-aligned): each 64-byte entry is then exactly one line, where a
      // 16-byte alignment splits three entries in four across two lines (two misses per visit on incoherent rays).
      const aux = align64(map + s.nodeCount * 4);
      const end = align16(aux + ((s.nodeCount + 1) >> 1) * 64);
      this.reserve(end + 4096);
      this.ex.buildAux(s.nodes, s.nodeCount, map, aux);
      s.map = map;
      s.aux = aux;
      s.end = end;
    }
    const clock = this.profileClock;
    if (s.auxStale) {
      const t0 = clock !== null ? clock() : 0;
      this.ex.buildAux(s.nodes, s.nodeCount, s.map, s.aux);
      s.auxStale = false;
      this.lastAuxRefreshMs = clock !== null ? clock() - t0 : 0;
    }
    this.ex.setAux(s.aux);
    if (wide && this.useWideEntries) {
      if (s.wideCap === 0) {
        const cap = this.ex.wideBound((s.nodeCount - 1) >> 1);
        // 128-aligned: an entry is then one aligned pair of cache lines, which the adjacent-line prefetch fetches together.
        const at = (s.end + 127) & ~127;
        const wideSrc = at + cap * 128;
        this.reserve(wideSrc + cap * 16 + cap * 8 + 4096);
        s.wide = at;
        s.wideSrc = wideSrc;
        s.wideCap = cap;
        s.end = align16(wideSrc + cap * 16);
        s.wideStale = true;
      }
      if (s.wideStale) {
        // The work stack sits past the scene's end (transient).
        s.wideCount = this.ex.buildWide(s.nodes, s.nodeCount, s.wide, s.end, s.wideSrc);
        s.wideStale = false;
        s.wideBoxesStale = false;
      } else if (s.wideBoxesStale) {
        const t0 = clock !== null ? clock() : 0;
        this.ex.refreshWide(s.wide, s.wideSrc, s.wideCount);
        s.wideBoxesStale = false;
        this.lastWideRefreshMs = clock !== null ? clock() - t0 : 0;
      }
      // No wide entries when the root is a leaf: the binary walk handles that tree.
      this.ex.setWide(s.wideCount > 0 ? s.wide : 0);
    } else this.ex.setWide(0);
  }

  /**
   * Whether a batch walks with several rays in flight: uncounted, on a tree with four-wide entries, and incoherent
   * rays unless interleaveRays says otherwise. Reserves the slots' stacks at stackPtr when it does.
   */
  private inFlight(s: Scene, counted: boolean, rays: Float64Array, count: number, stackPtr: number): boolean {
    if (counted || s.wideCount === 0 || !this.usesWide()) return false;
    const on = this.interleaveRays === 'auto' ? !coherentBatch(rays, count) : this.interleaveRays;
    if (on) this.reserve(stackPtr + this.ex.interleavedStackBytes(s.maxDepth));
    return on;
  }

  /** One chunk of rays through the rays-in-flight kernel (anyHit 1: one u8 per ray at out0, out1 unused). */
  private traceInFlight(
    s: Scene,
    rays: number,
    m: number,
    out0: number,
    out1: number,
    stack: number,
    test: number,
    tMin: number,
    tMax: number,
    scale: number,
    anyHit: number,
  ): void {
    const depth = s.maxDepth;
    this.ex.traceInterleaved(
      s.nodes,
      s.nodeCount,
      s.prims,
      s.tri,
      rays,
      m,
      out0,
      out1,
      stack,
      depth,
      test,
      tMin,
      tMax,
      scale,
      anyHit,
    );
  }

  /** Whether prepareTraversal(s, true) selects the four-wide entries (SIMD traversal on, wide entries on). */
  private usesWide(): boolean {
    return this.simdTraversal && this.useAuxEntries && this.useWideEntries;
  }

  constructor(ex: WasmExports, memory: WebAssembly.Memory) {
    this.ex = ex as WasmExports & RayExports;
    this.memory = memory;
    this.base = ex.heapBase();
  }

  /** Bytes of linear memory currently held. */
  get memoryBytes(): number {
    return this.memory.buffer.byteLength;
  }

  /** Forget the resident scene (after a tree or mesh was changed in place by other code). */
  invalidate(): void {
    this.scene = null;
  }

  /**
   * Bytes of linear memory holding the traversal entries laid out for `bvh` (node -> entry map, binary entries, and
   * the four-wide entries with their source addresses once a batch used them); 0 when `bvh` is not resident or has
   * not been queried yet. Spans of the regions placed in prepareTraversal, alignment padding excluded.
   */
  traversalBytes(bvh: BVH): number {
    const s = this.scene;
    if (s === null || s.bvh !== bvh) return 0;
    let bytes = 0;
    if (s.aux !== 0) bytes += s.nodeCount * 4 + ((s.nodeCount + 1) >> 1) * 64;
    if (s.wideCap !== 0) bytes += s.wideCap * (128 + 16);
    return bytes;
  }

  /** Drop the resident scene if it is `bvh` (its memory is reused by the next call). */
  release(bvh: BVH): void {
    if (this.scene !== null && this.scene.bvh === bvh) this.scene = null;
  }

  /**
   * Grows linear memory to hold `bytes` past the heap base now and touches every page, so a coming build pays for
   * neither (fresh pages are mapped on first write). What the engine's warm-up calls while a mesh downloads.
   */
  preallocate(bytes: number): void {
    const end = this.base + bytes;
    if (this.ex.ensureMemory(end) < 0) return; // the build will report what it needs, if it needs that much
    const u8 = new Uint8Array(this.memory.buffer);
    for (let i = this.base; i < Math.min(end, u8.length); i += 4096) u8[i] = 0;
  }

  private reserve(end: number): void {
    if (this.ex.ensureMemory(end) < 0) {
      this.scene = null;
      throw new Error(`mesh too large for WASM memory: needs ${Math.ceil(end / MIB)} MiB`);
    }
  }

  private f32(ptr: number, len: number): Float32Array {
    return new Float32Array(this.memory.buffer, ptr, len);
  }
  private f64(ptr: number, len: number): Float64Array {
    return new Float64Array(this.memory.buffer, ptr, len);
  }
  private u32(ptr: number, len: number): Uint32Array {
    return new Uint32Array(this.memory.buffer, ptr, len);
  }

  /** Places positions and indices at the start of the heap; returns the offsets and the next free byte. */
  private layoutMesh(
    mesh: Mesh,
    n: number,
    extraPerTri: number,
    nodeCap: number,
    extraBytes = 0,
  ): {
    pos: number;
    idx: number;
    prims: number;
    nodes: number;
    tri: number;
    end: number;
  } {
    const pos = this.base;
    const idx = align16(pos + mesh.positions.length * 4);
    const prims = align16(idx + (mesh.indices ? mesh.indices.length * 4 : 0));
    const nodes = align16(prims + n * 4);
    const tri = align16(nodes + nodeCap * 32);
    const end = align16(tri + n * 36);
    this.reserve(end + n * extraPerTri + extraBytes + 4096);
    this.f32(pos, mesh.positions.length).set(mesh.positions);
    if (mesh.indices) this.u32(idx, mesh.indices.length).set(mesh.indices);
    return { pos, idx: mesh.indices ? idx : 0, prims, nodes, tri, end };
  }

  /** Builds a tree with the median, binned-SAH or LBVH builder (same trees as the TypeScript core). */
  build(mesh: Mesh, options?: BuildOptions): BVH {
    validateMesh(mesh);
    const opts = resolveOptions(options);
    if (opts.recorder !== null) throw new Error('the WASM core does not record builds: use the TypeScript core');
    if (!opts.coincidentFallback)
      throw new Error(
        'the WASM core has no coincidentFallback: false variant (a teaching option): use the TypeScript core',
      );
    if (opts.strategy !== 'median' && opts.strategy !== 'sah-binned' && opts.strategy !== 'lbvh') {
      throw new Error(`the WASM core builds 'median', 'sah-binned' and 'lbvh' trees, not '${opts.strategy}'`);
    }
    const n = triangleCountOf(mesh);
    const vertexCount = mesh.positions.length / 3;
    this.scene = null;
    // Scratch after the scene: records 32 + work stack 16 + median keys 8 B per triangle, plus the bins (binned,
    // median); LBVH: codes and indices twice, 16 B per triangle, plus its histogram.
    const lbvh = opts.strategy === 'lbvh';
    const L = this.layoutMesh(
      mesh,
      n,
      lbvh ? 64 : 56,
      n > 0 ? 2 * n - 1 : 0,
      (lbvh ? this.ex.lbvhScratchBytes(n) - n * 16 : this.ex.binnedScratchBytes()) + 64,
    );
    const recs = L.end;
    const stack = align16(recs + n * 32);
    const scratch = align16(stack + (n + 1) * 16);
    const ex = this.ex;
    let nodeCount = 0;
    if (n > 0) {
      const bad = ex.prepareRecords(L.pos, L.idx, n, vertexCount, recs);
      if (bad >= 0) throw new RangeError(`index ${bad} (triangle ${(bad / 3) | 0}) is out of range`);
      ex.beginBuild(recs, L.nodes, stack);
      if (lbvh) {
        // Writes the leaf-order triangle indices itself (its records stay in triangle order).
        nodeCount = ex.buildLbvh(n, opts.maxLeafSize, scratch, L.prims);
      } else {
        nodeCount =
          opts.strategy === 'median'
            ? ex.buildMedian(n, opts.maxLeafSize, scratch)
            : ex.buildBinned(
                n,
                opts.maxLeafSize,
                opts.bins,
                opts.costTraversal,
                opts.costTriangle,
                scratch,
                this.simd ? 1 : 0,
              );
        ex.extractPrims(recs, n, L.prims);
      }
      // The leaf-order triangle copy is gathered on first trace (like the TS core's lazy leafTriangles).
    }
    // slice() copies straight into a fresh buffer: 0.4x the time of allocating one (zero-filled on first touch)
    // and then copying into it (17 vs 42 ms for the 871k dragon's 29 MiB).
    const buffer = this.memory.buffer.slice(L.nodes, L.nodes + nodeCount * 32);
    const bvh: BVH = {
      buffer,
      f32: new Float32Array(buffer),
      u32: new Uint32Array(buffer),
      nodeCount,
      primIndices: this.u32(L.prims, n).slice(),
      triangleCount: n,
      strategy: opts.strategy,
      maxLeafSize: opts.maxLeafSize,
      costTraversal: opts.costTraversal,
      costTriangle: opts.costTriangle,
      maxDepth: n > 0 ? ex.lastMaxDepth() : 0,
    };
    bvh.buildSahCost = ex.sahCostOf(L.nodes, nodeCount, opts.costTraversal, opts.costTriangle);
    if (opts.onProgress !== null) opts.onProgress(1);
    this.scene = {
      bvh,
      pos: L.pos,
      idx: L.idx,
      lidx: 0,
      aux: 0,
      map: 0,
      wide: 0,
      wideSrc: 0,
      wideCap: 0,
      wideCount: 0,
      wideStale: false,
      wideBoxesStale: false,
      auxStale: false,
      triReady: false,
      buffer,
      positions: mesh.positions,
      indices: mesh.indices,
      nodes: L.nodes,
      nodeCount,
      prims: L.prims,
      tri: L.tri,
      triCount: n,
      maxDepth: bvh.maxDepth ?? nodeCount,
      end: L.end,
    };
    return bvh;
  }

  /**
   * Makes (bvh, mesh) ready for batch queries without answering any: resident in linear memory, its leaf-order
   * triangles gathered and its traversal entries laid out (binary and four-wide). The first query of a tree does
   * this anyway; calling it first keeps that one-time cost out of a timed query (bvhlab bench does).
   */
  prepareQueries(bvh: BVH, mesh: Mesh | null): void {
    const s = this.useScene(bvh, mesh);
    this.prepareTraversal(s, true);
  }

  /**
   * Makes (bvh, mesh) the resident scene, uploading it unless it already is. mesh null: the tree carries its
   * leaf-order triangles (bvh.leafTriangles, as in the worker, whose mesh went to the page), and a resident scene of
   * this very tree is used as it is.
   */
  private useScene(bvh: BVH, mesh: Mesh | null): Scene {
    const s = this.scene;
    if (
      s !== null &&
      s.bvh === bvh &&
      s.buffer === bvh.buffer &&
      (mesh === null || (s.positions === mesh.positions && s.indices === mesh.indices)) &&
      s.nodeCount === bvh.nodeCount
    ) {
      if (!s.triReady) {
        this.ex.gatherTriangles(s.pos, s.idx, s.prims, s.triCount, s.tri);
        s.triReady = true;
      }
      return s;
    }
    this.scene = null;
    const n = bvh.primIndices.length;
    if (mesh !== null && bvh.nodeCount > 0 && n !== triangleCountOf(mesh)) {
      throw new RangeError(`tree has ${n} triangles but the mesh has ${triangleCountOf(mesh)}`);
    }
    const haveTris = bvh.leafTriangles !== undefined && bvh.leafTriangles.length === 9 * n;
    if (!haveTris && mesh === null) {
      throw new Error('a query without the mesh needs the tree to carry its leaf-order triangles (bvh.leafTriangles)');
    }
    const L = haveTris ? this.layoutTree(n, bvh.nodeCount) : this.layoutMesh(mesh as Mesh, n, 0, bvh.nodeCount);
    new Uint8Array(this.memory.buffer, L.nodes, bvh.nodeCount * 32).set(
      new Uint8Array(bvh.buffer, bvh.f32.byteOffset, bvh.nodeCount * 32),
    );
    this.u32(L.prims, n).set(bvh.primIndices);
    if (haveTris) this.f32(L.tri, 9 * n).set(bvh.leafTriangles as Float32Array);
    else this.ex.gatherTriangles(L.pos, L.idx, L.prims, n, L.tri);
    const scene = this.residentScene(bvh, mesh, L, n);
    this.scene = scene;
    return scene;
  }

  /** The record of a tree made resident in linear memory at layout L (its nodes and prims already copied there). */
  private residentScene(
    bvh: BVH,
    mesh: Mesh | null,
    L: { pos: number; idx: number; prims: number; nodes: number; tri: number; end: number },
    n: number,
  ): Scene {
    return {
      bvh,
      pos: L.pos,
      idx: L.idx,
      lidx: 0,
      aux: 0,
      map: 0,
      wide: 0,
      wideSrc: 0,
      wideCap: 0,
      wideCount: 0,
      wideStale: false,
      wideBoxesStale: false,
      auxStale: false,
      triReady: true,
      buffer: bvh.buffer,
      positions: mesh !== null ? mesh.positions : null,
      indices: mesh !== null ? mesh.indices : null,
      nodes: L.nodes,
      nodeCount: bvh.nodeCount,
      prims: L.prims,
      tri: L.tri,
      triCount: n,
      // A tree without its depth (made elsewhere) gets it measured: the traversal stacks are sized by it.
      maxDepth: bvh.maxDepth !== undefined && bvh.maxDepth >= 0 ? bvh.maxDepth : computeMetrics(bvh).maxDepth,
      end: L.end,
    };
  }

  /** Scene layout without the mesh (the tree carries its leaf-order triangles). */
  private layoutTree(
    n: number,
    nodeCount: number,
  ): { pos: number; idx: number; prims: number; nodes: number; tri: number; end: number } {
    const prims = this.base;
    const nodes = align16(prims + n * 4);
    const tri = align16(nodes + nodeCount * 32);
    const end = align16(tri + n * 36);
    this.reserve(end + 4096);
    return { pos: 0, idx: 0, prims, nodes, tri, end };
  }

  /**
   * Closest hits of a batch: rays = 6 f64 per ray (origin, direction), as traceClosestBatch of the TS core. outT gets
   * the f64 distance (Infinity on a miss), outPrim the input triangle index (-1 on a miss). Returns the number of hits.
   */
  traceClosest(
    bvh: BVH,
    mesh: Mesh,
    rays: Float64Array,
    outT: Float64Array,
    outPrim: Int32Array,
    options?: WasmTraceOptions,
  ): number {
    const count = (rays.length / 6) | 0;
    if (outT.length < count || outPrim.length < count)
      throw new RangeError(`output arrays hold fewer than ${count} rays`);
    const s = this.useScene(bvh, mesh);
    this.prepareTraversal(s, options?.counters == null);
    const test = options?.triangle === 'moller' ? 1 : 0;
    const tMin = options?.tMin ?? 0;
    const tMax = options?.tMax ?? Infinity;
    const chunk = Math.min(RAY_CHUNK, Math.max(count, 1));
    const raysPtr = s.end;
    const tPtr = align16(raysPtr + chunk * RAY_BYTES);
    const primPtr = align16(tPtr + chunk * 8);
    const stackPtr = align16(primPtr + chunk * 4);
    this.reserve(stackPtr + batchStackBytes(s.maxDepth));
    const counters = options?.counters ?? null;
    const scale = sceneScale(bvh);
    const ex = this.ex;
    const kernel = counters !== null ? ex.traceClosestCounted : ex.traceClosest;
    const interleaved = this.inFlight(s, counters !== null, rays, count, stackPtr);
    if (counters !== null) ex.counter(3);
    let hits = 0;
    for (let r0 = 0; r0 < count; r0 += chunk) {
      const m = Math.min(chunk, count - r0);
      this.f64(raysPtr, m * 6).set(rays.subarray(r0 * 6, (r0 + m) * 6));
      if (interleaved) this.traceInFlight(s, raysPtr, m, tPtr, primPtr, stackPtr, test, tMin, tMax, scale, 0);
      else kernel(s.nodes, s.nodeCount, s.prims, s.tri, raysPtr, m, tPtr, primPtr, stackPtr, test, tMin, tMax, scale);
      outT.set(this.f64(tPtr, m), r0);
      const p = new Int32Array(this.memory.buffer, primPtr, m);
      outPrim.set(p, r0);
      for (let i = 0; i < m; i++) if (p[i] >= 0) hits++;
    }
    if (counters !== null) this.addCounters(counters);
    return hits;
  }

  private addCounters(c: WasmCounters): void {
    c.boxTests += this.ex.counter(0);
    c.triangleTests += this.ex.counter(1);
    c.nodesVisited += this.ex.counter(2);
  }

  /** Any hit within [tMin, tMax] per ray: outHit[r] = 1 or 0. Returns the number of rays that hit. */
  traceAny(bvh: BVH, mesh: Mesh, rays: Float64Array, outHit: Uint8Array, options?: WasmTraceOptions): number {
    const count = (rays.length / 6) | 0;
    if (outHit.length < count) throw new RangeError(`output array holds fewer than ${count} rays`);
    const s = this.useScene(bvh, mesh);
    this.prepareTraversal(s, options?.counters == null);
    const test = options?.triangle === 'moller' ? 1 : 0;
    const tMin = options?.tMin ?? 0;
    const tMax = options?.tMax ?? Infinity;
    const chunk = Math.min(RAY_CHUNK, Math.max(count, 1));
    const raysPtr = s.end;
    const hitPtr = align16(raysPtr + chunk * RAY_BYTES);
    const stackPtr = align16(hitPtr + chunk);
    this.reserve(stackPtr + batchStackBytes(s.maxDepth));
    const counters = options?.counters ?? null;
    const scale = sceneScale(bvh);
    const ex = this.ex;
    const kernel = counters !== null ? ex.traceAnyCounted : ex.traceAny;
    const interleaved = this.inFlight(s, counters !== null, rays, count, stackPtr);
    if (counters !== null) ex.counter(3);
    let hits = 0;
    for (let r0 = 0; r0 < count; r0 += chunk) {
      const m = Math.min(chunk, count - r0);
      this.f64(raysPtr, m * 6).set(rays.subarray(r0 * 6, (r0 + m) * 6));
      if (interleaved) this.traceInFlight(s, raysPtr, m, hitPtr, 0, stackPtr, test, tMin, tMax, scale, 1);
      else kernel(s.nodes, s.nodeCount, s.prims, s.tri, raysPtr, m, hitPtr, stackPtr, test, tMin, tMax, scale);
      const h = new Uint8Array(this.memory.buffer, hitPtr, m);
      outHit.set(h, r0);
      for (let i = 0; i < m; i++) hits += h[i];
    }
    if (counters !== null) this.addCounters(counters);
    return hits;
  }

  /**
   * Exact per-ray queries: `rays` holds 8 doubles per ray (origin, direction, tMin, tMax), never rounded to f32.
   * Fills `out` (see RayAnswers) with what the TS core's closestHit (or anyHit, options.anyHit) answers for each ray,
   * counters included, bit for bit. mesh may be null when the tree carries its leafTriangles. Returns the hits.
   */
  traceRays(bvh: BVH, mesh: Mesh | null, rays: Float64Array, out: RayAnswers, options?: WasmRayOptions): number {
    const count = (rays.length / RAY64_FLOATS) | 0;
    if (out.t.length < count || out.prim.length < count || out.u.length < count || out.v.length < count) {
      throw new RangeError(`output arrays hold fewer than ${count} rays`);
    }
    if (out.boxTests.length < count || out.triangleTests.length < count || out.nodesVisited.length < count) {
      throw new RangeError(`counter arrays hold fewer than ${count} rays`);
    }
    const s = this.useScene(bvh, mesh);
    this.prepareTraversal(s);
    const test = options?.triangle === 'moller' ? 1 : 0;
    const anyHit = options?.anyHit === true ? 1 : 0;
    const chunk = Math.min(RAY_CHUNK, Math.max(count, 1));
    // Chunk layout: rays 64 B, then t, u, v (8 B each), prim, box, tri, nodes (4 B each) per ray.
    const raysPtr = align16(s.end);
    const tPtr = align16(raysPtr + chunk * 64);
    const uPtr = align16(tPtr + chunk * 8);
    const vPtr = align16(uPtr + chunk * 8);
    const primPtr = align16(vPtr + chunk * 8);
    const boxPtr = align16(primPtr + chunk * 4);
    const triPtr = align16(boxPtr + chunk * 4);
    const nodesPtr = align16(triPtr + chunk * 4);
    const stackPtr = align16(nodesPtr + chunk * 4);
    this.reserve(stackPtr + (s.maxDepth + 2) * 16);
    const scale = sceneScale(bvh);
    const buf = this.memory.buffer;
    let hits = 0;
    for (let r0 = 0; r0 < count; r0 += chunk) {
      const m = Math.min(chunk, count - r0);
      new Float64Array(buf, raysPtr, m * RAY64_FLOATS).set(rays.subarray(r0 * RAY64_FLOATS, (r0 + m) * RAY64_FLOATS));
      hits += this.ex.traceRays(
        s.nodes,
        s.nodeCount,
        s.prims,
        s.tri,
        raysPtr,
        m,
        tPtr,
        primPtr,
        uPtr,
        vPtr,
        boxPtr,
        triPtr,
        nodesPtr,
        stackPtr,
        test,
        anyHit,
        scale,
      );
      out.t.set(new Float64Array(buf, tPtr, m), r0);
      out.u.set(new Float64Array(buf, uPtr, m), r0);
      out.v.set(new Float64Array(buf, vPtr, m), r0);
      out.prim.set(new Int32Array(buf, primPtr, m), r0);
      out.boxTests.set(new Uint32Array(buf, boxPtr, m), r0);
      out.triangleTests.set(new Uint32Array(buf, triPtr, m), r0);
      out.nodesVisited.set(new Uint32Array(buf, nodesPtr, m), r0);
    }
    return hits;
  }

  /**
   * The single-ray region after scene `s` (set up once per scene layout, so a query creates no views):
   *   +0 ray (8 f64) | +64 t, +72 u, +80 v (f64) | +88 prim, +92 box, +96 tri, +100 nodes (32-bit) | +112 stack.
   */
  private oneRegion(s: Scene): OneRay {
    const o = this.one;
    if (o !== null && o.scene === s && o.end === s.end && o.f64.buffer === this.memory.buffer) return o;
    const ptr = align16(s.end);
    this.reserve(ptr + 112 + (s.maxDepth + 2) * 16);
    const buf = this.memory.buffer;
    const made: OneRay = {
      scene: s,
      end: s.end,
      ptr,
      f64: new Float64Array(buf, ptr, 11),
      i32: new Int32Array(buf, ptr + 88, 4),
    };
    this.one = made;
    return made;
  }

  /** One ray through the traceRays kernel; the answer is left in the single-ray region (returned). */
  private traceOne(bvh: BVH, mesh: Mesh | null, ray: Ray, options: WasmQueryOptions | undefined, any: boolean): OneRay {
    const s = this.useScene(bvh, mesh);
    this.prepareTraversal(s);
    const o = this.oneRegion(s);
    const r = o.f64;
    r[0] = ray.ox;
    r[1] = ray.oy;
    r[2] = ray.oz;
    r[3] = ray.dx;
    r[4] = ray.dy;
    r[5] = ray.dz;
    r[6] = ray.tMin;
    r[7] = ray.tMax;
    const p = o.ptr;
    const test = options?.triangle === 'moller' ? 1 : 0;
    this.ex.traceRays(
      s.nodes,
      s.nodeCount,
      s.prims,
      s.tri,
      p,
      1,
      p + 64,
      p + 88,
      p + 72,
      p + 80,
      p + 92,
      p + 96,
      p + 100,
      p + 112,
      test,
      any ? 1 : 0,
      sceneScale(bvh),
    );
    const c = options?.counters;
    if (c !== null && c !== undefined) {
      // Counts are small non-negative integers: the i32 view reads the u32 words unchanged.
      c.boxTests += o.i32[1];
      c.triangleTests += o.i32[2];
      c.nodesVisited += o.i32[3];
    }
    return o;
  }

  /**
   * Closest hit of one ray, in WASM: the same contract and the same answer (t, prim, u, v and counters) as the TS
   * core's closestHit. mesh may be null when the tree carries its leafTriangles.
   */
  closestHit(bvh: BVH, mesh: Mesh | null, ray: Ray, hit: Hit, options?: WasmQueryOptions): boolean {
    const o = this.traceOne(bvh, mesh, ray, options, false);
    hit.t = o.f64[8];
    hit.u = o.f64[9];
    hit.v = o.f64[10];
    hit.prim = o.i32[0];
    return hit.prim >= 0;
  }

  /** Any hit of one ray within [tMin, tMax], in WASM (same answer and counters as the TS core's anyHit). */
  anyHit(bvh: BVH, mesh: Mesh | null, ray: Ray, options?: WasmQueryOptions): boolean {
    return this.traceOne(bvh, mesh, ray, options, true).i32[0] >= 0;
  }

  /**
   * The per-pixel cost heatmap of src/core/heatmap.ts computed in WASM: the camera rays are generated inside WASM
   * (the same f64 expressions, so the same rays), one call per chunk of rows; same HeatmapResult, counts and totals
   * as computeHeatmap. mesh may be null when the tree carries its leafTriangles.
   */
  heatmap(
    bvh: BVH,
    mesh: Mesh | null,
    req: HeatmapRequest,
    onProgress?: (fraction: number) => void,
    triangle: TriangleTest = 'watertight',
  ): HeatmapResult {
    checkHeatmapRequest(req);
    const { width: w, height: h } = req;
    const boxTests = new Uint32Array(w * h);
    const triangleTests = new Uint32Array(w * h);
    const hitMask = new Uint8Array(w * h);
    const s = this.useScene(bvh, mesh);
    this.prepareTraversal(s);
    const rowsPerCall = Math.max(1, Math.min(h, Math.floor(HEATMAP_CHUNK_PIXELS / w)));
    const px = rowsPerCall * w;
    const camPtr = align16(s.end);
    const boxPtr = align16(camPtr + 15 * 8);
    const triPtr = align16(boxPtr + px * 4);
    const hitPtr = align16(triPtr + px * 4);
    const stackPtr = align16(hitPtr + px);
    this.reserve(stackPtr + (s.maxDepth + 2) * 16);
    const buf = this.memory.buffer;
    const cam = new Float64Array(buf, camPtr, 15);
    cam.set(req.origin, 0);
    cam.set(req.corners, 3);
    const test = triangle === 'moller' ? 1 : 0;
    const scale = sceneScale(bvh);
    let hits = 0;
    for (let j0 = 0; j0 < h; j0 += rowsPerCall) {
      const rows = Math.min(rowsPerCall, h - j0);
      const m = rows * w;
      hits += this.ex.heatmapRows(
        s.nodes,
        s.nodeCount,
        s.prims,
        s.tri,
        stackPtr,
        test,
        scale,
        camPtr,
        w,
        h,
        j0,
        rows,
        boxPtr,
        triPtr,
        hitPtr,
      );
      boxTests.set(new Uint32Array(buf, boxPtr, m), j0 * w);
      triangleTests.set(new Uint32Array(buf, triPtr, m), j0 * w);
      hitMask.set(new Uint8Array(buf, hitPtr, m), j0 * w);
      if (onProgress) onProgress((j0 + rows) / h);
    }
    let sumBox = 0;
    let sumTri = 0;
    for (let k = 0; k < w * h; k++) {
      sumBox += boxTests[k];
      sumTri += triangleTests[k];
    }
    return {
      width: w,
      height: h,
      boxTests,
      triangleTests,
      hit: hitMask,
      totals: { rays: w * h, hits, boxTests: sumBox, triangleTests: sumTri, triangles: bvh.triangleCount },
    };
  }

  /**
   * Refit after the vertices moved (same triangles): recomputes every box in WASM and writes the boxes and the
   * leaf-order triangles back into `bvh` in place, like refit() of the TypeScript core.
   */
  refit(bvh: BVH, mesh: Mesh): RefitResult {
    const n = bvh.triangleCount;
    if (triangleCountOf(mesh) !== n) {
      throw new RangeError(`refit needs the same triangles: tree has ${n}, mesh ${triangleCountOf(mesh)}`);
    }
    const ex = this.ex;
    const s = this.scene;
    let scene: Scene;
    if (
      s !== null &&
      s.bvh === bvh &&
      s.buffer === bvh.buffer &&
      s.nodeCount === bvh.nodeCount &&
      s.pos !== 0 &&
      s.indices === mesh.indices &&
      s.positions !== null &&
      s.positions.length === mesh.positions.length
    ) {
      // Resident tree (the usual animation loop): only the positions travel. Indices were validated and copied
      // when the tree was built or uploaded; the positions are checked for NaN/Infinity here, in WASM.
      scene = s;
      this.f32(s.pos, mesh.positions.length).set(mesh.positions);
      if (ex.firstNonFinite(s.pos, mesh.positions.length) >= 0) {
        this.scene = null;
        validateMesh(mesh); // throws the TS core's MeshError naming the vertex
      }
      scene.positions = mesh.positions;
    } else {
      validateMesh(mesh);
      this.scene = null;
      const L = this.layoutMesh(mesh, n, 0, bvh.nodeCount);
      new Uint8Array(this.memory.buffer, L.nodes, bvh.nodeCount * 32).set(
        new Uint8Array(bvh.buffer, bvh.f32.byteOffset, bvh.nodeCount * 32),
      );
      this.u32(L.prims, n).set(bvh.primIndices);
      scene = this.residentScene(bvh, mesh, L, n);
    }
    if (scene.lidx === 0) {
      // First refit of this scene: keep leaf-order vertex indices resident (12 B/triangle) for the next ones.
      const lidx = scene.end;
      this.reserve(lidx + n * 12 + 4096);
      ex.leafVertexIndices(scene.idx, scene.prims, n, lidx);
      scene.lidx = lidx;
      scene.end = align16(lidx + n * 12);
    }
    const clock = this.profileClock;
    const t0 = clock !== null ? clock() : 0;
    ex.refitFromLeafIndices(scene.nodes, scene.nodeCount, scene.pos, scene.lidx, scene.tri);
    this.lastRefitKernelMs = clock !== null ? clock() - t0 : 0;
    // The traversal entries copy the boxes; like the TS core's child pairs after its refit, they are brought up to
    // date by the next query that uses them (prepareTraversal): the binary entries for any query, the four-wide
    // ones (same shape: still a valid collapse of the same tree) for the next uncounted batch.
    if (scene.aux !== 0) scene.auxStale = true;
    if (scene.wideCount > 0) scene.wideBoxesStale = true;
    scene.triReady = true;
    new Uint8Array(bvh.buffer, bvh.f32.byteOffset, bvh.nodeCount * 32).set(
      new Uint8Array(this.memory.buffer, scene.nodes, bvh.nodeCount * 32),
    );
    // The boxes changed in place: the TS core's batch traversal must not reuse its copy of them.
    invalidateTraversalCache(bvh);
    // The leaf-order triangle copy lives in WASM memory; a JS copy is refreshed only when the tree carries one
    // (the TS core gathers it on first use otherwise), which keeps refit free of a 36 B/triangle copy-out.
    if (bvh.leafTriangles !== undefined && bvh.leafTriangles.length === 9 * n) {
      bvh.leafTriangles.set(this.f32(scene.tri, 9 * n));
    } else bvh.leafTriangles = undefined;
    this.scene = scene;
    const cost = ex.sahCostOf(scene.nodes, scene.nodeCount, bvh.costTraversal, bvh.costTriangle);
    const buildCost = bvh.buildSahCost ?? cost;
    return { sahCost: cost, buildSahCost: buildCost, qualityRatio: buildCost > 0 ? cost / buildCost : 1 };
  }
}

/** Loads the module and returns a ready core. */
export async function createWasmCore(options?: LoadOptions): Promise<WasmCore> {
  const { exports, memory } = await loadWasm(options);
  return new WasmCore(exports, memory);
}
