// Traversal-side copy of the tree: for every inner node, both children's boxes and links in one 64-byte entry,
//   +0  f32x4 [L.minX, R.minX, L.minY, R.minY]   +16 [L.minZ, R.minZ, L.maxX, R.maxX]   +32 [L.maxY, R.maxY, L.maxZ, R.maxZ]
//   +48 u32   L.ref, L.meta, R.ref, R.meta   (ref = the child's entry index if inner, its first primitive if a leaf;
//                                             meta = the child's word 7, so count 0 marks an inner child)
// Entries are numbered in depth-first order of the inner nodes (map[node] = entry). Visiting an inner node then
// reads one cache line instead of the two children's nodes, which for a right child sit far away in memory.
// The box values are the node format's f32 bounds, unchanged: the traversal computes exactly what it computed
// from the nodes (same hits, same counters). Derived data only: the canonical tree stays in the node format.

import { NODE_BYTES, W_LINK_OFF, W_META_OFF } from './layout';

export const AUX_BYTES: usize = 64;

/** Child boxes of an entry from the two children's first and second node vectors (x0 = [minX, minY, minZ, maxX]). */
export function writeAuxBoxes(e: usize, a0: v128, a1: v128, b0: v128, b1: v128): void {
  v128.store(e, v128.shuffle<f32>(a0, b0, 0, 4, 1, 5));
  v128.store(e, v128.shuffle<f32>(a0, b0, 2, 6, 3, 7), 16);
  v128.store(e, v128.shuffle<f32>(a1, b1, 0, 4, 1, 5), 32);
}

/** Builds map (u32 per node) and the entries (64 B per inner node). Returns the number of entries. */
export function buildAux(nodes: usize, nodeCount: u32, map: usize, aux: usize): u32 {
  let count: u32 = 0;
  for (let i: u32 = 0; i < nodeCount; i++) {
    const meta = load<u32>(nodes + <usize>i * NODE_BYTES, W_META_OFF);
    store<u32>(map + ((<usize>i) << 2), meta >>> 2 == 0 ? count++ : 0xffffffff);
  }
  for (let i: u32 = 0; i < nodeCount; i++) {
    const base = nodes + <usize>i * NODE_BYTES;
    if (load<u32>(base, W_META_OFF) >>> 2 != 0) continue;
    const link = load<u32>(base, W_LINK_OFF);
    const a = base + NODE_BYTES;
    const b = nodes + <usize>link * NODE_BYTES;
    const e = aux + <usize>load<u32>(map + ((<usize>i) << 2)) * AUX_BYTES;
    writeAuxBoxes(e, v128.load(a), v128.load(a, 16), v128.load(b), v128.load(b, 16));
    const am = load<u32>(a, W_META_OFF);
    const bm = load<u32>(b, W_META_OFF);
    store<u32>(e, am >>> 2 == 0 ? load<u32>(map + ((<usize>(i + 1)) << 2)) : load<u32>(a, W_LINK_OFF), 48);
    store<u32>(e, am, 52);
    store<u32>(e, bm >>> 2 == 0 ? load<u32>(map + ((<usize>link) << 2)) : load<u32>(b, W_LINK_OFF), 56);
    store<u32>(e, bm, 60);
  }
  return count;
}

// Four-wide traversal entries (128 B each, cache-line aligned pairs), collapsed from the binary tree for the batch
// kernels that keep no counters:
//   +0 f32x4 minX of children 0..3 | +16 minY | +32 minZ | +48 maxX | +64 maxY | +80 maxZ
//   +96 u32x4 ref (wide entry index of an inner child, first primitive of a leaf) | +112 u32x4 meta (word 7)
// A wide node starts from a binary inner node's two children and repeatedly opens the inner child with the
// largest surface area until it has four children or only leaves. Unused slots get the empty box (min +inf,
// max -inf), which every slab test misses without a NaN. The boxes are the node format's f32 bounds, so each
// child's slab test computes exactly what the binary walk computes for it: the same boxes are entered, only the
// order of the visits differs, and ties in t go to the lower triangle index, so the hits are the same.
export const WIDE_BYTES: usize = 128;

/** Upper bound on the wide entries of a tree with `inner` binary inner nodes (2/3 of them, plus one). */
export function wideBound(inner: u32): u32 {
  return (2 * (inner + 1)) / 3 + 2;
}

const wideKids = memory.data(16);

function halfAreaOf(node: usize): f32 {
  const ex = load<f32>(node, 12) - load<f32>(node);
  const ey = load<f32>(node, 16) - load<f32>(node, 4);
  const ez = load<f32>(node, 20) - load<f32>(node, 8);
  return ex * ey + ey * ez + ez * ex;
}

/** An empty box in the node format (min +inf, max -inf): the source of unused slots for refreshWide. */
const emptyNode = memory.data<f32>([Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity, 0, 0]);

/**
 * Collapses the binary tree into wide entries at `wide`; `work` holds 8 B per pending entry (wideBound entries).
 * `src` gets, per entry, the addresses of the four nodes whose boxes fill its slots (emptyNode for unused slots),
 * so refreshWide can copy the boxes again after a refit. Returns the number of entries (0 when the root is a leaf).
 */
export function buildWide(nodes: usize, nodeCount: u32, wide: usize, work: usize, src: usize): u32 {
  if (nodeCount == 0 || load<u32>(nodes, W_META_OFF) >>> 2 != 0) return 0;
  let count: u32 = 1;
  store<u32>(work, 0);
  store<u32>(work, 0, 4);
  let wsp: usize = 1;
  const kids = wideKids;
  while (wsp > 0) {
    wsp--;
    const bn = load<u32>(work + (wsp << 3));
    const wi = load<u32>(work + (wsp << 3), 4);
    const nb = nodes + <usize>bn * NODE_BYTES;
    store<u32>(kids, bn + 1);
    store<u32>(kids, load<u32>(nb, W_LINK_OFF), 4);
    let n: u32 = 2;
    while (n < 4) {
      let pick: i32 = -1;
      let pickArea: f32 = -1;
      for (let j: u32 = 0; j < n; j++) {
        const c = nodes + <usize>load<u32>(kids + (j << 2)) * NODE_BYTES;
        if (load<u32>(c, W_META_OFF) >>> 2 != 0) continue;
        const a = halfAreaOf(c);
        if (pick < 0 || a > pickArea) {
          pick = <i32>j;
          pickArea = a;
        }
      }
      if (pick < 0) break;
      const ci = load<u32>(kids + ((<usize>pick) << 2));
      store<u32>(kids + ((<usize>pick) << 2), ci + 1);
      store<u32>(kids + ((<usize>n) << 2), load<u32>(nodes + <usize>ci * NODE_BYTES, W_LINK_OFF));
      n++;
    }
    const e = wide + <usize>wi * WIDE_BYTES;
    for (let j: u32 = 0; j < 4; j++) {
      const lane = (<usize>j) << 2;
      if (j >= n) {
        store<u32>(src + ((<usize>wi) << 4) + lane, <u32>emptyNode);
        store<f32>(e + lane, Infinity);
        store<f32>(e + lane, Infinity, 16);
        store<f32>(e + lane, Infinity, 32);
        store<f32>(e + lane, -Infinity, 48);
        store<f32>(e + lane, -Infinity, 64);
        store<f32>(e + lane, -Infinity, 80);
        store<u32>(e + lane, 0, 96);
        store<u32>(e + lane, 0, 112);
        continue;
      }
      const ci = load<u32>(kids + lane);
      const c = nodes + <usize>ci * NODE_BYTES;
      store<u32>(src + ((<usize>wi) << 4) + lane, <u32>c);
      store<f32>(e + lane, load<f32>(c));
      store<f32>(e + lane, load<f32>(c, 4), 16);
      store<f32>(e + lane, load<f32>(c, 8), 32);
      store<f32>(e + lane, load<f32>(c, 12), 48);
      store<f32>(e + lane, load<f32>(c, 16), 64);
      store<f32>(e + lane, load<f32>(c, 20), 80);
      const meta = load<u32>(c, W_META_OFF);
      store<u32>(e + lane, meta, 112);
      if (meta >>> 2 != 0) {
        store<u32>(e + lane, load<u32>(c, W_LINK_OFF), 96);
      } else {
        store<u32>(e + lane, count, 96);
        store<u32>(work + (wsp << 3), ci);
        store<u32>(work + (wsp << 3), count, 4);
        wsp++;
        count++;
      }
    }
  }
  return count;
}

/**
 * Copies the boxes of the nodes behind every slot (src, from buildWide) into the `count` wide entries again: after a
 * refit the tree's shape is the same, so the entries' shape stays valid and only their boxes change. Entries are
 * written in order, four nodes transposed into the six rows of each.
 */
export function refreshWide(wide: usize, src: usize, count: u32): void {
  for (let w: u32 = 0; w < count; w++) {
    const s = src + ((<usize>w) << 4);
    const n0 = <usize>load<u32>(s),
      n1 = <usize>load<u32>(s, 4),
      n2 = <usize>load<u32>(s, 8),
      n3 = <usize>load<u32>(s, 12);
    // a = [minX, minY, minZ, maxX], b = [maxY, maxZ, link, meta] of each node.
    const a0 = v128.load(n0),
      a1 = v128.load(n1),
      a2 = v128.load(n2),
      a3 = v128.load(n3);
    const b0 = v128.load(n0, 16),
      b1 = v128.load(n1, 16),
      b2 = v128.load(n2, 16),
      b3 = v128.load(n3, 16);
    const t0 = v128.shuffle<f32>(a0, a1, 0, 4, 1, 5),
      t1 = v128.shuffle<f32>(a2, a3, 0, 4, 1, 5);
    const t2 = v128.shuffle<f32>(a0, a1, 2, 6, 3, 7),
      t3 = v128.shuffle<f32>(a2, a3, 2, 6, 3, 7);
    const u0 = v128.shuffle<f32>(b0, b1, 0, 4, 1, 5),
      u1 = v128.shuffle<f32>(b2, b3, 0, 4, 1, 5);
    const e = wide + <usize>w * WIDE_BYTES;
    v128.store(e, v128.shuffle<f32>(t0, t1, 0, 1, 4, 5));
    v128.store(e, v128.shuffle<f32>(t0, t1, 2, 3, 6, 7), 16);
    v128.store(e, v128.shuffle<f32>(t2, t3, 0, 1, 4, 5), 32);
    v128.store(e, v128.shuffle<f32>(t2, t3, 2, 3, 6, 7), 48);
    v128.store(e, v128.shuffle<f32>(u0, u1, 0, 1, 4, 5), 64);
    v128.store(e, v128.shuffle<f32>(u0, u1, 2, 3, 6, 7), 80);
  }
}
