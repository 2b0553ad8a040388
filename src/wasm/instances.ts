/**
 * The two-level BVH in WASM (glue of src/wasm/assembly/instances.ts): TLAS rebuilds over the instances' world boxes
 * with the WASM builders, and closest / any hits through the instances, giving the TS core's answers and counters
 * (src/core/instances.ts, src/core/query/instances.ts) bit for bit.
 *
 * It runs in its own instance of the WASM module (own linear memory), so it never disturbs the resident scene of
 * WasmCore (wasm-core.ts): every BLAS stays resident at once, which a moving scene needs (only the TLAS changes per
 * frame). Layout from heapBase: BLASes (nodes 32 B/node, prims 4 B/tri, leaf-order triangles 36 B/tri) and their
 * table (32 B each) | instances: transforms and inverses (96 B each), BLAS ids (4 B), TLAS nodes and prims |
 * transient: build records and scratch, or rays, answers and the two traversal stacks.
 */
import { gatherLeafTriangles, resolveOptions } from '../core/build/common';
import {
  checkTransformCount,
  inverseTransforms,
  TRANSFORM_FLOATS,
  tlasBuilderTS,
  transformError,
  type Blas,
  type InstanceScene,
  type TlasBuilder,
} from '../core/instances';
import { computeMetrics } from '../core/metrics';
import type { InstanceCounters, InstanceHit } from '../core/query/instances';
import { sceneScale, type Ray } from '../core/query/traverse';
import type { BVH, TriangleTest } from '../core/types';
import { loadWasm, type LoadOptions, type WasmExports } from './load';

interface InstanceExports {
  instanceRecords(xf: number, blasOf: number, blasTable: number, n: number, recs: number): void;
  invertTransforms(xf: number, inv: number, n: number): number;
  traceInstances(
    tlas: number,
    tlasCount: number,
    tlasPrims: number,
    inv: number,
    blasOf: number,
    blasTable: number,
    rays: number,
    rayCount: number,
    out: number,
    stack: number,
    blasStack: number,
    test: number,
    anyHit: number,
    tlasScale: number,
  ): number;
}

/** Per-ray answers of traceRays: the InstanceHit fields and that ray's own counters. */
export interface InstanceRayAnswers {
  t: Float64Array;
  u: Float64Array;
  v: Float64Array;
  prim: Int32Array;
  instance: Int32Array;
  boxTests: Uint32Array;
  triangleTests: Uint32Array;
  nodesVisited: Uint32Array;
  instanceTests: Uint32Array;
}

export function createInstanceRayAnswers(n: number): InstanceRayAnswers {
  return {
    t: new Float64Array(n),
    u: new Float64Array(n),
    v: new Float64Array(n),
    prim: new Int32Array(n),
    instance: new Int32Array(n),
    boxTests: new Uint32Array(n),
    triangleTests: new Uint32Array(n),
    nodesVisited: new Uint32Array(n),
    instanceTests: new Uint32Array(n),
  };
}

const OUT_BYTES = 48;
const RAY_BYTES = 64;
const RAY_CHUNK = 1 << 14;
const MIB = 1024 * 1024;
const align16 = (x: number): number => (x + 15) & ~15;

interface ResidentBlases {
  blases: Blas[];
  buffers: ArrayBuffer[];
  table: number;
  maxDepth: number;
  end: number;
}
interface ResidentInstances {
  scene: InstanceScene;
  tlas: BVH;
  inv: number;
  blasOf: number;
  nodes: number;
  prims: number;
  end: number;
}

export class WasmInstances {
  private readonly ex: WasmExports & InstanceExports;
  private readonly memory: WebAssembly.Memory;
  private readonly base: number;
  private blasRes: ResidentBlases | null = null;
  private instRes: ResidentInstances | null = null;
  /**
   * The TLAS builder to hand to createInstanceScene / setInstanceTransforms (src/core/instances.ts); new transforms
   * are checked and inverted here too (setTransforms), in WASM.
   */
  readonly builder: TlasBuilder = Object.assign((scene: InstanceScene) => this.buildTlas(scene), {
    setTransforms: (scene: InstanceScene, transforms: ArrayLike<number>) => this.setTransforms(scene, transforms),
  });

  constructor(ex: WasmExports, memory: WebAssembly.Memory) {
    this.ex = ex as WasmExports & InstanceExports;
    this.memory = memory;
    this.base = ex.heapBase();
  }

  /** Bytes of linear memory held. */
  get memoryBytes(): number {
    return this.memory.buffer.byteLength;
  }

  private reserve(end: number): void {
    if (this.ex.ensureMemory(end) < 0) {
      this.blasRes = null;
      this.instRes = null;
      throw new Error(`instance scene too large for WASM memory: needs ${Math.ceil(end / MIB)} MiB`);
    }
  }

  /** Makes the scene's BLASes resident (once per BLAS list; the same trees are not uploaded again). */
  private useBlases(scene: InstanceScene): ResidentBlases {
    const r = this.blasRes;
    if (
      r !== null &&
      r.blases.length === scene.blases.length &&
      r.blases.every((b, i) => b.bvh === scene.blases[i].bvh && r.buffers[i] === b.bvh.buffer)
    ) {
      return r;
    }
    this.blasRes = null;
    this.instRes = null;
    let at = this.base;
    const places: { nodes: number; prims: number; tri: number }[] = [];
    for (const b of scene.blases) {
      const n = b.bvh.primIndices.length;
      const nodes = at;
      const prims = align16(nodes + b.bvh.nodeCount * 32);
      const tri = align16(prims + n * 4);
      at = align16(tri + n * 36);
      places.push({ nodes, prims, tri });
    }
    const table = at;
    const end = align16(table + scene.blases.length * 32);
    this.reserve(end + 4096);
    const buf = this.memory.buffer;
    let maxDepth = 0;
    scene.blases.forEach((b, i) => {
      const { bvh, mesh } = b;
      const n = bvh.primIndices.length;
      const p = places[i];
      new Uint8Array(buf, p.nodes, bvh.nodeCount * 32).set(
        new Uint8Array(bvh.buffer, bvh.f32.byteOffset, bvh.nodeCount * 32),
      );
      new Uint32Array(buf, p.prims, n).set(bvh.primIndices);
      const tris =
        bvh.leafTriangles !== undefined && bvh.leafTriangles.length === 9 * n
          ? bvh.leafTriangles
          : gatherLeafTriangles(mesh, bvh.primIndices, new Float32Array(9 * n));
      new Float32Array(buf, p.tri, 9 * n).set(tris);
      const u = new Uint32Array(buf, table + i * 32, 4);
      u[0] = p.nodes;
      u[1] = bvh.nodeCount;
      u[2] = p.prims;
      u[3] = p.tri;
      new Float64Array(buf, table + i * 32 + 16, 1)[0] = sceneScale(bvh);
      const d = bvh.maxDepth !== undefined && bvh.maxDepth >= 0 ? bvh.maxDepth : computeMetrics(bvh).maxDepth;
      if (d > maxDepth) maxDepth = d;
    });
    const res: ResidentBlases = {
      blases: scene.blases.slice(),
      buffers: scene.blases.map((b) => b.bvh.buffer),
      table,
      maxDepth,
      end,
    };
    this.blasRes = res;
    return res;
  }

  /**
   * Lays out the instance region after the BLASes and uploads the scene's BLAS ids and (unless the caller writes
   * them in place: setTransforms) its inverses.
   */
  private layoutInstances(
    scene: InstanceScene,
    br: ResidentBlases,
    nodeCap: number,
    uploadInverses = true,
  ): ResidentInstances {
    const n = scene.count;
    const inv = br.end;
    const blasOf = align16(inv + n * 96);
    const nodes = align16(blasOf + n * 4);
    const prims = align16(nodes + nodeCap * 32);
    const end = align16(prims + n * 4);
    this.reserve(end + 4096);
    const buf = this.memory.buffer;
    if (uploadInverses) new Float64Array(buf, inv, TRANSFORM_FLOATS * n).set(scene.inverses);
    new Uint32Array(buf, blasOf, n).set(scene.blasOf);
    return { scene, tlas: scene.tlas, inv, blasOf, nodes, prims, end };
  }

  /** The build's transient regions after the instance region (forward transforms first, then records, stack, scratch). */
  private buildRegions(res: ResidentInstances, n: number, lbvh: boolean) {
    const ex = this.ex;
    const xf = res.end;
    const recs = align16(xf + n * 96);
    const stack = align16(recs + n * 32);
    const scratch = align16(stack + (n + 1) * 16);
    const scratchBytes = Math.max(n * 8, ex.binnedScratchBytes(), lbvh ? ex.lbvhScratchBytes(n) : 0) + 64;
    this.reserve(scratch + scratchBytes + 4096);
    return { xf, recs, stack, scratch };
  }

  /**
   * New transforms for the scene (setInstanceTransforms with this builder): copied into WASM memory once, checked
   * and inverted there in one pass straight into the resident inverse region (invertTransforms: invertTransform's
   * expressions, so the same inverses bit for bit and the same refusals), then the TLAS is built from that copy. A
   * refused transform throws the TS core's InstanceError and leaves the scene as it was (the resident inverses are
   * marked stale, so the next query uploads the scene's own again).
   */
  setTransforms(scene: InstanceScene, transforms: ArrayLike<number>): void {
    const n = scene.count;
    checkTransformCount(transforms, n);
    const opts = resolveOptions(scene.tlasOptions);
    if (opts.strategy === 'sah-sweep') {
      const inv = inverseTransforms(transforms, n);
      scene.transforms.set(transforms);
      scene.inverses.set(inv);
      tlasBuilderTS(scene);
      return;
    }
    const br = this.useBlases(scene);
    this.instRes = null;
    const res = this.layoutInstances(scene, br, n > 0 ? 2 * n - 1 : 0, false);
    const at = this.buildRegions(res, n, opts.strategy === 'lbvh');
    const buf = this.memory.buffer;
    const xf = new Float64Array(buf, at.xf, TRANSFORM_FLOATS * n);
    xf.set(transforms);
    const bad = this.ex.invertTransforms(at.xf, res.inv, n);
    if (bad >= 0) throw transformError(transforms, bad);
    scene.transforms.set(xf);
    scene.inverses.set(new Float64Array(buf, res.inv, TRANSFORM_FLOATS * n));
    this.buildResident(scene, br, res, at, opts);
  }

  /**
   * The TLAS (re)build in WASM: world boxes from the scene's transforms (already checked by setInstanceTransforms),
   * then the WASM builder the scene's tlasOptions name; fills scene.worldBoxes and scene.tlas like tlasBuilderTS,
   * with the same boxes and tree. 'sah-sweep', which WASM does not build, goes to the TS builder.
   */
  buildTlas(scene: InstanceScene): void {
    const opts = resolveOptions(scene.tlasOptions);
    if (opts.strategy === 'sah-sweep') {
      tlasBuilderTS(scene);
      return;
    }
    const br = this.useBlases(scene);
    const n = scene.count;
    const res = this.layoutInstances(scene, br, n > 0 ? 2 * n - 1 : 0);
    const at = this.buildRegions(res, n, opts.strategy === 'lbvh');
    new Float64Array(this.memory.buffer, at.xf, TRANSFORM_FLOATS * n).set(scene.transforms);
    this.buildResident(scene, br, res, at, opts);
  }

  /** The TLAS from the forward transforms already at `at.xf`: world-box records, the build, the tree copied out. */
  private buildResident(
    scene: InstanceScene,
    br: ResidentBlases,
    res: ResidentInstances,
    at: { xf: number; recs: number; stack: number; scratch: number },
    opts: ReturnType<typeof resolveOptions>,
  ): void {
    const ex = this.ex;
    const n = scene.count;
    const { xf, recs, stack, scratch } = at;
    const lbvh = opts.strategy === 'lbvh';
    let nodeCount = 0;
    if (n > 0) {
      ex.instanceRecords(xf, res.blasOf, br.table, n, recs);
      ex.beginBuild(recs, res.nodes, stack);
      if (lbvh) nodeCount = ex.buildLbvh(n, opts.maxLeafSize, scratch, res.prims);
      else {
        nodeCount =
          opts.strategy === 'median'
            ? ex.buildMedian(n, opts.maxLeafSize, scratch)
            : ex.buildBinned(n, opts.maxLeafSize, opts.bins, opts.costTraversal, opts.costTriangle, scratch, 1);
        ex.extractPrims(recs, n, res.prims);
      }
    }
    const buf = this.memory.buffer;
    // World boxes: the records are in build order (binned and median permute them); write them back by instance id.
    const rf = new Float32Array(buf, recs, n * 8);
    const ru = new Uint32Array(buf, recs, n * 8);
    const boxes = scene.worldBoxes;
    for (let k = 0; k < n; k++) {
      const o = 8 * k;
      const i = 6 * ru[o + 3];
      boxes[i] = rf[o];
      boxes[i + 1] = rf[o + 1];
      boxes[i + 2] = rf[o + 2];
      boxes[i + 3] = rf[o + 4];
      boxes[i + 4] = rf[o + 5];
      boxes[i + 5] = rf[o + 6];
    }
    const buffer = buf.slice(res.nodes, res.nodes + nodeCount * 32);
    const tlas: BVH = {
      buffer,
      f32: new Float32Array(buffer),
      u32: new Uint32Array(buffer),
      nodeCount,
      primIndices: new Uint32Array(buf, res.prims, n).slice(),
      triangleCount: n,
      strategy: opts.strategy,
      maxLeafSize: opts.maxLeafSize,
      costTraversal: opts.costTraversal,
      costTriangle: opts.costTriangle,
      maxDepth: n > 0 ? ex.lastMaxDepth() : 0,
    };
    tlas.buildSahCost = ex.sahCostOf(res.nodes, nodeCount, opts.costTraversal, opts.costTriangle);
    scene.tlas = tlas;
    res.tlas = tlas;
    this.instRes = res;
  }

  /** Makes the scene (BLASes, inverses, TLAS) resident for queries; uploads only what changed. */
  private useScene(scene: InstanceScene): { br: ResidentBlases; res: ResidentInstances } {
    const br = this.useBlases(scene);
    const r = this.instRes;
    if (r !== null && r.scene === scene && r.tlas === scene.tlas) return { br, res: r };
    const tlas = scene.tlas;
    const res = this.layoutInstances(scene, br, tlas.nodeCount);
    const buf = this.memory.buffer;
    new Uint8Array(buf, res.nodes, tlas.nodeCount * 32).set(
      new Uint8Array(tlas.buffer, tlas.f32.byteOffset, tlas.nodeCount * 32),
    );
    new Uint32Array(buf, res.prims, scene.count).set(tlas.primIndices);
    this.instRes = res;
    return { br, res };
  }

  /**
   * Rays (8 f64 each: origin, direction, tMin, tMax) through the instances: per ray what closestHitInstances (or,
   * with anyHit, anyHitInstances: instance >= 0 on a hit) of the TS core answers, with its counters. Returns the hits.
   */
  traceRays(
    scene: InstanceScene,
    rays: Float64Array,
    out: InstanceRayAnswers,
    options?: { triangle?: TriangleTest; anyHit?: boolean },
  ): number {
    const count = (rays.length / 8) | 0;
    if (out.t.length < count || out.instance.length < count || out.instanceTests.length < count) {
      throw new RangeError(`output arrays hold fewer than ${count} rays`);
    }
    const { br, res } = this.useScene(scene);
    const tlas = scene.tlas;
    const tlasDepth = tlas.maxDepth !== undefined && tlas.maxDepth >= 0 ? tlas.maxDepth : computeMetrics(tlas).maxDepth;
    const chunk = Math.min(RAY_CHUNK, Math.max(count, 1));
    const raysPtr = res.end;
    const outPtr = align16(raysPtr + chunk * RAY_BYTES);
    const stack = align16(outPtr + chunk * OUT_BYTES);
    const blasStack = align16(stack + (tlasDepth + 2) * 16);
    this.reserve(blasStack + (br.maxDepth + 2) * 16 + 4096);
    const test = options?.triangle === 'moller' ? 1 : 0;
    const any = options?.anyHit === true ? 1 : 0;
    const scale = sceneScale(tlas);
    const buf = this.memory.buffer;
    let hits = 0;
    for (let r0 = 0; r0 < count; r0 += chunk) {
      const m = Math.min(chunk, count - r0);
      new Float64Array(buf, raysPtr, m * 8).set(rays.subarray(r0 * 8, (r0 + m) * 8));
      hits += this.ex.traceInstances(
        res.nodes,
        tlas.nodeCount,
        res.prims,
        res.inv,
        res.blasOf,
        br.table,
        raysPtr,
        m,
        outPtr,
        stack,
        blasStack,
        test,
        any,
        scale,
      );
      const f = new Float64Array(buf, outPtr, m * 6);
      const w = new Uint32Array(buf, outPtr, m * 12);
      const iw = new Int32Array(buf, outPtr, m * 12);
      for (let k = 0; k < m; k++) {
        const i = r0 + k;
        out.t[i] = f[6 * k];
        out.u[i] = f[6 * k + 1];
        out.v[i] = f[6 * k + 2];
        out.prim[i] = iw[12 * k + 6];
        out.instance[i] = iw[12 * k + 7];
        out.boxTests[i] = w[12 * k + 8];
        out.triangleTests[i] = w[12 * k + 9];
        out.nodesVisited[i] = w[12 * k + 10];
        out.instanceTests[i] = w[12 * k + 11];
      }
    }
    return hits;
  }

  private one = createInstanceRayAnswers(1);
  private oneRay = new Float64Array(8);

  private traceOne(scene: InstanceScene, ray: Ray, triangle: TriangleTest | undefined, anyHit: boolean): void {
    const r = this.oneRay;
    r[0] = ray.ox;
    r[1] = ray.oy;
    r[2] = ray.oz;
    r[3] = ray.dx;
    r[4] = ray.dy;
    r[5] = ray.dz;
    r[6] = ray.tMin;
    r[7] = ray.tMax;
    this.traceRays(scene, r, this.one, { triangle, anyHit });
  }

  private addCounters(c: InstanceCounters | null | undefined): void {
    if (c === null || c === undefined) return;
    const o = this.one;
    c.boxTests += o.boxTests[0];
    c.triangleTests += o.triangleTests[0];
    c.nodesVisited += o.nodesVisited[0];
    c.instanceTests += o.instanceTests[0];
  }

  /** closestHitInstances of the TS core, in WASM: same answer, same counters. */
  closestHit(
    scene: InstanceScene,
    ray: Ray,
    hit: InstanceHit,
    options?: { triangle?: TriangleTest; counters?: InstanceCounters | null },
  ): boolean {
    this.traceOne(scene, ray, options?.triangle, false);
    const o = this.one;
    hit.t = o.t[0];
    hit.u = o.u[0];
    hit.v = o.v[0];
    hit.prim = o.prim[0];
    hit.instance = o.instance[0];
    this.addCounters(options?.counters);
    return hit.instance >= 0;
  }

  /** anyHitInstances of the TS core, in WASM. */
  anyHit(
    scene: InstanceScene,
    ray: Ray,
    options?: { triangle?: TriangleTest; counters?: InstanceCounters | null },
  ): boolean {
    this.traceOne(scene, ray, options?.triangle, true);
    this.addCounters(options?.counters);
    return this.one.instance[0] >= 0;
  }
}

/** Loads a module instance of its own for the instance queries. */
export async function createWasmInstances(options?: LoadOptions): Promise<WasmInstances> {
  const { exports, memory } = await loadWasm(options);
  return new WasmInstances(exports, memory);
}
