// Entry point of the WASM core (AssemblyScript). Compiled by src/wasm/ensure-built.mjs to
// src/wasm/build/bvh.wasm; the JS glue is src/wasm/wasm-core.ts. Every export works on raw
// pointers into linear memory laid out by the glue.
export { heapBase, ensureMemory } from './memory';
export {
  gatherTriangles,
  traceClosest,
  traceClosestCounted,
  traceAny,
  traceAnyCounted,
  traceInterleaved,
  interleavedStackBytes,
  counter,
  setAux,
  setWide,
  setSimdBoxes,
  touchSinkValue,
} from './trace';
export { traceRays, heatmapRows } from './rays';
export { refitFromLeafIndices, leafVertexIndices, firstNonFinite, sahCostOf } from './refit';
export { prepareRecords, extractPrims, beginBuild, lastMaxDepth } from './build-common';
export { buildMedian } from './build-median';
export { buildBinned, binnedScratchBytes } from './build-binned';
export { buildLbvh, lbvhScratchBytes } from './build-lbvh';
export { buildAux, buildWide, refreshWide, wideBound } from './aux';
export { instanceRecords, invertTransforms, traceInstances } from './instances';
export { transformB, collidePairs, nearestPoints, trianglesWithin, proximityCounter } from './proximity';
