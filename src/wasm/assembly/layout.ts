// Byte offsets of the shared node format (mirrors src/core/format.ts: 32 B/node, word 6 link, word 7 meta).
export const NODE_BYTES: usize = 32;
export const W_LINK_OFF: usize = 24;
export const W_META_OFF: usize = 28;
export const LEAF_AXIS: u32 = 3;
