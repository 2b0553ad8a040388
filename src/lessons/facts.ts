/**
 * The live facts a lesson's narration, questions and tasks read: every number is measured on the scene and ray of
 * the step on screen (measure.ts computes them in the lessons worker with the TS core, on the same tree the page
 * draws), never written into a lesson. A fact that cannot be computed for the current state is absent, and a
 * sentence that names an absent fact is not shown.
 */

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
  /** SAH vs median trace speed: the same rays through both trees, timed side by side. */
  | 'speed';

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
  tree?: { bounds: Float32Array; depth: Int32Array; left: Int32Array; right: Int32Array };
  /** Nodes whose box the ray tested, and whether it hit (2D view marks). */
  tested?: { node: number; hit: boolean }[];
};
