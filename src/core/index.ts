/**
 * BVH core public API (pure TypeScript: no DOM, no three.js).
 *
 * Building
 *   validateMesh(mesh): void                       throws MeshError naming the first bad vertex or index
 *   buildBVH(mesh, options?): BVH                  validates first; options.strategy 'median' | 'sah-sweep' |
 *                                                  'sah-binned' (default) | 'lbvh'; maxLeafSize (4), bins (16),
 *                                                  costTraversal / costTriangle (1, 1), onProgress, recorder
 *   The tree uses the flat format of format.ts (32 B/node, depth-first, left child = i + 1); primIndices maps leaf
 *   order to input triangle indices; leafTriangles (optional) is a leaf-ordered vertex copy the first query makes.
 *   median and sah-binned follow exact "Mirror rules" (top of build/median.ts, build/sah-binned.ts) for the WASM
 *   builders; lbvh is mirrored step by step (src/wasm/assembly/build-lbvh.ts). Leaves list their triangles in
 *   ascending index order in every builder.
 *
 * Queries (results always report INPUT-order triangle indices; ties at equal t go to the lowest index)
 *   closestHit(bvh, mesh, ray, hit, options?): boolean   fills hit {t, prim, u, v}; prim -1, t Infinity on a miss
 *   anyHit(bvh, mesh, ray, options?): boolean
 *   traceClosestBatch(bvh, mesh, rays, outT, outPrim, options?): number   6 doubles per ray (Float64Array), f64 t, tMin 0, tMax Infinity
 *   options.triangle 'watertight' (default, Woop et al. 2013) | 'moller'; options.counters are ADDED to.
 *   A NaN or infinite ray component, a zero direction or tMin > tMax is a miss. Hits have finite t in
 *   [tMin, tMax]; zero-area triangles never hit.
 *   bruteForceClosestHit / bruteForceAnyHit: the reference the tests compare against.
 *
 * Teaching variants (the lessons' pitfalls; TS core only)
 *   buildBVH(mesh, { strategy: 'median', coincidentFallback: false })   a node of coincident centroids stays one leaf
 *   recordTraversal(..., { unpaddedBoxes | farFirst | noClosestHitPruning })   (record/traverse.ts)
 *
 * Wide BVHs (wide.ts)
 *   collapseWide(bvh, width 2..8): WideBVH          children per node up to `width`, 32 B per child slot
 *   wideClosestHit(wide, bvh, mesh, ray, hit, counters?)   same answer as closestHit; box tests and node fetches
 *
 * Maintenance and metrics
 *   refit(bvh, mesh): { sahCost, buildSahCost, qualityRatio }   O(n) bottom-up after vertices move
 *   sahCost(bvh): number                           normalized by the root area (see metrics.ts)
 *   computeMetrics(bvh): BVHMetrics
 *
 * Instances (two-level BVH, instances.ts and query/instances.ts)
 *   createInstanceScene(blases, blasOf, transforms, tlasOptions?, builder?): InstanceScene   TLAS over instance boxes
 *   setInstanceTransforms(scene, transforms, builder?)   per-frame: check, invert, rebuild only the TLAS
 *   closestHitInstances(scene, ray, hit, options?) / anyHitInstances   hit {t (world), prim, instance, u, v}
 *   Transforms are row-major 3x4 object-to-world; NaN, infinite or singular ones throw InstanceError naming the
 *   instance.
 *
 * Primitives (shared with instrumented traversals in src/core/record/)
 *   new PreparedRay(); prepareRay(pr, ox, oy, oz, dx, dy, dz, tMin, tMax, sceneScale(bvh)): boolean; farLimit(best)
 *   intersectRayAABB(pr, f32, wordOffset, limit): entry t or Infinity (box grown by the ray's pad, see ray.ts)
 *   intersectRayTriangleWatertight / intersectRayTriangleMoller(pr, tMax, verts, a, b, c): boolean (pr.t/u/v)
 *
 * Proximity queries (collision, culling, nearest point; pure TS, exact or exactly equal to their brute force)
 *   collide(bvhA, meshA, bvhB, meshB, transform | null, options?): Uint32Array   intersecting triangle pairs [i, j, ...]
 *                                                  sorted (i in A); transform = B's 3x4 row-major placement; options
 *                                                  first (early out), counters, recorder (CollideRecorder)
 *   trianglesIntersect(t1, o1, t2, o2): boolean    exact closed triangle-triangle test (degenerate ones included)
 *   orient3d / orient2d / planeSign                exact signs (filtered, BigInt fallback)
 *   frustumCull(bvh, mesh, planes, options?): Uint32Array   conservative visible set; frustumPlanesFromMatrix(m)
 *   nearestPoint(bvh, mesh, x, y, z, hit, options?): boolean   closest point, hit {prim, distance, x, y, z}
 *   trianglesWithin(bvh, mesh, x, y, z, radius, options?): Uint32Array   every triangle within radius, ascending
 *   bruteForceCollide / bruteForceCull / bruteForceNearest / bruteForceWithin: the references
 */
export { MeshError } from './errors';
export type { MeshErrorKind } from './errors';
export { validateMesh, triangleCountOf } from './validate';
export { buildBVH } from './build/index';
export { closestHit, anyHit, traceClosestBatch, sceneScale } from './query/traverse';
export type { Ray, Hit, TraversalCounters, QueryOptions } from './query/traverse';
export { bruteForceClosestHit, bruteForceAnyHit } from './query/brute';
export { PreparedRay, prepareRay, farLimit, TWO_GAMMA3 } from './query/ray';
export {
  intersectRayAABB,
  intersectRayTriangleWatertight,
  intersectRayTriangleMoller,
  isZeroAreaTriangle,
} from './query/primitives';
export { refit } from './refit';
export { collapseWide, wideClosestHit, WIDE_SLOT_BYTES } from './wide';
export type { WideBVH, WideCounters } from './wide';
export {
  createInstanceScene,
  setInstanceTransforms,
  buildTlas,
  flattenInstances,
  instancedTriangleCount,
  InstanceError,
  TRANSFORM_FLOATS,
  DEFAULT_TLAS_OPTIONS,
  tlasBuilderTS,
} from './instances';
export type { Blas, InstanceScene, TlasBuilder } from './instances';
export { closestHitInstances, anyHitInstances } from './query/instances';
export type { InstanceHit, InstanceCounters, InstanceQueryOptions } from './query/instances';
export type { RefitResult } from './refit';
export { sahCost, computeMetrics } from './metrics';
export type { BVHMetrics } from './metrics';
export * from './format';
export type { Mesh, Strategy, TriangleTest, BuildOptions, BVH, BuildRecorder, SplitKind } from './types';
export { collide, transformPoint, validateTransform, sortedPairs } from './query/collide';
export type { Transform3x4, CollideOptions, CollideCounters } from './query/collide';
export { trianglesIntersect } from './query/tri-tri';
export { orient3d, orient2d, planeSign, exactStats } from './query/exact';
export {
  frustumCull,
  frustumPlanesFromMatrix,
  classifyBox,
  triangleBox,
  validatePlanes,
  BOX_INSIDE,
  BOX_STRADDLING,
} from './query/cull';
export type { CullOptions, CullCounters } from './query/cull';
export { nearestPoint, trianglesWithin, closestPointOnTriangle } from './query/nearest';
export type { NearestHit, NearestOptions, NearestCounters } from './query/nearest';
export { bruteForceCollide, bruteForceCull, bruteForceNearest, bruteForceWithin } from './query/proximity-brute';
export type { CollideRecorder, CullRecorder, NearestRecorder } from './record/query-recorders';
export { CULL_INSIDE, CULL_OUTSIDE, CULL_STRADDLING } from './record/query-recorders';
