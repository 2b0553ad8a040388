// Entry point of the WASM core (AssemblyScript). Compiled by src/wasm/ensure-built.mjs to
// src/wasm/build/bvh.wasm; the JS glue is src/wasm/wasm-core.ts. Every export works on raw
// pointers into linear memory laid out by the glue.
export { heapBase, ensureMemory } from './memory';
export { gatherTriangles, traceClosest, traceAny } from './trace';
export { refitNodes } from './refit';
export { prepareTriangles, beginBuild, lastMaxDepth } from './build-common';
export { buildMedian } from './build-median';
