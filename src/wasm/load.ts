/**
 * Loads and instantiates the WASM core (src/wasm/build/bvh.wasm, compiled from src/wasm/assembly/ by
 * ensure-built.mjs). Works in Node (reads the file with fs; builds it first when missing, e.g. a fresh
 * clone before `npm ci` ran) and in the browser or a worker (fetch of the URL Vite emits for the asset).
 *
 * The module imports its memory (env.memory) so the glue can cap the maximum size (maxMemoryMiB): the
 * out-of-memory error path is then testable with a small cap.
 *
 * Cold start: the browser compiles while the bytes download (WebAssembly.compileStreaming), and the compiled module
 * is kept for the process or worker, so a second engine (a worker restart, tests) instantiates without compiling
 * again. compileModule() can be called early (the worker does, before the mesh arrives) to start that work.
 */

/** A closest-hit batch kernel: rays in (6 f64 each), t (f64) and triangle index out, all by pointer. */
type ClosestKernel = (
  nodes: number,
  nodeCount: number,
  prims: number,
  tri: number,
  rays: number,
  rayCount: number,
  outT: number,
  outPrim: number,
  stack: number,
  test: number,
  tMin: number,
  tMax: number,
  sceneScale: number,
) => void;
/** An any-hit batch kernel: like ClosestKernel, with one hit flag out per ray. */
type AnyKernel = (
  nodes: number,
  nodeCount: number,
  prims: number,
  tri: number,
  rays: number,
  rayCount: number,
  outHit: number,
  stack: number,
  test: number,
  tMin: number,
  tMax: number,
  sceneScale: number,
) => void;

/** Raw exports of bvh.wasm. Pointers are byte offsets into `memory`. */
export interface WasmExports {
  heapBase(): number;
  ensureMemory(bytes: number): number;
  prepareRecords(pos: number, idx: number, n: number, vertexCount: number, recs: number): number;
  extractPrims(recs: number, n: number, prims: number): void;
  beginBuild(recs: number, nodes: number, stack: number): void;
  lastMaxDepth(): number;
  binnedScratchBytes(): number;
  buildMedian(n: number, maxLeaf: number, keys: number): number;
  /** LBVH build; writes the leaf-order triangle indices to prims. Scratch: lbvhScratchBytes(n). */
  buildLbvh(n: number, maxLeaf: number, scratch: number, prims: number): number;
  lbvhScratchBytes(n: number): number;
  buildBinned(
    n: number,
    maxLeaf: number,
    bins: number,
    costTraversal: number,
    costTriangle: number,
    scratch: number,
    simd: number,
  ): number;
  gatherTriangles(pos: number, idx: number, prims: number, triCount: number, tri: number): void;
  refitFromLeafIndices(nodes: number, nodeCount: number, pos: number, lidx: number, tri: number): void;
  leafVertexIndices(idx: number, prims: number, triCount: number, lidx: number): void;
  firstNonFinite(ptr: number, count: number): number;
  sahCostOf(nodes: number, nodeCount: number, costTraversal: number, costTriangle: number): number;
  traceClosest: ClosestKernel;
  traceClosestCounted: ClosestKernel;
  traceAny: AnyKernel;
  traceAnyCounted: AnyKernel;
  setSimdBoxes(on: number): void;
  setAux(ptr: number): void;
  buildAux(nodes: number, nodeCount: number, map: number, aux: number): number;
  setWide(ptr: number): void;
  interleavedStackBytes(maxDepth: number): number;
  traceInterleaved(
    nodes: number,
    nodeCount: number,
    prims: number,
    tri: number,
    rays: number,
    rayCount: number,
    outT: number,
    outPrim: number,
    stack: number,
    maxDepth: number,
    test: number,
    tMin: number,
    tMax: number,
    scale: number,
    anyHit: number,
  ): void;
  wideBound(inner: number): number;
  buildWide(nodes: number, nodeCount: number, wide: number, work: number, src: number): number;
  refreshWide(wide: number, src: number, count: number): void;
  /** 0 = box tests, 1 = triangle tests, 2 = nodes visited; 3 resets all three. */
  counter(i: number): number;
}

export interface LoadOptions {
  /** Bytes of bvh.wasm or a compiled module (skips the file/fetch). */
  source?: BufferSource | WebAssembly.Module;
  /** Cap on linear memory in MiB (default: whatever the engine allows, 4 GiB for wasm32). */
  maxMemoryMiB?: number;
}

export interface LoadedWasm {
  exports: WasmExports;
  memory: WebAssembly.Memory;
}

const WASM_URL = new URL('./build/bvh.wasm', import.meta.url);

function isNode(): boolean {
  return typeof process !== 'undefined' && typeof process.versions === 'object' && !!process.versions.node;
}

/** The compiled module, compiled once per process or worker. */
let compiled: Promise<WebAssembly.Module> | null = null;

/** Compiles bvh.wasm (streaming in the browser), once; later calls share the result. */
export function compileModule(): Promise<WebAssembly.Module> {
  if (!compiled) {
    compiled = compileFresh();
    // A failed compile (a network error) is not cached: the next call tries again.
    compiled.catch(() => (compiled = null));
  }
  return compiled;
}

async function compileFresh(): Promise<WebAssembly.Module> {
  if (!(isNode() && WASM_URL.protocol === 'file:') && typeof WebAssembly.compileStreaming === 'function') {
    const res = fetch(WASM_URL);
    try {
      // Compiles while the bytes arrive; needs the server to send application/wasm (Vite does).
      return await WebAssembly.compileStreaming(res);
    } catch (e) {
      const r = await res;
      if (!r.ok) throw new Error(`cannot load the WASM core from ${WASM_URL.href}: HTTP ${r.status}`);
      // A wrong MIME type (some static servers): compile the bytes instead. Any other error is real.
      if (!(e instanceof TypeError)) throw e;
      return WebAssembly.compile(await (await fetch(WASM_URL)).arrayBuffer());
    }
  }
  return WebAssembly.compile(await readWasmBytes());
}

async function readWasmBytes(): Promise<BufferSource> {
  if (isNode() && WASM_URL.protocol === 'file:') {
    // Hidden from the bundler: these imports only ever run under Node.
    const fs = await import(/* @vite-ignore */ 'node:fs/promises');
    const { fileURLToPath } = await import(/* @vite-ignore */ 'node:url');
    const path = fileURLToPath(WASM_URL);
    const ensureUrl = new URL('./ensure-built.mjs', import.meta.url).href;
    const { ensureWasmBuilt } = (await import(/* @vite-ignore */ ensureUrl)) as typeof import('./ensure-built.mjs');
    await ensureWasmBuilt();
    const buf = await fs.readFile(path);
    return new Uint8Array(buf.buffer, buf.byteOffset, buf.byteLength);
  }
  const res = await fetch(WASM_URL);
  if (!res.ok) throw new Error(`cannot load the WASM core from ${WASM_URL.href}: HTTP ${res.status}`);
  return res.arrayBuffer();
}

export async function loadWasm(options: LoadOptions = {}): Promise<LoadedWasm> {
  const maxPages = options.maxMemoryMiB !== undefined ? Math.max(2, Math.floor(options.maxMemoryMiB * 16)) : undefined;
  const memory = new WebAssembly.Memory(maxPages !== undefined ? { initial: 2, maximum: maxPages } : { initial: 2 });
  const src = options.source;
  const module =
    src === undefined
      ? await compileModule()
      : src instanceof WebAssembly.Module
        ? src
        : await WebAssembly.compile(src);
  const instance = await WebAssembly.instantiate(module, { env: { memory } });
  return { exports: instance.exports as unknown as WasmExports, memory };
}
