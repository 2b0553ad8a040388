// Linear-memory management for the WASM core. The JS glue (src/wasm/wasm-core.ts) lays out every
// buffer itself from heapBase(); this module only reports where free memory starts and grows it.
// No allocator runs inside WASM: with `--runtime stub` and no `new`, nothing else touches the heap.

/** First free byte after static data, 16-byte aligned so SIMD loads of node boxes stay aligned. */
export function heapBase(): usize {
  return (__heap_base + 15) & ~(<usize>15);
}

/**
 * Make linear memory at least `bytes` long. Returns the memory size in 64 KiB pages after growing,
 * or -1 when memory.grow refuses (the page cannot get that much), which the JS glue turns into
 * "mesh too large for WASM memory: needs N MiB".
 */
export function ensureMemory(bytes: f64): i32 {
  const have = <f64>memory.size() * 65536.0;
  if (bytes <= have) return memory.size();
  const pages = Math.ceil((bytes - have) / 65536.0);
  if (pages > 65536.0) return -1;
  if (memory.grow(<i32>pages) < 0) return -1;
  return memory.size();
}
