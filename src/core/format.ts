/**
 * The BVH binary node format, shared by the TypeScript core, the WASM core and the worker.
 *
 * One node is 32 bytes (8 little-endian 32-bit words) in one ArrayBuffer, read through a
 * Float32Array view (bounds) and a Uint32Array view (links) of the same buffer:
 *
 *   word  offset  type  inner node                      leaf node
 *   0     0       f32   min x                           min x
 *   1     4       f32   min y                           min y
 *   2     8       f32   min z                           min z
 *   3     12      f32   max x                           max x
 *   4     16      f32   max y                           max y
 *   5     20      f32   max z                           max z
 *   6     24      u32   index of the RIGHT child        first primitive (offset into primIndices)
 *   7     28      u32   (0 << 2) | splitAxis            (count << 2) | 3
 *
 * Nodes are stored depth-first: the root is node 0 and an inner node's LEFT child is always
 * the node right after it (i + 1), so only the right child's index needs storing.
 * Word 7 packs the primitive count in bits 2..31 (0 for inner nodes, >= 1 for leaves) and
 * the split axis (0 = x, 1 = y, 2 = z) of an inner node in bits 0..1; leaves carry 3 there.
 * A leaf covers primIndices[first .. first + count), and primIndices maps back to triangle
 * indices in input order, so every query reports input-order triangle indices.
 *
 * Bounds are rounded outward to f32: a box never excludes any point of its triangles.
 * An empty mesh has zero nodes. A tree of n triangles with leaf size 1 has exactly 2n - 1 nodes.
 */

export const NODE_BYTES = 32;
export const NODE_WORDS = 8;

export const W_MIN_X = 0;
export const W_MAX_X = 3;
export const W_LINK = 6;
export const W_META = 7;

export const LEAF_AXIS = 3;
export const MAX_LEAF_COUNT = 0x3fffffff;

/** True when the node at `node` (a node index) is a leaf. */
export function isLeaf(u32: Uint32Array, node: number): boolean {
  return u32[node * NODE_WORDS + W_META] >>> 2 !== 0;
}
/** Primitive count of a leaf (0 for an inner node). */
export function primCount(u32: Uint32Array, node: number): number {
  return u32[node * NODE_WORDS + W_META] >>> 2;
}
/** First primitive (offset into primIndices) of a leaf. */
export function firstPrim(u32: Uint32Array, node: number): number {
  return u32[node * NODE_WORDS + W_LINK];
}
/** Right child of an inner node; the left child is node + 1. */
export function rightChild(u32: Uint32Array, node: number): number {
  return u32[node * NODE_WORDS + W_LINK];
}
/** Split axis of an inner node (0, 1, 2), or 3 for a leaf. */
export function splitAxis(u32: Uint32Array, node: number): number {
  return u32[node * NODE_WORDS + W_META] & 3;
}

export function writeLeaf(u32: Uint32Array, node: number, first: number, count: number): void {
  u32[node * NODE_WORDS + W_LINK] = first;
  u32[node * NODE_WORDS + W_META] = ((count << 2) | LEAF_AXIS) >>> 0;
}
export function writeInner(u32: Uint32Array, node: number, right: number, axis: number): void {
  u32[node * NODE_WORDS + W_LINK] = right;
  u32[node * NODE_WORDS + W_META] = axis & 3;
}
