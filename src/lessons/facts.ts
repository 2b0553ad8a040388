/**
 * The live facts a lesson's narration, questions and tasks read: every number is measured on the scene and ray of
 * the step on screen (measure.ts computes them in the lessons worker with the TS core, on the same tree the page
 * draws), never written into a lesson. A fact that cannot be computed for the current state is absent, and a
 * sentence that names an absent fact is not shown.
 */
import type { MortonSplit } from './morton2d';

/** Extra measurements a step can ask for (they cost time, so only the steps that need them run them). */
export type MeasureKind =
  /** Nanoseconds per ray/triangle test, measured by brute-forcing rays against the mesh (1080p arithmetic). */
  | 'frame'
  /** The traversal variants: far child first, no closest-hit pruning, both. */
  | 'variants'
  /** SAH cost curve over every candidate plane at the root (sorted sweep, 8 and 16 bins), and a leaf that stayed. */
  | 'sah'
  /** Root split search timed three ways (naive O(n^2), sorted sweep, bins), and full builds timed with their SAH cost. */
  | 'builds'
  /** SAH vs median trace speed: the same rays through both trees, timed side by side (TS core and WASM core). */
  | 'speed'
  // Second half (measure-pitfalls.ts): the pitfalls failing then fixed, wide BVHs, the FAQ's extras.
  /** Rays aimed exactly at shared edges: unpadded vs padded boxes, Moller-Trumbore vs watertight. */
  | 'edges'
  /** The median build without and with the fallback for coincident centroids. */
  | 'fan'
  /** Sibling overlap of the tree and the rays that descend both children. */
  | 'overlap'
  /** Stack depth rays need against the depth bound. */
  | 'stack'
  /** The mesh drifting apart under always-refit, against a rebuild and a threshold policy. */
  | 'drift'
  /** The tree collapsed to 4 and 8 children. */
  | 'wide'
  /** Leaf references per triangle, ns per box vs triangle test, a nearest-point query's tests. */
  | 'faq'
  // Second half (measure-lbvh.ts, measure-structures.ts): LBVH, BVH vs space partitions.
  /** Morton codes of the centroids seen from above, their sorted order and the LBVH splits (flat scenes). */
  | 'morton'
  /** LBVH vs binned SAH: builds timed side by side, SAH cost and tests per ray of both trees. */
  | 'lbvh'
  /** kd-tree, grid and quadtree of the scene seen from above against the BVH: references, straddlers, overlap. */
  | 'structures'
  /** Two levels on the instance scene at the frame shown: BLAS per mesh, TLAS, flat BVH, rebuilt side by side. */
  | 'instances'
  /** Broad-phase collision at the collision effect's frame (mesh B placed by its transform), against n x m. */
  | 'collision'
  /** Frustum culling with the culling effect's second camera at the frame, against brute force. */
  | 'culling'
  /** Nearest point to the nearest-point effect's probe at the frame, against brute force. */
  | 'nearest'
  /** Refit vs rebuild on the step's mesh under the breathing twist of the motion effect, with the state's threshold. */
  | 'motion';

/** Every fact by name, with what it means (docs/lessons.md lists them from here). */
export const FACT_DOCS = {
  triangles: 'triangles in the mesh',
  nodes: 'nodes in the tree',
  leaves: 'leaves in the tree',
  inner: 'inner nodes',
  twoLeavesMinusOne: '2 * leaves - 1',
  twoTrianglesMinusOne: '2 * triangles - 1 (one triangle per leaf)',
  maxDepth: 'depth of the deepest leaf (root = 0)',
  meanLeafDepth: 'mean leaf depth',
  log2Triangles: 'log2 of the triangle count',
  log2Leaves: 'log2 of the leaf count',
  nodeBytes: 'bytes of the node buffer (its byteLength)',
  bytesPerNode: 'node buffer bytes / nodes',
  treeMB: 'node buffer in MB',
  sahCost: 'SAH cost of the tree',
  leafSize: 'largest leaf size allowed by the build',
  rootSplitAxis: 'axis the root is split on (0 x, 1 y, 2 z)',
  rootMinX: 'root box min x',
  rootMaxX: 'root box max x',
  rootMinZ: 'root box min z',
  rootMaxZ: 'root box max z',
  mbFor10M: 'MB of nodes for a 10-million-triangle mesh with this tree shape (nodes per triangle * bytes per node)',
  // the ray
  rayValid: '1 when the step has a ray',
  hit: '1 when the ray hits a triangle, else 0',
  hitPrim: 'the triangle hit',
  hitT: 'distance to the hit',
  rootHit: '1 when the ray enters the root box',
  boxTests: 'box tests of the ray',
  triangleTests: 'triangle tests of the ray',
  nodesVisited: 'nodes the ray visited',
  testsTotal: 'box + triangle tests',
  bruteTests: 'triangle tests brute force does for one ray (= triangles)',
  reduction: 'brute-force tests / BVH tests, for this ray',
  prunedMissed: 'subtrees skipped because their box was missed',
  prunedBeyond: 'subtrees skipped because they start beyond the closest hit',
  trianglesSkipped: 'triangles never tested (both reasons)',
  trianglesSkippedMissed: 'triangles skipped in missed boxes',
  trianglesSkippedBeyond: 'triangles skipped beyond the closest hit',
  skippedPct: 'trianglesSkipped as a percentage of triangles',
  maxStackDepth: 'deepest the traversal stack got',
  biggestPrunedNode: 'the skipped subtree holding the most triangles (its root node)',
  biggestPrunedTriangles: 'triangles in that subtree',
  biggestBeyondNode: 'the biggest subtree skipped because it starts beyond the closest hit (its root node)',
  biggestBeyondTriangles: 'triangles in that subtree',
  firstChild: 'the child of the root the ray visits first (-1 if none)',
  secondChild: 'the other child of the root',
  rootLeft: 'left child of the root',
  rootRight: 'right child of the root',
  bothRootChildren: '1 when the ray visits both children of the root',
  // the slab test of the ray against the root box (textbook test, slab.ts)
  slabHit: '1 when the slab test says the ray meets the root box',
  slabEnter: 'entry t into the root box (hit only)',
  slabExit: 'exit t from the root box (hit only)',
  slabXNear: 'x slab entry t (after the swap)',
  slabXFar: 'x slab exit t',
  slabZNear: 'z slab entry t',
  slabZFar: 'z slab exit t',
  slabXSwapped: '1 when the x interval was swapped (ray toward -x)',
  slabZSwapped: '1 when the z interval was swapped',
  slabXParallel: '1 when the ray is parallel to the x slab',
  slabZParallel: '1 when the ray is parallel to the z slab',
  // 1080p arithmetic
  pixels1080: 'pixels in a 1920 x 1080 frame',
  bruteFrameTests: 'triangle tests for one brute-force 1080p frame',
  bvhFrameTests: 'tests for one 1080p frame if every ray cost what this one did',
  nsPerTest: 'measured nanoseconds per brute-force ray/triangle test in this browser',
  bruteFrameSeconds: 'bruteFrameTests * nsPerTest, in seconds',
  bvhFrameMs: 'bvhFrameTests * nsPerTest, in milliseconds (box tests counted like triangle tests)',
  // variants
  farFirstBoxTests: 'box tests with the far child first',
  noPruneBoxTests: 'box tests without closest-hit pruning',
  bothVariantsBoxTests: 'box tests with both mistakes',
  farFirstExtra: 'farFirstBoxTests / boxTests',
  noPruneExtra: 'noPruneBoxTests / boxTests',
  variantRays: 'rays sampled for the averages below',
  meanBoxTests: 'mean box tests per ray, near first with pruning',
  meanFarFirstBoxTests: 'mean box tests per ray, far first',
  meanNoPruneBoxTests: 'mean box tests per ray, no closest-hit pruning',
  meanBothBoxTests: 'mean box tests per ray, both mistakes',
  toggledBoxTests: 'box tests of this ray with the toggles the learner set',
  // SAH at the root
  sahAxis: 'axis of the root split search (0 x, 1 y, 2 z)',
  sahCandidates: 'candidate planes on that axis (sorted sweep)',
  sahBestIndex: 'how many triangles go left at the cheapest plane',
  sahBestCost: 'SAH cost of the cheapest plane',
  sahLeafCost: 'cost of making the root a leaf',
  sahMedianCost: 'SAH cost of the median plane',
  sahBin8Cost: 'cheapest cost with 8 bins',
  sahBin16Cost: 'cheapest cost with 16 bins',
  sahBestPosition: 'position of the cheapest plane on its axis',
  sahOutlierSide: '1 when the cheapest plane leaves exactly one object part on one side',
  keptLeaves: 'leaves of 2+ triangles where splitting did not pay',
  keptLeafCount: 'triangles in one such leaf',
  keptLeafCost: 'its cost as a leaf',
  keptLeafSplitCost: 'its cheapest split cost',
  // build timings
  naiveRootMs: 'root split search, naive O(n^2) (ms)',
  sweepRootMs: 'root split search, sorted sweep (ms)',
  bin8RootMs: 'root split search, 8 bins (ms)',
  bin16RootMs: 'root split search, 16 bins (ms)',
  naiveOverSweep: 'naiveRootMs / sweepRootMs',
  sweepBuildMs: 'full sah-sweep build (ms)',
  bin8BuildMs: 'full build with 8 bins (ms)',
  bin16BuildMs: 'full build with 16 bins (ms)',
  medianBuildMs: 'full median build (ms)',
  sweepSah: 'SAH cost of the sah-sweep tree',
  bin8Sah: 'SAH cost of the 8-bin tree',
  bin16Sah: 'SAH cost of the 16-bin tree',
  medianSah: 'SAH cost of the median tree',
  bin8Loss: 'bin8Sah / sweepSah - 1, in percent',
  // speed
  speedRays: 'rays per timed round',
  sahMrays: 'SAH tree: million rays per second (median of rounds)',
  medianMrays: 'median tree: million rays per second',
  speedRatio: 'SAH speed / median speed (median of per-round ratios)',
  speedRatioLo: 'lowest per-round ratio',
  speedRatioHi: 'highest per-round ratio',
  speedRounds: 'timed rounds',
  sahTestsPerRay: 'SAH tree: box + triangle tests per ray',
  medianTestsPerRay: 'median tree: box + triangle tests per ray',
  testsRatio: 'medianTestsPerRay / sahTestsPerRay',
  // second half (measure-pitfalls.ts)
  edgeRays: 'rays aimed exactly (f64) at points of shared edges (each must hit at t = 1)',
  unpaddedLeaks: "of those, rays the article's unpadded slab test lets through (a miss or a hit behind the edge)",
  paddedLeaks: 'rays the padded box test lets through',
  unpaddedLeakPct: 'unpaddedLeaks as a percentage of edgeRays',
  mollerLeaks: 'rays Moller-Trumbore lets through',
  watertightLeaks: 'rays the watertight test lets through',
  mollerLeakPct: 'mollerLeaks as a percentage of edgeRays',
  rayUnpaddedHit: "1 when the step's ray hits with unpadded boxes",
  rayMollerHit: "1 when the step's ray hits with Moller-Trumbore",
  fanRays: 'seeded rays the fan figures average over',
  noFallbackDepth: 'depth of the median tree without the coincident-centroid fallback',
  fallbackDepth: 'depth with the fallback',
  noFallbackNodes: 'nodes without the fallback',
  fallbackNodes: 'nodes with the fallback',
  noFallbackLargestLeaf: 'largest leaf without the fallback (triangles)',
  fallbackLargestLeaf: 'largest leaf with the fallback',
  noFallbackBoxTests: 'box tests per ray without the fallback',
  fallbackBoxTests: 'box tests per ray with the fallback',
  noFallbackTriTests: 'triangle tests per ray without the fallback',
  fallbackTriTests: 'triangle tests per ray with the fallback',
  noFallbackTests: 'box + triangle tests per ray without the fallback',
  fallbackTests: 'box + triangle tests per ray with the fallback',
  rootOverlapPct: "overlap of the root's two children, % of the root box (volume; area for a flat scene)",
  overlappingNodes: 'inner nodes whose children overlap',
  meanOverlapPct: 'mean sibling overlap over inner nodes, % of their parent box',
  overlapRays: 'seeded rays the overlap figures average over',
  bothPerRay: 'inner nodes per ray where the ray descended into both children',
  rootBothPct: '% of rays that descended into both children of the root',
  overlapBoxTests: 'box tests per ray over those rays',
  stackRays: 'seeded rays traced for the stack figures',
  stackMaxNeeded: 'the deepest the explicit stack got over those rays',
  stackMeanNeeded: 'mean over rays of the deepest stack each needed',
  recursionMaxCalls: 'the deepest a recursive traversal would nest (calls), over those rays',
  stackBound: "the fixed stack size that always suffices: the tree's depth",
  driftFrames: 'frames of the drift measured (60 a second)',
  driftSeconds: 'seconds of drift measured',
  driftQuality: 'SAH cost / SAH cost at the last build after always-refit',
  driftBoxStart: 'box tests per ray before the drift',
  driftBoxEnd: 'box tests per ray after the drift, refit only',
  driftBoxRebuilt: 'box tests per ray after the drift, rebuilt',
  driftRefitMs: 'median refit time per frame (ms)',
  driftRefitMsLo: 'fastest refit of the drift (ms)',
  driftRefitMsHi: 'slowest refit of the drift (ms)',
  driftRebuildMs: 'median rebuild of the drifted mesh over driftRounds rounds (ms)',
  driftRebuildMsLo: 'fastest of those rebuilds (ms)',
  driftRebuildMsHi: 'slowest of those rebuilds (ms)',
  driftRounds: 'rounds of the side-by-side rebuild and refit timing of the last frame',
  driftSideRefitMs: 'median refit of the last frame, timed in the same rounds as the rebuilds (ms)',
  driftRefitVisits: "one refit's reads: each leaf's triangles and each inner node's two child boxes",
  driftRebuildVisits: "one rebuild's triangle passes, at least: each triangle at each node above it",
  rebuildOverRefitVisits: 'driftRebuildVisits / driftRefitVisits',
  driftPolicyQuality: "quality ratio of the threshold policy's tree at that frame",
  driftPolicyBoxTests: "box tests per ray of the threshold policy's tree at that frame",
  driftThreshold: 'quality ratio at which the threshold policy rebuilds',
  driftRebuilds: 'rebuilds the threshold policy made over the drift',
  driftFirstRebuildSecond: "second of the threshold policy's first rebuild",
  wideRays: 'seeded rays the wide figures average over',
  binaryLevels: 'depth of the binary tree (deepest leaf)',
  binaryInner: 'inner nodes of the binary tree',
  binaryBytes: "bytes of the binary tree's nodes",
  binaryBoxTests: 'box tests per ray, binary',
  binaryFetches: 'nodes fetched per ray, binary (inner nodes entered)',
  wide4Levels: 'depth of the 4-wide tree',
  wide4Nodes: 'nodes of the 4-wide tree',
  wide4Bytes: 'bytes of the 4-wide tree (32 B per child slot)',
  wide4Fill: '% of the 4-wide child slots in use',
  wide4BoxTests: 'box tests per ray, 4-wide',
  wide4Fetches: 'nodes fetched per ray, 4-wide',
  wide8Levels: 'depth of the 8-wide tree',
  wide8Nodes: 'nodes of the 8-wide tree',
  wide8Bytes: 'bytes of the 8-wide tree',
  wide8Fill: '% of the 8-wide child slots in use',
  wide8BoxTests: 'box tests per ray, 8-wide',
  wide8Fetches: 'nodes fetched per ray, 8-wide',
  minLeafRefs: 'fewest leaves any triangle is referenced by',
  maxLeafRefs: 'most leaves any triangle is referenced by',
  nsPerBoxTest: 'measured ns per box (slab) test (median of costRounds rounds)',
  nsPerBoxTestLo: 'fastest round of the box tests (ns per test)',
  nsPerBoxTestHi: 'slowest round of the box tests (ns per test)',
  nsPerTriangleTest: 'measured ns per watertight triangle test (median of costRounds rounds)',
  nsPerTriangleTestLo: 'fastest round of the triangle tests (ns per test)',
  nsPerTriangleTestHi: 'slowest round of the triangle tests (ns per test)',
  costRounds: 'rounds of the box and triangle test timing',
  costRays: 'seeded rays the tests per ray are counted over',
  faqBoxTests: 'box tests per ray over those rays',
  faqTriTests: 'triangle tests per ray over those rays',
  boxesPerTriangleTest: 'faqBoxTests / faqTriTests',
  boxTimePct: "% of a ray's test time spent on boxes (the counts times the measured ns)",
  triOverBoxCost: 'nsPerTriangleTest / nsPerBoxTest',
  costSink: '1 when the timed tests found hits (keeps the timing loop honest)',
  nearestPoints: 'seeded points queried for the nearest triangle',
  nearestTriTests: 'triangles tested per nearest-point query',
  nearestBoxTests: 'boxes tested per nearest-point query',
  // LBVH: Morton codes seen from above (morton2d.ts)
  mortonPoints: 'centroids given a Morton code',
  mortonCells: 'cells per axis of the quantization grid',
  mortonRootBit: 'the highest bit where the first and last sorted codes differ (the root split; bit 19 = top x bit)',
  mortonRootAxis: 'axis of that bit (0 x, 2 z)',
  mortonRootLeft: 'triangles before the root split in Morton order',
  mortonRootRight: 'triangles after it',
  mortonRootCut: 'coordinate of the root cut on its axis',
  mortonRootBalance: '|left - right| at the root split',
  mortonSplits: 'splits in the LBVH tree',
  mortonEqualSplits: 'splits where every code of the range was equal (split in the middle)',
  mortonDepth: 'levels of splits in the LBVH tree',
  // LBVH vs binned SAH, timed
  lbvhBuildMs: 'LBVH build (ms, median of rounds)',
  binnedBuildMs: 'binned SAH build, 16 bins (ms, median of rounds)',
  lbvhBuildLo: 'fastest LBVH round (ms)',
  lbvhBuildHi: 'slowest LBVH round (ms)',
  binnedBuildLo: 'fastest binned SAH round (ms)',
  binnedBuildHi: 'slowest binned SAH round (ms)',
  lbvhRounds: 'timed rounds of each build',
  lbvhBuildSpeedup: 'binnedBuildMs / lbvhBuildMs',
  lbvhBuildSpeedupLo: 'lowest per-round binned ms / LBVH ms (the two builds of a round run back to back)',
  lbvhBuildSpeedupHi: 'highest per-round binned ms / LBVH ms',
  lbvhBuildWork: 'one LBVH build: steps counted from its tree (build-work.ts: triangle and bucket reads per pass)',
  binnedBuildWork: 'one binned SAH build: steps counted from its tree (triangle reads per pass, bin reads per sweep)',
  lbvhWorkRatio: 'binnedBuildWork / lbvhBuildWork',
  lbvhSah: 'SAH cost of the LBVH tree',
  binnedSah: 'SAH cost of the binned SAH tree',
  lbvhSahLoss: 'lbvhSah / binnedSah - 1, in percent',
  lbvhTestRays: 'seeded rays traced through both trees',
  lbvhTestsPerRay: 'LBVH tree: box + triangle tests per ray',
  binnedTestsPerRay: 'binned SAH tree: box + triangle tests per ray',
  lbvhTestsRatio: 'lbvhTestsPerRay / binnedTestsPerRay',
  // BVH vs space partitions, seen from above (structures2d.ts)
  kdRefs: 'kd-tree: triangle references summed over its leaves',
  kdCells: 'kd-tree leaves',
  kdEmpty: 'kd-tree leaves with no triangle',
  kdStraddlers: 'kd-tree: triangles in more than one leaf',
  kdMaxCells: 'kd-tree: the most leaves one triangle is in',
  kdRefsPerTri: 'kd-tree references per triangle',
  kdOverlapPairs: 'kd-tree: pairs of cells that overlap (counted; space partitions have none)',
  gridRefs: 'grid: triangle references summed over its cells',
  gridCells: 'grid cells',
  gridEmpty: 'grid cells with no triangle',
  gridStraddlers: 'grid: triangles in more than one cell',
  gridMaxCells: 'grid: the most cells one triangle is in',
  gridRefsPerTri: 'grid references per triangle',
  gridOverlapPairs: 'grid: pairs of cells that overlap (counted; space partitions have none)',
  quadRefs: 'quadtree: triangle references summed over its leaves',
  quadCells: 'quadtree leaves',
  quadEmpty: 'quadtree leaves with no triangle',
  quadStraddlers: 'quadtree: triangles in more than one leaf',
  quadMaxCells: 'quadtree: the most leaves one triangle is in',
  quadRefsPerTri: 'quadtree references per triangle',
  quadOverlapPairs: 'quadtree: pairs of cells that overlap (counted; space partitions have none)',
  bvhRefs: 'BVH: triangle references summed over its leaves',
  bvhStraddlers: 'BVH: triangles in more than one leaf',
  bvhSiblingPairs: 'BVH: sibling pairs (inner nodes)',
  bvhOverlapPairs: 'BVH: sibling pairs whose boxes overlap (seen from above)',
  bvhOverlapPct: 'BVH: summed sibling overlap area / root box area, in percent',
  // beyond rays (measure-beyond.ts): each on the frame its effect shows
  queryFrame: "the frame of the query or instance scene measured (the state's motionFrame)",
  scenePlaying: '1 while the query or instance scene plays (the lesson UI sets it; the facts stay those of queryFrame)',
  queryPlaced: '1 when the learner placed the point (probe, centre of B, eye), 0 on the path',
  collideCenterX: "x of mesh B's centre at that frame",
  collideCenterY: "y of mesh B's centre",
  collideCenterZ: "z of mesh B's centre",
  collidePairs: 'intersecting triangle pairs between A and B at that frame',
  collideBoxPairs: 'box pairs the two-tree descent tested',
  collideTriPairs: 'triangle pairs it tested',
  collideBrutePairs: 'triangle pairs brute force tests (n x m)',
  collideSaving: 'collideBrutePairs / (box pairs + triangle pairs tested)',
  cullEyeX: "x of the second camera's eye at that frame",
  cullEyeY: "y of the second camera's eye",
  cullEyeZ: "z of the second camera's eye",
  cullVisible: 'triangles kept by frustum culling (possibly visible)',
  cullBruteVisible: 'triangles brute force keeps (every triangle box against the six planes)',
  cullNodes: 'node boxes classified against the frustum',
  cullTriTests: 'triangle boxes classified (in straddling leaves)',
  cullAccepted: 'triangles accepted whole under an inside node',
  cullTests: 'cullNodes + cullTriTests',
  cullAgree: '1 when the culled set equals brute force',
  probeX: 'x of the nearest-point probe at that frame',
  probeY: 'y of the probe',
  probeZ: 'z of the probe',
  probeDistance: 'distance from the probe to the mesh (the tree query)',
  probePrim: 'the closest triangle',
  probeBruteDistance: 'the same distance by brute force (every triangle)',
  probeBoxTests: 'boxes tested for the probe',
  probeTriTests: 'triangles tested for the probe',
  probeAgree: '1 when the tree query and brute force find the same distance',
  // two-level BVH (measure-instances.ts): the instance scene at the frame shown, TS core
  rockTriangles: 'triangles of the rock mesh (its BLAS, object space)',
  rockNodes: "nodes of the rock's BLAS",
  rockBuildMs: "the rock's BLAS build (ms)",
  rockInstances: 'instances of the rock',
  teapotTriangles: 'triangles of the teapot mesh',
  teapotNodes: "nodes of the teapot's BLAS",
  teapotBuildMs: "the teapot's BLAS build (ms)",
  teapotInstances: 'instances of the teapot',
  bunnyTriangles: 'triangles of the bunny mesh',
  bunnyNodes: "nodes of the bunny's BLAS",
  bunnyBuildMs: "the bunny's BLAS build (ms)",
  bunnyInstances: 'instances of the bunny',
  blasCount: 'BLASes (distinct meshes)',
  blasTriangles: 'triangles over the BLASes (each mesh once)',
  blasNodes: 'nodes over the BLASes',
  blasBuildMs: 'the BLAS builds together, once (ms)',
  instanceCount: 'instances in the scene',
  instancedTriangles: 'world triangles over all instances (what one flat BVH holds)',
  tlasFirstMs: 'placing the instances at the frame and building the TLAS the first time (ms)',
  tlasBuildMs: 'TLAS rebuild at the frame (ms, median of rounds)',
  tlasBuildLo: 'fastest TLAS round (ms)',
  tlasBuildHi: 'slowest TLAS round (ms)',
  flatBuildMs: 'flat rebuild at the frame: flatten + one BVH (ms, median of rounds)',
  flatBuildLo: 'fastest flat round (ms)',
  flatBuildHi: 'slowest flat round (ms)',
  flatBuildFirstMs: 'the first flat round, cold in this worker (ms)',
  tlasRounds: 'rounds of the side-by-side timing',
  flatOverTlas: 'flatBuildMs / tlasBuildMs',
  tlasRebuildWork: 'one TLAS rebuild: steps counted from its tree (each instance placed once, then binned)',
  flatRebuildWork: 'one flat rebuild: steps counted from its tree (each world triangle transformed once, then binned)',
  flatOverTlasWork: 'flatRebuildWork / tlasRebuildWork',
  tlasNodes: 'nodes of the TLAS',
  tlasSah: 'SAH cost of the TLAS',
  flatNodes: 'nodes of the flat BVH',
  twoLevelKB: 'node and index bytes of TLAS + BLASes, in KB',
  flatKB: 'node and index bytes of the flat BVH, in KB',
  flatOverTwoLevelBytes: 'flat tree bytes / two-level tree bytes',
  worldTrianglesMB: 'the world triangles the flat tree needs, in MB',
  objectMeshesKB: 'the object-space meshes and the transforms two levels need instead, in KB',
  instanceRays: 'seeded world rays traced through both',
  instanceRayHits: 'of them, rays that hit a triangle (flat tree)',
  instanceSameHits: 'rays where both found the same hit (or both missed)',
  twoLevelTestsPerRay: 'two levels: box + triangle tests per ray (TLAS and BLASes)',
  flatTestsPerRay: 'flat BVH: box + triangle tests per ray',
  instancesEnteredPerRay: 'BLASes entered per ray',
  // refit + rebuild (measure-motion.ts)
  motionFrames: 'frames of the breathing motion simulated (30 per second)',
  motionSeconds: 'seconds of motion simulated',
  refitMs: 'one refit (ms, median over the frames)',
  rebuildMs: 'one rebuild, binned SAH (ms, median of rounds)',
  rebuildOverRefit: 'rebuildMs / refitMs',
  refitMsLo: 'fastest refit over the frames (ms)',
  refitMsHi: 'slowest refit over the frames (ms)',
  rebuildMsLo: 'fastest rebuild round (ms)',
  rebuildMsHi: 'slowest rebuild round (ms)',
  motionRebuildRounds: 'rebuild rounds timed, each beside a refit of the same tree',
  rebuildOverRefitLo: 'lowest per-round rebuild ms / refit ms (timed side by side)',
  rebuildOverRefitHi: 'highest per-round rebuild ms / refit ms',
  motionRefitWork: 'one refit: steps counted from the tree (build-work.ts: triangle reads, child boxes, SAH per node)',
  motionRebuildWork: 'one binned SAH rebuild: steps counted from the tree (build-work.ts)',
  rebuildOverRefitWork: 'motionRebuildWork / motionRefitWork',
  refitWorstRatio: 'always refit: the highest quality ratio (SAH cost / cost when built) over the frames',
  refitWorstSecond: 'the second at which it was highest',
  refitFinalRatio: 'always refit: the quality ratio at the last frame',
  policyThreshold: "the rebuild threshold measured (the state's motionThreshold: the motion panel's slider)",
  policyRebuilds: 'rebuilds the threshold policy made over the frames',
  policyMaxRatio: 'threshold policy: the highest quality ratio it let stand',
  policyMsPerFrame: 'threshold policy: refit and rebuild ms per frame, on average',
  breatheTestsRefit: 'box + triangle tests per ray, refitted tree, at the worst frame',
  breatheTestsRebuilt: 'the same rays through a fresh build of that frame',
  wasmMismatches: 'rays whose WASM closest hit differs from the TS core (both trees); WASM speeds are shown only at 0',
  wasmSahMrays: 'WASM engine, SAH tree: million rays per second (median of rounds)',
  wasmMedianMrays: 'WASM engine, median tree: million rays per second',
  wasmSpeedRatio: 'WASM engine: SAH speed / median speed (median of per-round ratios)',
  wasmSpeedRatioLo: 'WASM engine: lowest per-round ratio',
  wasmSpeedRatioHi: 'WASM engine: highest per-round ratio',
} as const;

export type FactName = keyof typeof FACT_DOCS;
export const FACT_NAMES = Object.keys(FACT_DOCS) as FactName[];

/** Facts measured for one state; absent = could not be computed. */
export type Facts = Partial<Record<FactName, number>> & {
  /** The SAH cost curve at the root, for the 2D chart (measure 'sah'). */
  sahCurve?: {
    positions: number[];
    costs: number[];
    bins8: { positions: number[]; costs: number[] };
    bins16: { positions: number[]; costs: number[] };
  };
  /** Boxes of the tree for the 2D view: 6 floats per node (min xyz, max xyz), depth and children per node. */
  tree?: { bounds: Float32Array; depth: Int32Array; left: Int32Array; right: Int32Array; count: Int32Array };
  /** Nodes whose box the ray tested, and whether it hit (2D view marks). */
  tested?: { node: number; hit: boolean }[];
  /** The Morton picture (measure 'morton'): centroids (x, z pairs), codes, sorted order, the splits. */
  morton?: {
    centroids: number[];
    codes: number[];
    order: number[];
    splits: MortonSplit[];
  };
  /** The space partitions (measure 'structures'): cells with their triangle counts, cut lines, per-triangle counts. */
  structures?: {
    kd: StructurePicture;
    grid: StructurePicture;
    quad: StructurePicture;
    perTri: { kd: number[]; grid: number[]; quad: number[] };
    /** Where BVH siblings overlap: rectangles [minX, minZ, maxX, maxZ] and the parent's depth. */
    overlaps: { rect: [number, number, number, number]; depth: number }[];
  };
};

export interface StructurePicture {
  cells: { rect: [number, number, number, number]; count: number }[];
  lines: [number, number, number, number][];
}
