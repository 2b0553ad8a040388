// Shared machinery of the WASM builders, mirroring src/core/build/common.ts exactly so trees come out
// bit-identical: per-triangle bounds (exact f32 min/max, kept as f32 since they are f32 values) and f64
// centroids 0.5 * (min + max); depth-first emission with an explicit work stack (a node gets its index when
// popped; right child pushed first, so the left child lands at i + 1 and the right child patches its
// parent's link when popped); leaves hold their triangle indices sorted ascending.
//
// Memory (all regions laid out by the JS glue, see src/wasm/wasm-core.ts):
//   boxes     6 f32 per triangle   min xyz, max xyz
//   cents     3 f64 per triangle   centroid xyz
//   prims     1 u32 per triangle   the permutation being partitioned (becomes primIndices)
//   nodes     32 B per node, capacity 2n - 1
//   stack     16 B per entry (first, count, parent, depth), capacity n + 1

import { NODE_BYTES, W_LINK_OFF, W_META_OFF, LEAF_AXIS } from './layout';

export let boxes: usize = 0;
export let cents: usize = 0;
export let prims: usize = 0;
export let nodes: usize = 0;
export let stack: usize = 0;
export let nodeCount: u32 = 0;
export let maxDepth: u32 = 0;
export let sp: u32 = 0;

// Node box and centroid box of the node being processed (f64, like the TS scratch arrays).
export let nbx0: f64 = 0, nby0: f64 = 0, nbz0: f64 = 0, nbx1: f64 = 0, nby1: f64 = 0, nbz1: f64 = 0;
export let cbx0: f64 = 0, cby0: f64 = 0, cbz0: f64 = 0, cbx1: f64 = 0, cby1: f64 = 0, cbz1: f64 = 0;

/** Depth of the deepest node of the last build (read by the glue for BVH.maxDepth). */
export function lastMaxDepth(): u32 {
  return maxDepth;
}

/**
 * Triangle bounds and centroids from the f32 vertices; prims = identity. Returns -1, or the first index
 * position holding a vertex index >= vertexCount (the glue validates first; this is the memory-safety net).
 */
export function prepareTriangles(pos: usize, idx: usize, n: u32, vertexCount: u32, boxesPtr: usize, centsPtr: usize, primsPtr: usize): i32 {
  for (let t: u32 = 0; t < n; t++) {
    let a: u32, b: u32, c: u32;
    if (idx != 0) {
      const ip = idx + <usize>t * 12;
      a = load<u32>(ip);
      b = load<u32>(ip, 4);
      c = load<u32>(ip, 8);
      if (a >= vertexCount) return <i32>(3 * t);
      if (b >= vertexCount) return <i32>(3 * t + 1);
      if (c >= vertexCount) return <i32>(3 * t + 2);
    } else {
      a = 3 * t;
      b = a + 1;
      c = a + 2;
    }
    const pa = pos + <usize>a * 12, pb = pos + <usize>b * 12, pc = pos + <usize>c * 12;
    const bo = boxesPtr + <usize>t * 24;
    const co = centsPtr + <usize>t * 24;
    for (let k: usize = 0; k < 12; k += 4) {
      const va = load<f32>(pa + k), vb = load<f32>(pb + k), vc = load<f32>(pc + k);
      let lo = va < vb ? va : vb;
      if (vc < lo) lo = vc;
      let hi = va > vb ? va : vb;
      if (vc > hi) hi = vc;
      store<f32>(bo + k, lo);
      store<f32>(bo + 12 + k, hi);
      store<f64>(co + (k << 1), 0.5 * (<f64>lo + <f64>hi));
    }
    store<u32>(primsPtr + (<usize>t << 2), t);
  }
  return -1;
}

export function beginBuild(boxesPtr: usize, centsPtr: usize, primsPtr: usize, nodesPtr: usize, stackPtr: usize): void {
  boxes = boxesPtr;
  cents = centsPtr;
  prims = primsPtr;
  nodes = nodesPtr;
  stack = stackPtr;
  nodeCount = 0;
  maxDepth = 0;
  sp = 0;
}

@inline export function push(first: u32, count: u32, parent: i32, depth: u32): void {
  const e = stack + (<usize>sp << 4);
  store<u32>(e, first);
  store<u32>(e, count, 4);
  store<i32>(e, parent, 8);
  store<u32>(e, depth, 12);
  sp++;
}

/** Allocates the node of a popped subtree; a right child patches its parent's link word. */
@inline export function allocNode(parent: i32, depth: u32): u32 {
  const node = nodeCount++;
  if (parent >= 0 && node != <u32>parent + 1) store<u32>(nodes + <usize>parent * NODE_BYTES, node, W_LINK_OFF);
  if (depth > maxDepth) maxDepth = depth;
  return node;
}

/** Node bounds and centroid bounds of prims[first .. first+count) into nb and cb (same comparisons as scanBounds). */
export function scanBounds(first: u32, count: u32): void {
  let bx0: f64 = Infinity, by0: f64 = Infinity, bz0: f64 = Infinity;
  let bx1: f64 = -Infinity, by1: f64 = -Infinity, bz1: f64 = -Infinity;
  let cx0: f64 = Infinity, cy0: f64 = Infinity, cz0: f64 = Infinity;
  let cx1: f64 = -Infinity, cy1: f64 = -Infinity, cz1: f64 = -Infinity;
  const end = prims + (<usize>(first + count) << 2);
  for (let p = prims + (<usize>first << 2); p < end; p += 4) {
    const t = <usize>load<u32>(p);
    const b = boxes + t * 24;
    let v = <f64>load<f32>(b);
    if (v < bx0) bx0 = v;
    v = <f64>load<f32>(b, 4);
    if (v < by0) by0 = v;
    v = <f64>load<f32>(b, 8);
    if (v < bz0) bz0 = v;
    v = <f64>load<f32>(b, 12);
    if (v > bx1) bx1 = v;
    v = <f64>load<f32>(b, 16);
    if (v > by1) by1 = v;
    v = <f64>load<f32>(b, 20);
    if (v > bz1) bz1 = v;
    const c = cents + t * 24;
    v = load<f64>(c);
    if (v < cx0) cx0 = v;
    if (v > cx1) cx1 = v;
    v = load<f64>(c, 8);
    if (v < cy0) cy0 = v;
    if (v > cy1) cy1 = v;
    v = load<f64>(c, 16);
    if (v < cz0) cz0 = v;
    if (v > cz1) cz1 = v;
  }
  nbx0 = bx0; nby0 = by0; nbz0 = bz0; nbx1 = bx1; nby1 = by1; nbz1 = bz1;
  cbx0 = cx0; cby0 = cy0; cbz0 = cz0; cbx1 = cx1; cby1 = cy1; cbz1 = cz1;
}

/** Largest f32 <= x. */
@inline function f32Down(x: f64): f32 {
  const f = <f32>x;
  if (<f64>f <= x) return f;
  return f == 0 ? -1.401298464324817e-45 : f > 0 ? reinterpret<f32>(reinterpret<i32>(f) - 1) : reinterpret<f32>(reinterpret<i32>(f) + 1);
}
/** Smallest f32 >= x. */
@inline function f32Up(x: f64): f32 {
  const f = <f32>x;
  if (<f64>f >= x) return f;
  return f == 0 ? 1.401298464324817e-45 : f > 0 ? reinterpret<f32>(reinterpret<i32>(f) + 1) : reinterpret<f32>(reinterpret<i32>(f) - 1);
}

/** Writes the current node box (nb*) to `node`, rounded outward to f32. */
export function writeNodeBounds(node: u32): void {
  const o = nodes + <usize>node * NODE_BYTES;
  store<f32>(o, f32Down(nbx0));
  store<f32>(o, f32Down(nby0), 4);
  store<f32>(o, f32Down(nbz0), 8);
  store<f32>(o, f32Up(nbx1), 12);
  store<f32>(o, f32Up(nby1), 16);
  store<f32>(o, f32Up(nbz1), 20);
}

@inline export function writeInner(node: u32, axis: u32): void {
  const o = nodes + <usize>node * NODE_BYTES;
  store<u32>(o, 0, W_LINK_OFF);
  store<u32>(o, axis & 3, W_META_OFF);
}

/** Makes `node` a leaf over prims[first .. first+count), sorting that range ascending. */
export function makeLeaf(node: u32, first: u32, count: u32): void {
  sortPrims(first, count);
  const o = nodes + <usize>node * NODE_BYTES;
  store<u32>(o, first, W_LINK_OFF);
  store<u32>(o, (count << 2) | LEAF_AXIS, W_META_OFF);
}

/** Ascending sort of prims[first .. first+count): insertion sort when short, heapsort otherwise (no recursion). */
function sortPrims(first: u32, count: u32): void {
  const base = prims + (<usize>first << 2);
  if (count <= 24) {
    for (let i: u32 = 1; i < count; i++) {
      const v = load<u32>(base + (<usize>i << 2));
      let j: i32 = <i32>i - 1;
      while (j >= 0 && load<u32>(base + (<usize>j << 2)) > v) {
        store<u32>(base + (<usize>(j + 1) << 2), load<u32>(base + (<usize>j << 2)));
        j--;
      }
      store<u32>(base + (<usize>(j + 1) << 2), v);
    }
    return;
  }
  // Heapsort: only long leaves (maxLeafSize > 24 or SAH leaves that stay big) get here.
  for (let i: i32 = <i32>(count >> 1) - 1; i >= 0; i--) siftDown(base, <u32>i, count);
  for (let end: u32 = count - 1; end > 0; end--) {
    const t = load<u32>(base);
    store<u32>(base, load<u32>(base + (<usize>end << 2)));
    store<u32>(base + (<usize>end << 2), t);
    siftDown(base, 0, end);
  }
}

function siftDown(base: usize, start: u32, n: u32): void {
  let root = start;
  while (true) {
    let child: u32 = 2 * root + 1;
    if (child >= n) return;
    if (child + 1 < n && load<u32>(base + (<usize>(child + 1) << 2)) > load<u32>(base + (<usize>child << 2))) child++;
    const rv = load<u32>(base + (<usize>root << 2));
    const cv = load<u32>(base + (<usize>child << 2));
    if (rv >= cv) return;
    store<u32>(base + (<usize>root << 2), cv);
    store<u32>(base + (<usize>child << 2), rv);
    root = child;
  }
}
