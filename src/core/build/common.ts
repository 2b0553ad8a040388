/**
 * Shared machinery of the builders: per-triangle bounds and centroids (f64), the node writer for the flat
 * depth-first format (format.ts), the explicit work stack (no recursion: 1M+ triangles never overflow the JS
 * stack), leaf writing (leaf primitives sorted by triangle index) and option resolution.
 *
 * Depth-first emission with an explicit stack: a node gets its index when it is popped. An inner node pushes its
 * right child first and its left child last, so the left child is popped next and lands at index i + 1; when the
 * right child is popped later, it patches its parent's link word with its own index.
 */
import { MAX_LEAF_COUNT, NODE_WORDS, W_LINK, writeInner, writeLeaf } from '../format';
import type { BuildOptions, BuildRecorder, BVH, Mesh, Strategy } from '../types';

/**
 * Per-triangle bounds: 6 f32 per triangle (minX, minY, minZ, maxX, maxY, maxZ), the exact min/max of its vertices.
 * Centroids are not stored: every builder computes centroid = 0.5 * (min + max) in f64 on the fly (exact).
 */
export interface PrimData {
  n: number;
  bounds: Float32Array;
}

export interface ResolvedOptions {
  strategy: Strategy;
  bins: number;
  maxLeafSize: number;
  costTraversal: number;
  costTriangle: number;
  onProgress: ((fraction: number) => void) | null;
  recorder: BuildRecorder | null;
  coincidentFallback: boolean;
}

/**
 * Default sah-binned bin count. Measured on the 871k dragon (SAH cost, C_trav = C_tri = 1): 8 bins 49.91, 12 49.38,
 * 16 49.10, 24 48.96, 32 48.77; build time differed by less than the machine's noise, most of it being the binning
 * pass whose cost does not depend on the bin count. 16 is within 0.7% of 32.
 */
export const DEFAULT_BINS = 16;
export const DEFAULT_MAX_LEAF_SIZE = 4;

export function resolveOptions(options: BuildOptions | undefined): ResolvedOptions {
  const o = options ?? {};
  const strategy = o.strategy ?? 'sah-binned';
  if (strategy !== 'median' && strategy !== 'sah-sweep' && strategy !== 'sah-binned' && strategy !== 'lbvh') {
    throw new RangeError(`unknown BVH strategy '${String(strategy)}'`);
  }
  const bins = o.bins ?? DEFAULT_BINS;
  if (!Number.isInteger(bins) || bins < 2 || bins > 256)
    throw new RangeError(`bins must be an integer 2..256, got ${bins}`);
  const maxLeafSize = o.maxLeafSize ?? DEFAULT_MAX_LEAF_SIZE;
  if (!Number.isInteger(maxLeafSize) || maxLeafSize < 1 || maxLeafSize > MAX_LEAF_COUNT) {
    throw new RangeError(`maxLeafSize must be an integer >= 1, got ${maxLeafSize}`);
  }
  const costTraversal = o.costTraversal ?? 1;
  const costTriangle = o.costTriangle ?? 1;
  if (!(costTraversal >= 0 && costTraversal < Infinity)) throw new RangeError(`costTraversal must be finite and >= 0`);
  if (!(costTriangle > 0 && costTriangle < Infinity)) throw new RangeError(`costTriangle must be finite and > 0`);
  const coincidentFallback = o.coincidentFallback ?? true;
  if (!coincidentFallback && strategy !== 'median')
    throw new RangeError(`coincidentFallback: false is a variant of the median builder only, not '${strategy}'`);
  return {
    strategy,
    bins,
    maxLeafSize,
    costTraversal,
    costTriangle,
    onProgress: o.onProgress ?? null,
    recorder: o.recorder ?? null,
    coincidentFallback,
  };
}

// Grow-only scratch for the triangle bounds: fresh memory costs a page fault per 4 KiB on every build (measured
// ~55 ms CPU for the 21 MB of the 871k dragon on the shared machine). A PrimData lives only during one build.
let primBoundsScratch = new Float32Array(0);

/**
 * Triangle bounds (exact f32 min/max of the three vertices), in input order. The array is module-level scratch,
 * valid until the next build; sah-binned permutes it in place as its work bounds.
 */
export function computePrimData(mesh: Mesh): PrimData {
  const p = mesh.positions;
  const idx = mesh.indices;
  const n = idx ? idx.length / 3 : p.length / 9;
  if (primBoundsScratch.length < 6 * n) primBoundsScratch = new Float32Array(6 * n);
  const bounds = primBoundsScratch.subarray(0, 6 * n);
  if (idx) boundsIndexed(p, idx, n, bounds);
  else boundsSoup(p, n, bounds);
  return { n, bounds };
}

/**
 * Writes the bounds of triangle t (vertex offsets a, b, c) at 6t. Math.min / Math.max order -0 below +0, so the
 * result never depends on the vertex order (mirror rule); two-argument calls, which the JIT inlines.
 */
function boundsIndexed(p: Float32Array, idx: Uint32Array, n: number, out: Float32Array): void {
  for (let t = 0, o = 0; t < n; t++, o += 6) {
    const a = 3 * idx[3 * t];
    const b = 3 * idx[3 * t + 1];
    const c = 3 * idx[3 * t + 2];
    writeTriBounds(p, a, b, c, out, o);
  }
}

function boundsSoup(p: Float32Array, n: number, out: Float32Array): void {
  for (let t = 0, o = 0; t < n; t++, o += 6) writeTriBounds(p, 9 * t, 9 * t + 3, 9 * t + 6, out, o);
}

function writeTriBounds(p: Float32Array, a: number, b: number, c: number, out: Float32Array, o: number): void {
  let va = p[a];
  let vb = p[b];
  let vc = p[c];
  out[o] = Math.min(Math.min(va, vb), vc);
  out[o + 3] = Math.max(Math.max(va, vb), vc);
  va = p[a + 1];
  vb = p[b + 1];
  vc = p[c + 1];
  out[o + 1] = Math.min(Math.min(va, vb), vc);
  out[o + 4] = Math.max(Math.max(va, vb), vc);
  va = p[a + 2];
  vb = p[b + 2];
  vc = p[c + 2];
  out[o + 2] = Math.min(Math.min(va, vb), vc);
  out[o + 5] = Math.max(Math.max(va, vb), vc);
}

// ---- f32 outward rounding: a stored box never excludes a point it should contain ----
const roundScratchF = new Float32Array(1);
const roundScratchI = new Int32Array(roundScratchF.buffer);

function nextF32Toward(f: number, up: boolean): number {
  if (f === 0) return up ? 1.401298464324817e-45 : -1.401298464324817e-45;
  roundScratchF[0] = f;
  // For positive floats, incrementing the bit pattern moves away from zero; for negative ones, toward -infinity.
  if (f > 0 === up) roundScratchI[0]++;
  else roundScratchI[0]--;
  return roundScratchF[0];
}
/** Largest f32 <= x. */
export function f32Down(x: number): number {
  const f = Math.fround(x);
  return f <= x ? f : nextF32Toward(f, false);
}
/** Smallest f32 >= x. */
export function f32Up(x: number): number {
  const f = Math.fround(x);
  return f >= x ? f : nextF32Toward(f, true);
}

/** Writes a box (f64 values) into node `node`, rounded outward to f32. */
export function writeBounds(f32: Float32Array, node: number, b: ArrayLike<number>): void {
  const o = node * NODE_WORDS;
  f32[o] = f32Down(b[0]);
  f32[o + 1] = f32Down(b[1]);
  f32[o + 2] = f32Down(b[2]);
  f32[o + 3] = f32Up(b[3]);
  f32[o + 4] = f32Up(b[4]);
  f32[o + 5] = f32Up(b[5]);
}

/**
 * Scans the work bounds wb (6 f32 per slot, slots first .. first+count): node bounds into nb[0..6) and centroid
 * bounds into cb[0..6) (min xyz, max xyz).
 */
export function scanBounds(wb: Float32Array, first: number, count: number, nb: Float64Array, cb: Float64Array): void {
  let bx0 = Infinity,
    by0 = Infinity,
    bz0 = Infinity,
    bx1 = -Infinity,
    by1 = -Infinity,
    bz1 = -Infinity;
  let cx0 = Infinity,
    cy0 = Infinity,
    cz0 = Infinity,
    cx1 = -Infinity,
    cy1 = -Infinity,
    cz1 = -Infinity;
  const end = 6 * (first + count);
  for (let o = 6 * first; o < end; o += 6) {
    const x0 = wb[o];
    const y0 = wb[o + 1];
    const z0 = wb[o + 2];
    const x1 = wb[o + 3];
    const y1 = wb[o + 4];
    const z1 = wb[o + 5];
    bx0 = Math.min(bx0, x0);
    by0 = Math.min(by0, y0);
    bz0 = Math.min(bz0, z0);
    bx1 = Math.max(bx1, x1);
    by1 = Math.max(by1, y1);
    bz1 = Math.max(bz1, z1);
    const cx = 0.5 * (x0 + x1);
    const cy = 0.5 * (y0 + y1);
    const cz = 0.5 * (z0 + z1);
    cx0 = Math.min(cx0, cx);
    cx1 = Math.max(cx1, cx);
    cy0 = Math.min(cy0, cy);
    cy1 = Math.max(cy1, cy);
    cz0 = Math.min(cz0, cz);
    cz1 = Math.max(cz1, cz);
  }
  nb[0] = bx0;
  nb[1] = by0;
  nb[2] = bz0;
  nb[3] = bx1;
  nb[4] = by1;
  nb[5] = bz1;
  cb[0] = cx0;
  cb[1] = cy0;
  cb[2] = cz0;
  cb[3] = cx1;
  cb[4] = cy1;
  cb[5] = cz1;
}

/** Swaps slots i and j of the work arrays (triangle index and its 6 bounds). */
export function swapSlots(idx: Uint32Array, wb: Float32Array, i: number, j: number): void {
  const t = idx[i];
  idx[i] = idx[j];
  idx[j] = t;
  let a = 6 * i;
  let b = 6 * j;
  for (let k = 0; k < 6; k++, a++, b++) {
    const v = wb[a];
    wb[a] = wb[b];
    wb[b] = v;
  }
}

/** Half surface area of a box given as extents: dx*dy + dy*dz + dz*dx, evaluated left to right (mirror rule). */
export function halfArea(dx: number, dy: number, dz: number): number {
  return dx * dy + dy * dz + dz * dx;
}

/** Sorts idx[first .. first+count) ascending (leaf primitives are kept in triangle-index order). */
export function sortRange(idx: Uint32Array, first: number, count: number): void {
  if (count <= 24) {
    const end = first + count;
    for (let i = first + 1; i < end; i++) {
      const v = idx[i];
      let j = i - 1;
      while (j >= first && idx[j] > v) {
        idx[j + 1] = idx[j];
        j--;
      }
      idx[j + 1] = v;
    }
  } else {
    idx.subarray(first, first + count).sort();
  }
}

/**
 * Mutable build state shared by the builders: node storage (capacity 2n - 1), the work stack, leaf writing and
 * progress reporting.
 */
// Module-level scratch reused across builds (grow-only): fresh memory costs page faults on every build.
let nodeScratch = new ArrayBuffer(0);

export class BuildState {
  readonly buffer: ArrayBuffer;
  readonly f32: Float32Array;
  readonly u32: Uint32Array;
  nodeCount = 0;
  maxDepth = 0;
  readonly idx: Uint32Array;
  /** Work bounds: 6 f32 per slot, permuted in lockstep with idx so scans read memory sequentially. */
  readonly wb: Float32Array;
  readonly n: number;
  // Work stack: one entry per pending subtree.
  stFirst: Int32Array = new Int32Array(128);
  stCount: Int32Array = new Int32Array(128);
  stParent: Int32Array = new Int32Array(128);
  stDepth: Int32Array = new Int32Array(128);
  /** 12 f64 per entry: node bounds (min xyz, max xyz) then centroid bounds, for builders that carry them. */
  stBox: Float64Array = new Float64Array(128 * 12);
  sp = 0;
  private placed = 0;
  private nextReport: number;
  private readonly onProgress: ((fraction: number) => void) | null;

  /**
   * With `presorted` (a list the builder keeps, becoming primIndices) no work bounds are made; without it the
   * PrimData bounds become the work bounds (permuted in place: the caller must not need them in input order).
   */
  constructor(n: number, opts: ResolvedOptions, pd: PrimData, presorted?: Uint32Array) {
    this.n = n;
    const capacity = n > 0 ? 2 * n - 1 : 0;
    if (nodeScratch.byteLength < capacity * NODE_WORDS * 4) nodeScratch = new ArrayBuffer(capacity * NODE_WORDS * 4);
    this.buffer = nodeScratch;
    this.f32 = new Float32Array(this.buffer);
    this.u32 = new Uint32Array(this.buffer);
    if (presorted) {
      this.idx = presorted;
      this.wb = pd.bounds;
    } else {
      this.idx = new Uint32Array(n);
      for (let i = 0; i < n; i++) this.idx[i] = i;
      this.wb = pd.bounds;
    }
    this.onProgress = opts.onProgress;
    this.nextReport = Math.max(1, Math.ceil(n / 16));
  }

  /** Pushes a pending subtree; parent = node index of the parent (-1 for the root), the flag marks right children. */
  push(first: number, count: number, parent: number, depth: number): number {
    if (this.sp === this.stFirst.length) this.growStack();
    const s = this.sp++;
    this.stFirst[s] = first;
    this.stCount[s] = count;
    this.stParent[s] = parent;
    this.stDepth[s] = depth;
    return s;
  }

  private growStack(): void {
    const grow = (a: Int32Array): Int32Array<ArrayBuffer> => {
      const b = new Int32Array(a.length * 2);
      b.set(a);
      return b;
    };
    this.stFirst = grow(this.stFirst);
    this.stCount = grow(this.stCount);
    this.stParent = grow(this.stParent);
    this.stDepth = grow(this.stDepth);
    const box = new Float64Array(this.stBox.length * 2);
    box.set(this.stBox);
    this.stBox = box;
  }

  /**
   * Allocates the node for a popped subtree; a right child (parent >= 0 and not parent + 1) patches its parent's link.
   */
  allocNode(parent: number, depth: number): number {
    const node = this.nodeCount++;
    if (parent >= 0 && node !== parent + 1) this.u32[parent * NODE_WORDS + W_LINK] = node;
    if (depth > this.maxDepth) this.maxDepth = depth;
    return node;
  }

  /** Makes `node` a leaf over idx[first .. first+count), primitives sorted by triangle index. */
  makeLeaf(node: number, first: number, count: number): void {
    if (count > 1) sortRange(this.idx, first, count);
    writeLeaf(this.u32, node, first, count);
    if (this.onProgress !== null) {
      this.placed += count;
      if (this.placed >= this.nextReport) {
        this.nextReport += Math.max(1, Math.ceil(this.n / 16));
        this.onProgress(this.placed / this.n);
      }
    }
  }

  /** Marks `node` inner with split axis; the link is patched when its right child is allocated. */
  makeInner(node: number, axis: number): void {
    writeInner(this.u32, node, 0, axis);
  }

  finish(opts: ResolvedOptions): BVH {
    const bytes = this.nodeCount * NODE_WORDS * 4;
    const buffer = this.buffer.slice(0, bytes);
    const bvh: BVH = {
      buffer,
      f32: new Float32Array(buffer),
      u32: new Uint32Array(buffer),
      nodeCount: this.nodeCount,
      primIndices: this.idx,
      triangleCount: this.n,
      strategy: opts.strategy,
      maxLeafSize: opts.maxLeafSize,
      costTraversal: opts.costTraversal,
      costTriangle: opts.costTriangle,
      maxDepth: this.maxDepth,
    };
    if (this.onProgress !== null) this.onProgress(1);
    return bvh;
  }
}

/** Copies each primitive's three vertices in leaf order (9 f32 per primitive) into `out`. */
export function gatherLeafTriangles(mesh: Mesh, primIndices: Uint32Array, out: Float32Array): Float32Array {
  const p = mesh.positions;
  const ix = mesh.indices;
  const n = primIndices.length;
  for (let k = 0; k < n; k++) {
    const t = primIndices[k];
    const o = 9 * k;
    const a = ix ? 3 * ix[3 * t] : 9 * t;
    const b = ix ? 3 * ix[3 * t + 1] : 9 * t + 3;
    const c = ix ? 3 * ix[3 * t + 2] : 9 * t + 6;
    out[o] = p[a];
    out[o + 1] = p[a + 1];
    out[o + 2] = p[a + 2];
    out[o + 3] = p[b];
    out[o + 4] = p[b + 1];
    out[o + 5] = p[b + 2];
    out[o + 6] = p[c];
    out[o + 7] = p[c + 1];
    out[o + 8] = p[c + 2];
  }
  return out;
}

/** An empty tree (0 nodes) for an empty mesh. */
export function emptyBVH(opts: ResolvedOptions): BVH {
  const buffer = new ArrayBuffer(0);
  return {
    buffer,
    f32: new Float32Array(buffer),
    u32: new Uint32Array(buffer),
    nodeCount: 0,
    primIndices: new Uint32Array(0),
    triangleCount: 0,
    strategy: opts.strategy,
    maxLeafSize: opts.maxLeafSize,
    costTraversal: opts.costTraversal,
    costTriangle: opts.costTriangle,
    buildSahCost: 0,
    maxDepth: 0,
  };
}

let idScratch = new Uint32Array(0);

/**
 * Object median by triangle index (the fallback when all centroids coincide): moves the floor(count/2) smallest
 * triangle indices of slots first .. first+count to the front (with their bounds) and returns that count.
 */
export function splitByIndexMedian(idx: Uint32Array, wb: Float32Array, first: number, count: number): number {
  if (idScratch.length < count) idScratch = new Uint32Array(Math.max(count, 2 * idScratch.length));
  const sc = idScratch.subarray(0, count);
  sc.set(idx.subarray(first, first + count));
  sc.sort();
  const half = count >> 1;
  const threshold = sc[half];
  let i = first;
  let j = first + count - 1;
  while (i <= j) {
    if (idx[i] < threshold) i++;
    else swapSlots(idx, wb, i, j--);
  }
  return half;
}
