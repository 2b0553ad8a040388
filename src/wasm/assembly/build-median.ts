// Median builder, mirroring src/core/build/median.ts rule by rule (see its "Mirror rules"): widest axis of
// the centroid bounds (strict >, x first), object median by the total order (centroid[axis], triangle index),
// left child = first floor(count / 2). Quickselect with the same Hoare partition and median-of-3 pivot.

import { NODE_BYTES } from './layout';
import * as C from './build-common';

/** Builds into the regions set by beginBuild; `keys` holds n f64 (centroid on the split axis, per record). Returns the node count. */
export function buildMedian(n: u32, maxLeaf: u32, keys: usize): u32 {
  if (n == 0) return 0;
  C.push(0, n, -1, 0);
  while (C.sp > 0) {
    C.sp--;
    const e = C.stack + ((<usize>C.sp) << 4);
    const first = load<u32>(e);
    const count = load<u32>(e, 4);
    const parent = load<i32>(e, 8);
    const depth = load<u32>(e, 12);
    const node = C.allocNode(parent, depth);
    C.scanBounds(first, count);
    C.writeNodeBounds(node);
    if (count <= maxLeaf) {
      C.makeLeaf(node, first, count);
      continue;
    }
    const ex = C.cbx1 - C.cbx0;
    const ey = C.cby1 - C.cby0;
    const ez = C.cbz1 - C.cbz0;
    let axis: u32 = 0;
    let best = ex;
    if (ey > best) {
      axis = 1;
      best = ey;
    }
    if (ez > best) {
      axis = 2;
      best = ez;
    }
    const half = count >> 1;
    const end = first + count;
    const aoff = (<usize>axis) << 2;
    for (let i = first; i < end; i++) {
      const r = C.recs + <usize>i * C.REC_BYTES + aoff;
      store<f64>(keys + ((<usize>i) << 3), 0.5 * (<f64>load<f32>(r) + <f64>load<f32>(r, 16)));
    }
    selectNth(keys, C.recs, <i32>first, <i32>(end - 1), <i32>(first + half));
    C.writeInner(node, axis);
    C.push(first + half, count - half, <i32>node, depth + 1);
    C.push(first, half, <i32>node, depth + 1);
  }
  return C.nodeCount;
}

function kAt(key: usize, i: i32): f64 {
  return load<f64>(key + ((<usize>i) << 3));
}
function iAt(recs: usize, i: i32): u32 {
  return load<u32>(recs + <usize>i * C.REC_BYTES, C.REC_ID);
}
function less(key: usize, idx: usize, a: i32, b: i32): bool {
  const ka = kAt(key, a),
    kb = kAt(key, b);
  return ka < kb || (ka == kb && iAt(idx, a) < iAt(idx, b));
}
function swap(key: usize, idx: usize, a: i32, b: i32): void {
  const pa = key + ((<usize>a) << 3),
    pb = key + ((<usize>b) << 3);
  const tk = load<f64>(pa);
  store<f64>(pa, load<f64>(pb));
  store<f64>(pb, tk);
  C.swapRecords(idx + <usize>a * C.REC_BYTES, idx + <usize>b * C.REC_BYTES);
}

/** Quickselect over [lo, hi] so position k holds the k-th element of the total order (key, triangle index). `idx` = records. */
export function selectNth(key: usize, idx: usize, lo: i32, hi: i32, k: i32): void {
  while (hi > lo) {
    const m = (lo + hi) >>> 1;
    if (less(key, idx, m, lo)) swap(key, idx, m, lo);
    if (less(key, idx, hi, m)) {
      swap(key, idx, hi, m);
      if (less(key, idx, m, lo)) swap(key, idx, m, lo);
    }
    const pk = kAt(key, m);
    const pi = iAt(idx, m);
    let i = lo;
    let j = hi;
    while (i <= j) {
      while (kAt(key, i) < pk || (kAt(key, i) == pk && iAt(idx, i) < pi)) i++;
      while (kAt(key, j) > pk || (kAt(key, j) == pk && iAt(idx, j) > pi)) j--;
      if (i <= j) {
        swap(key, idx, i, j);
        i++;
        j--;
      }
    }
    if (k <= j) hi = j;
    else if (k >= i) lo = i;
    else return;
  }
}
