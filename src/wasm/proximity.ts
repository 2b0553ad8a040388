/**
 * Collision, nearest point and range in WASM (glue of src/wasm/assembly/proximity.ts), with the TS core's answers
 * exactly: the same pairs as collide() (src/core/query/collide.ts), the same prim, distance and point as
 * nearestPoint() and the same triangles as trianglesWithin() (src/core/query/nearest.ts), with the same counters (collision's differ only in first-pair mode when an undecided
 * pair comes before the first certain one: WASM then tests a few more pairs).
 *
 * The kernels use only floating-point filters; a triangle pair they cannot decide (touching, coplanar, degenerate)
 * comes back flagged and is decided here by the TS exact test (trianglesIntersect) on the same doubles, so exactness
 * costs the WASM path nothing on pairs that are clearly apart or clearly crossing.
 *
 * Runs in its own instances of the WASM module (own linear memories: one for collision, one for nearest point), so
 * it never disturbs WasmCore's resident scene and each query keeps its trees resident. Collision layout from heapBase: A (nodes 32 B/node, leaf triangles 36 B/tri) | B (nodes, leaf triangles, transformed
 * triangles 72 B/tri, transformed boxes 48 B/node) | transform (96 B) | pair stack (8 B per entry, one per node of
 * A and B: the descent depth is at most depthA + depthB) | out (12 B per pair). Nearest's layout: nodes |
 * prims | leaf triangles | stack (12 B per node) | points (24 B) | answers (40 B per point) | range ids (4 B/tri). Trees stay resident
 * while the same BVH objects are queried again.
 */
import {
  cannotOverflow,
  sortedPairs,
  validateTransform,
  type CollideCounters,
  type Transform3x4,
} from '../core/query/collide';
import { leafTrianglesOf } from '../core/query/leaf-triangles';
import type { NearestCounters } from '../core/query/nearest';
import { sceneScale } from '../core/query/traverse';
import { trianglesIntersect } from '../core/query/tri-tri';
import type { BVH, Mesh } from '../core/types';
import { loadWasm, type LoadOptions, type WasmExports } from './load';

interface ProximityExports {
  transformB(
    xf: number,
    identity: number,
    tri: number,
    triCount: number,
    nodes: number,
    nodeCount: number,
    triOut: number,
    boxOut: number,
  ): number;
  collidePairs(
    nodesA: number,
    triA: number,
    nodesB: number,
    triBf: number,
    triB: number,
    boxesB: number,
    boxStamp: number,
    triStamp: number,
    epoch: number,
    xf: number,
    identity: number,
    stack: number,
    out: number,
    outCap: number,
    firstOnly: number,
  ): number;
  nearestPoints(
    nodes: number,
    nodeCount: number,
    prims: number,
    tri: number,
    points: number,
    count: number,
    r2: number,
    scale: number,
    stack: number,
    out: number,
  ): void;
  trianglesWithin(
    nodes: number,
    nodeCount: number,
    prims: number,
    tri: number,
    qx: number,
    qy: number,
    qz: number,
    r2: number,
    scale: number,
    stack: number,
    out: number,
  ): number;
  proximityCounter(i: number): number;
}

const MIB = 1024 * 1024;
const align16 = (x: number): number => (x + 15) & ~15;
const UNSURE = 2;

interface CollideLayout {
  a: BVH;
  b: BVH;
  aBuf: ArrayBuffer;
  bBuf: ArrayBuffer;
  nodesA: number;
  triA: number;
  nodesB: number;
  triB: number;
  triB64: number;
  boxesB: number;
  boxStamp: number;
  triStamp: number;
  epoch: number;
  xf: number;
  stack: number;
  out: number;
  outCap: number;
}

interface NearestLayout {
  bvh: BVH;
  buf: ArrayBuffer;
  nodes: number;
  prims: number;
  tri: number;
  stack: number;
  points: number;
  answers: number;
  pointCap: number;
  /** The range query's ids: room for every triangle. */
  found: number;
}

export interface WasmCollideOptions {
  first?: boolean;
  counters?: CollideCounters | null;
}

export interface WasmNearestOptions {
  maxDistance?: number;
  counters?: NearestCounters | null;
}

export class WasmProximity {
  private collideLayout: CollideLayout | null = null;
  private nearestLayout: NearestLayout | null = null;
  /** Pairs the filters could not decide in the last collide (decided by the TS exact test). */
  lastUndecided = 0;

  private constructor(
    private readonly wasm: WasmExports & ProximityExports,
    private readonly memory: WebAssembly.Memory,
    private readonly nearWasm: WasmExports & ProximityExports,
    private readonly nearMemory: WebAssembly.Memory,
  ) {}

  /** Two module instances: collision and nearest point each keep their trees resident in their own memory. */
  static async create(options?: LoadOptions): Promise<WasmProximity> {
    const a = await loadWasm(options);
    const b = await loadWasm(options);
    return new WasmProximity(
      a.exports as WasmExports & ProximityExports,
      a.memory,
      b.exports as WasmExports & ProximityExports,
      b.memory,
    );
  }

  private ensure(bytes: number, wasm: WasmExports = this.wasm): void {
    if (wasm.ensureMemory(bytes) < 0) {
      throw new RangeError(`mesh too large for WASM memory: needs ${Math.ceil(bytes / MIB)} MiB`);
    }
  }

  private layoutCollide(a: BVH, ta: Float32Array, b: BVH, tb: Float32Array, outCap: number): CollideLayout {
    const L = this.collideLayout;
    if (L !== null && L.a === a && L.b === b && L.aBuf === a.buffer && L.bBuf === b.buffer && L.outCap >= outCap) {
      return L;
    }
    const nA = a.primIndices.length;
    const nB = b.primIndices.length;
    let p = this.wasm.heapBase();
    const nodesA = p;
    p = align16(p + 32 * a.nodeCount);
    const triA = p;
    p = align16(p + 36 * nA);
    const nodesB = p;
    p = align16(p + 32 * b.nodeCount);
    const triB = p;
    p = align16(p + 36 * nB);
    const triB64 = p;
    p = align16(p + 72 * nB);
    const boxesB = p;
    p = align16(p + 48 * b.nodeCount);
    const boxStamp = p;
    p = align16(p + 4 * b.nodeCount);
    const triStamp = p;
    p = align16(p + 4 * nB);
    const xf = p;
    p = align16(p + 96);
    const stack = p;
    p = align16(p + 8 * (a.nodeCount + b.nodeCount + 2));
    const out = p;
    p = align16(p + 12 * outCap);
    this.ensure(p);
    const u8 = new Uint8Array(this.memory.buffer);
    u8.set(new Uint8Array(a.buffer, 0, 32 * a.nodeCount), nodesA);
    u8.set(new Uint8Array(ta.buffer, ta.byteOffset, 36 * nA), triA);
    u8.set(new Uint8Array(b.buffer, 0, 32 * b.nodeCount), nodesB);
    u8.set(new Uint8Array(tb.buffer, tb.byteOffset, 36 * nB), triB);
    u8.fill(0, boxStamp, triStamp + 4 * nB);
    const layout = {
      a,
      b,
      aBuf: a.buffer,
      bBuf: b.buffer,
      nodesA,
      triA,
      nodesB,
      triB,
      triB64,
      boxesB,
      boxStamp,
      triStamp,
      epoch: 0,
      xf,
      stack,
      out,
      outCap,
    };
    this.collideLayout = layout;
    return layout;
  }

  /** Same contract and answer as collide() of the TS core: sorted flat pairs [i, j, ...]. */
  collide(
    bvhA: BVH,
    meshA: Mesh,
    bvhB: BVH,
    meshB: Mesh,
    transform: Transform3x4 | null,
    options?: WasmCollideOptions,
  ): Uint32Array {
    if (transform !== null) validateTransform(transform);
    this.lastUndecided = 0;
    if (bvhA.nodeCount === 0 || bvhB.nodeCount === 0) return new Uint32Array(0);
    const ta = leafTrianglesOf(bvhA, meshA);
    const tb = leafTrianglesOf(bvhB, meshB);
    const first = options?.first === true;
    let cap = this.collideLayout?.outCap ?? 4096;
    for (;;) {
      const L = this.layoutCollide(bvhA, ta, bvhB, tb, cap);
      const f64 = new Float64Array(this.memory.buffer, L.xf, 12);
      if (transform === null) f64.set([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]);
      else for (let k = 0; k < 12; k++) f64[k] = transform[k];
      if (transform !== null && !cannotOverflow(bvhB, transform)) {
        // Coordinates near the f64 range: transform every vertex once up front to find (and name) an overflow.
        const bad = this.wasm.transformB(
          L.xf,
          0,
          L.triB,
          bvhB.primIndices.length,
          L.nodesB,
          bvhB.nodeCount,
          L.triB64,
          L.boxesB,
        );
        if (bad >= 0) {
          throw new RangeError(`transformed vertex ${bad % 3} of leaf primitive ${Math.floor(bad / 3)} overflows f64`);
        }
      }
      if (++L.epoch === 0xffffffff) {
        L.epoch = 1;
        new Uint8Array(this.memory.buffer).fill(0, L.boxStamp, L.triStamp + 4 * bvhB.primIndices.length);
      }
      const n = this.wasm.collidePairs(
        L.nodesA,
        L.triA,
        L.nodesB,
        L.triB,
        L.triB64,
        L.boxesB,
        L.boxStamp,
        L.triStamp,
        L.epoch,
        L.xf,
        transform === null ? 1 : 0,
        L.stack,
        L.out,
        L.outCap,
        first ? 1 : 0,
      );
      if (n < 0) {
        cap = L.outCap * 2;
        this.collideLayout = null;
        continue;
      }
      const c = options?.counters;
      if (c !== null && c !== undefined) {
        c.boxPairTests += this.wasm.proximityCounter(0);
        c.trianglePairTests += this.wasm.proximityCounter(1);
      }
      const out = new Uint32Array(this.memory.buffer, L.out, 3 * n);
      const triB64 = new Float64Array(this.memory.buffer, L.triB64, 9 * bvhB.primIndices.length);
      const pa = bvhA.primIndices;
      const pb = bvhB.primIndices;
      const pairs = new Uint32Array(2 * n);
      let m = 0;
      for (let k = 0; k < n; k++) {
        const i = out[3 * k];
        const j = out[3 * k + 1];
        if (out[3 * k + 2] === UNSURE) {
          this.lastUndecided++;
          if (!trianglesIntersect(ta, 9 * i, triB64, 9 * j)) continue;
        }
        pairs[2 * m] = pa[i];
        pairs[2 * m + 1] = pb[j];
        m++;
        // First-pair mode: the first pair in traversal order that is (decided) intersecting, as the TS core finds.
        if (first) break;
      }
      return sortedPairs(pairs, m);
    }
  }

  private layoutNearest(bvh: BVH, tri: Float32Array, pointCap: number): NearestLayout {
    const L = this.nearestLayout;
    if (L !== null && L.bvh === bvh && L.buf === bvh.buffer && L.pointCap >= pointCap) return L;
    const n = bvh.primIndices.length;
    let p = this.nearWasm.heapBase();
    const nodes = p;
    p = align16(p + 32 * bvh.nodeCount);
    const prims = p;
    p = align16(p + 4 * n);
    const triP = p;
    p = align16(p + 36 * n);
    const stack = p;
    p = align16(p + 12 * (bvh.nodeCount + 2));
    const points = p;
    p = align16(p + 24 * pointCap);
    const answers = p;
    p = align16(p + 40 * pointCap);
    const found = p;
    p = align16(p + 4 * n);
    this.ensure(p, this.nearWasm);
    const u8 = new Uint8Array(this.nearMemory.buffer);
    u8.set(new Uint8Array(bvh.buffer, 0, 32 * bvh.nodeCount), nodes);
    u8.set(new Uint8Array(bvh.primIndices.buffer, bvh.primIndices.byteOffset, 4 * n), prims);
    u8.set(new Uint8Array(tri.buffer, tri.byteOffset, 36 * n), triP);
    const layout = { bvh, buf: bvh.buffer, nodes, prims, tri: triP, stack, points, answers, pointCap, found };
    this.nearestLayout = layout;
    return layout;
  }

  /**
   * nearestPoint() for each point of `points` (3 per point); out gets 5 numbers per point: prim (-1 when none),
   * distance, x, y, z (Infinity and NaN when none), exactly as the TS core.
   */
  nearest(bvh: BVH, mesh: Mesh, points: Float64Array, out: Float64Array, options?: WasmNearestOptions): void {
    const count = points.length / 3;
    for (let i = 0; i < points.length; i++) {
      if (!Number.isFinite(points[i])) {
        const q = Math.floor(i / 3);
        throw new RangeError(
          `query point (${points[3 * q]}, ${points[3 * q + 1]}, ${points[3 * q + 2]}) is not finite`,
        );
      }
    }
    const r = options?.maxDistance ?? Infinity;
    if (Number.isNaN(r) || r < 0) throw new RangeError(`maxDistance is ${r}, expected a number >= 0 (or Infinity)`);
    const tri = leafTrianglesOf(bvh, mesh);
    const CHUNK = 1 << 14;
    const L = this.layoutNearest(bvh, tri, Math.min(Math.max(count, 1), CHUNK));
    const scale = sceneScale(bvh);
    let boxes = 0;
    let tris = 0;
    for (let s = 0; s < count; s += L.pointCap) {
      const k = Math.min(L.pointCap, count - s);
      new Float64Array(this.nearMemory.buffer, L.points, 3 * k).set(points.subarray(3 * s, 3 * (s + k)));
      this.nearWasm.nearestPoints(
        L.nodes,
        bvh.nodeCount,
        L.prims,
        L.tri,
        L.points,
        k,
        r * r,
        scale,
        L.stack,
        L.answers,
      );
      out.set(new Float64Array(this.nearMemory.buffer, L.answers, 5 * k), 5 * s);
      boxes += this.nearWasm.proximityCounter(2);
      tris += this.nearWasm.proximityCounter(3);
    }
    const c = options?.counters;
    if (c !== null && c !== undefined) {
      c.boxTests += boxes;
      c.triangleTests += tris;
    }
  }
  /**
   * trianglesWithin() of the TS core: input-order ids, ascending, of every triangle within `radius` of the point,
   * with the same counters (the same boxes opened, the same triangles tested) and the same errors.
   */
  range(
    bvh: BVH,
    mesh: Mesh,
    px: number,
    py: number,
    pz: number,
    radius: number,
    options?: { counters?: NearestCounters | null },
  ): Uint32Array {
    if (Number.isNaN(radius) || radius < 0) {
      throw new RangeError(`radius is ${radius}, expected a number >= 0 (or Infinity)`);
    }
    if (!Number.isFinite(px) || !Number.isFinite(py) || !Number.isFinite(pz)) {
      throw new RangeError(`query point (${px}, ${py}, ${pz}) is not finite`);
    }
    const tri = leafTrianglesOf(bvh, mesh);
    const L = this.layoutNearest(bvh, tri, 1);
    const n = this.nearWasm.trianglesWithin(
      L.nodes,
      bvh.nodeCount,
      L.prims,
      L.tri,
      px,
      py,
      pz,
      radius * radius,
      sceneScale(bvh),
      L.stack,
      L.found,
    );
    const c = options?.counters;
    if (c !== null && c !== undefined) {
      c.boxTests += this.nearWasm.proximityCounter(2);
      c.triangleTests += this.nearWasm.proximityCounter(3);
    }
    return new Uint32Array(this.nearMemory.buffer, L.found, n).slice().sort();
  }
}
