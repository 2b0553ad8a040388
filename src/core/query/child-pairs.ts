/**
 * Traversal-side copy of a tree's inner nodes ("child pairs"): one 64-byte entry per inner node holding BOTH
 * children's boxes and links, so visiting an inner node reads one cache line instead of two nodes (the right child
 * of a depth-first tree sits far away in memory). Same idea as the WASM core's entries (src/wasm/assembly/aux.ts),
 * laid out for scalar TypeScript:
 *
 *   word  0..5   f32  left child box as min x, max x, min y, max y, min z, max z  (axis a: min 2a, max 2a + 1)
 *   word  6      u32  left ref:  the child's entry index if inner, its first primitive if a leaf
 *   word  7      u32  left meta: the child's word 7 (count << 2 | axis), so meta >= 4 marks a leaf
 *   word  8..13  f32  right child box, same order
 *   word 14, 15  u32  right ref, right meta
 *
 * With min and max of an axis side by side, the far plane's word is the near plane's XOR 1, and every word of an
 * entry (16-word aligned) is the entry's first word OR a small constant: the traversal needs no overflow-checked
 * additions. Entries follow the depth-first order of the inner nodes (the root's entry is 0); one extra entry at
 * the end holds only the root's ref and meta (words 6, 7), so the root is visited like any child.
 *
 * The boxes are the node format's f32 values, unchanged, so a traversal over the entries computes exactly what it
 * computed over the nodes (same hits, same counters). Derived data only: the canonical tree stays in the node
 * format (format.ts), and the entries are remade when the tree's node buffer is replaced (see `source`). They are
 * NOT remade when the boxes are rewritten in place (refit): see invalidateTraversalCache in traverse.ts.
 */
import type { BVH } from '../types';

export const PAIR_WORDS = 16;

export interface ChildPairs {
  f32: Float32Array;
  u32: Uint32Array;
  /** Word of the root's ref in the extra last entry (its meta follows). */
  rootSlot: number;
  /** The node bounds the entries were copied from and their node count: a different one means a different tree. */
  source: Float32Array;
  nodeCount: number;
}

/** ref of a child node: its entry index if inner, its first primitive if a leaf. */
function refOf(nu32: Uint32Array, map: Uint32Array, node: number): number {
  return nu32[node * 8 + 7] >= 4 ? nu32[node * 8 + 6] : map[node];
}

function copyBox(nf32: Float32Array, node: number, f32: Float32Array, at: number): void {
  const o = node * 8;
  f32[at] = nf32[o];
  f32[at + 1] = nf32[o + 3];
  f32[at + 2] = nf32[o + 1];
  f32[at + 3] = nf32[o + 4];
  f32[at + 4] = nf32[o + 2];
  f32[at + 5] = nf32[o + 5];
}

/** Builds the entries of `bvh`: O(nodes), 64 bytes per inner node (+ 64). */
export function buildChildPairs(bvh: BVH): ChildPairs {
  const n = bvh.nodeCount;
  const nu32 = bvh.u32;
  const nf32 = bvh.f32;
  // Entry index of every inner node, in depth-first order.
  const map = new Uint32Array(n);
  let inner = 0;
  for (let i = 0; i < n; i++) if (nu32[i * 8 + 7] < 4) map[i] = inner++;
  const buffer = new ArrayBuffer((inner + 1) * PAIR_WORDS * 4);
  const f32 = new Float32Array(buffer);
  const u32 = new Uint32Array(buffer);
  for (let i = 0; i < n; i++) {
    if (nu32[i * 8 + 7] >= 4) continue;
    const e = map[i] * PAIR_WORDS;
    const l = i + 1;
    const r = nu32[i * 8 + 6];
    copyBox(nf32, l, f32, e);
    u32[e + 6] = refOf(nu32, map, l);
    u32[e + 7] = nu32[l * 8 + 7];
    copyBox(nf32, r, f32, e + 8);
    u32[e + 14] = refOf(nu32, map, r);
    u32[e + 15] = nu32[r * 8 + 7];
  }
  const rootSlot = inner * PAIR_WORDS + 6;
  if (n > 0) {
    u32[rootSlot] = refOf(nu32, map, 0);
    u32[rootSlot + 1] = nu32[7];
  }
  return { f32, u32, rootSlot, source: nf32, nodeCount: n };
}
