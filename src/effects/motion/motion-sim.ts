/**
 * The motion effect's simulation (runs in the effect worker): the scene's mesh twists and breathes (deform.ts);
 * each frame the vertices move, the tree is refitted, and the policy decides whether to rebuild instead:
 *   'refit'     always refit (the article's pitfall: quality drifts, never recovers)
 *   'rebuild'   always rebuild
 *   'threshold' refit, and rebuild when the SAH cost relative to the last rebuild (the quality ratio) exceeds the
 *               learner's threshold
 * Measured per frame, on this frame's tree: refit ms, rebuild ms (when it rebuilt), the quality ratio, and the box
 * tests per ray of a fixed seeded ray set (traced with counters). The frame's boxes and positions are transferred.
 */
import { buildBVH } from '../../core/build/index';
import { computeMetrics } from '../../core/metrics';
import { traceClosestBatch } from '../../core/query/traverse';
import { refit } from '../../core/refit';
import { mulberry32 } from '../../core/random';
import type { BVH, Mesh } from '../../core/types';
import { boxSetOf } from '../../worker/boxes';
import type { TreeStats } from '../../worker/protocol';
import {
  FRAME_RATE,
  type EffectParams,
  type EffectScene,
  type EffectSimulation,
  type EffectSimulationFactory,
} from '../types';
import { frameOf, makeTwistBreathe, twistBreatheAt, type TwistBreathe } from './deform';

export type RebuildPolicy = 'threshold' | 'refit' | 'rebuild';

/** Rays of the fixed set whose box tests per ray are charted. */
const PROBE_RAYS = 64;

function probeRays(positions: Float32Array, seed: number): Float64Array {
  const { center, radius } = frameOf(positions);
  const r = mulberry32(seed);
  const rays = new Float64Array(6 * PROBE_RAYS);
  for (let i = 0; i < PROBE_RAYS; i++) {
    const z = 2 * r() - 1;
    const a = 2 * Math.PI * r();
    const s = Math.sqrt(1 - z * z);
    const o = [
      center[0] + 3 * radius * s * Math.cos(a),
      center[1] + 3 * radius * s * Math.sin(a),
      center[2] + 3 * radius * z,
    ];
    const t = [0, 1, 2].map((k) => center[k] + (r() - 0.5) * radius);
    rays.set([o[0], o[1], o[2], t[0] - o[0], t[1] - o[1], t[2] - o[2]], 6 * i);
  }
  return rays;
}

/** The panel's stats of a tree this simulation built (TS core; traversal entries not counted: none made here). */
function statsOf(bvh: BVH, buildMs: number): TreeStats {
  const m = computeMetrics(bvh);
  const bytesByPart = {
    nodes: bvh.buffer.byteLength,
    index: bvh.primIndices.byteLength,
    leafTriangles: bvh.leafTriangles ? bvh.leafTriangles.byteLength : 0,
    traversal: 0,
  };
  return {
    triangles: m.triangles,
    nodes: m.nodes,
    leaves: m.leaves,
    maxDepth: m.maxDepth,
    meanLeafDepth: m.meanLeafDepth,
    sahCost: m.sahCost,
    bytes: bytesByPart.nodes + bytesByPart.index + bytesByPart.leafTriangles,
    bytesByPart,
    maxLeafSize: bvh.maxLeafSize,
    buildMs,
    strategy: bvh.strategy,
    engine: 'ts',
    rays: 'ts',
    engineNotice: null,
  };
}

export const createMotionSimulation: EffectSimulationFactory = (): EffectSimulation => {
  let mesh: Mesh = { positions: new Float32Array(0), indices: null };
  let bvh: BVH | null = null;
  let motion: TwistBreathe | null = null;
  let rays: Float64Array = new Float64Array(0);
  const outT = new Float64Array(PROBE_RAYS);
  const outPrim = new Int32Array(PROBE_RAYS);
  let policy: RebuildPolicy = 'threshold';
  let threshold = 1.3;
  let lastRebuildMs = 0;
  let rebuilds = 0;

  const setParams = (p: EffectParams): void => {
    if (p.policy === 'threshold' || p.policy === 'refit' || p.policy === 'rebuild') policy = p.policy;
    if (typeof p.threshold === 'number' && p.threshold >= 1) threshold = p.threshold;
  };

  const build = (): number => {
    const t0 = performance.now();
    bvh = buildBVH(mesh, { strategy: 'sah-binned', maxLeafSize: 4 });
    return performance.now() - t0;
  };

  return {
    start(scene: EffectScene) {
      setParams(scene.params);
      mesh = { positions: scene.positions.slice(), indices: scene.indices };
      // Strong enough that a refitted tree visibly drifts within a second (quality ratio ~1.3 after 10 frames).
      motion = makeTwistBreathe(scene.positions, 2121, 2.0, 0.12);
      rays = probeRays(scene.positions, 7);
      lastRebuildMs = build();
    },
    setParams,
    step(frame: number) {
      if (bvh === null || motion === null) throw new Error('the motion simulation has not started');
      const next = new Float32Array(mesh.positions.length);
      const bad = twistBreatheAt(motion, frame / FRAME_RATE, next);
      if (bad >= 0) throw new Error(`vertex ${bad} is not finite after the displacement`);
      mesh.positions.set(next);
      let refitMs = NaN;
      let quality = NaN;
      let rebuilt = false;
      if (policy !== 'rebuild') {
        const t0 = performance.now();
        quality = refit(bvh, mesh).qualityRatio;
        refitMs = performance.now() - t0;
      }
      if (policy === 'rebuild' || (policy === 'threshold' && quality > threshold)) {
        lastRebuildMs = build();
        rebuilt = true;
        rebuilds++;
      }
      const tree = bvh as BVH;
      const after = rebuilt ? 1 : quality;
      const counters = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
      traceClosestBatch(tree, mesh, rays, outT, outPrim, { counters });
      const boxes = boxSetOf(tree);
      const data = {
        positions: next,
        boxes,
        rebuilt,
        rebuilds,
        policy,
        threshold,
        /** The quality ratio the refit reached (before a rebuild it triggered), NaN under always-rebuild. */
        quality,
        /** The quality ratio of the tree drawn this frame (1 right after a rebuild). */
        qualityAfter: after,
        refitMs,
        rebuildMs: rebuilt ? lastRebuildMs : NaN,
        lastRebuildMs,
        boxTestsPerRay: counters.boxTests / PROBE_RAYS,
        stats: rebuilt ? statsOf(tree, lastRebuildMs) : null,
      };
      return {
        data,
        transfer: [
          next.buffer,
          boxes.bounds.buffer,
          boxes.nodeIds.buffer,
          boxes.depthStart.buffer,
          boxes.isLeaf.buffer,
        ],
      };
    },
  };
};
