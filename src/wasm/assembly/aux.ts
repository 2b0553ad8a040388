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
