/**
 * The motion effect's simulation (runs in the effect worker): the scene's mesh twists and breathes, or its parts drift
 * apart (deform.ts; the scene's source says which); each frame the vertices move, the tree is refitted, and the policy decides whether to rebuild instead:
 *   'refit'     always refit (the article's pitfall: quality drifts, never recovers)
 *   'rebuild'   always rebuild
 *   'threshold' refit, and rebuild when the SAH cost relative to the last rebuild (the quality ratio) exceeds the
 *               learner's threshold
 * Measured per frame, on this frame's tree: refit ms, rebuild ms (when it rebuilt), the quality ratio, and the box
 * tests per ray of a fixed seeded ray set (traced with counters). The frame's positions and boxes are transferred: a
 * whole box set after a rebuild, only the refitted bounds (in the page's box order) otherwise.
 *
 * Frames are fixed time steps, so frame k is a pure function of k and the policy: a frame asked for out of sequence
 * (a link, a lesson or the embed API setting motionFrame) is reached by replaying frames 1..k under the current
 * policy from the rest pose, and is then the same frame a run from the start would show.
 */
import { buildBVH } from '../../core/build/index';
import { traceClosestBatch } from '../../core/query/traverse';
import { refit } from '../../core/refit';
import { mulberry32 } from '../../core/random';
import type { BVH, Mesh } from '../../core/types';
import { boxSetOf } from '../../worker/boxes';
import type { BoxSet } from '../../worker/protocol';
import { treeStatsOf } from '../../worker/tree-stats';
import {
  FRAME_RATE,
  type EffectParams,
  type EffectScene,
  type EffectSimulation,
  type EffectSimulationFactory,
} from '../types';
import { findScene } from '../../scenes/registry';
import {
  DRIFT_PARTS,
  DRIFT_SEED,
  driftApartAt,
  frameOf,
  makeDriftApart,
  sceneTwistBreathe,
  twistBreatheAt,
} from './deform';

export { DRIFT_PARTS, DRIFT_SEED } from './deform';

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

/** Bounds of `bvh`'s nodes in the order of a box set's nodeIds (a refit keeps the topology, so the page updates the
 * boxes it has in place: 6 floats per box, no other per-box data). */
export function boundsInBoxOrder(bvh: BVH, nodeIds: Uint32Array, out: Float32Array): Float32Array {
  const f32 = bvh.f32;
  for (let k = 0; k < nodeIds.length; k++) {
    const o = nodeIds[k] * 8;
    const b = 6 * k;
    out[b] = f32[o];
    out[b + 1] = f32[o + 1];
    out[b + 2] = f32[o + 2];
    out[b + 3] = f32[o + 3];
    out[b + 4] = f32[o + 4];
    out[b + 5] = f32[o + 5];
  }
  return out;
}

/** The motion a scene's geometry plays: its scene source says (src/scenes/registry.ts), else twist and breathe. */
function motionOf(scene: EffectScene): (time: number, out: Float32Array) => number {
  const d = findScene(scene.sceneId);
  if (d?.source.kind === 'moving' && d.source.generator === 'drift-apart') {
    // The page's mesh is already the triangle soup of the drifting parts (src/scenes/moving.ts), in this order.
    const drift = makeDriftApart({ positions: scene.positions, indices: scene.indices }, DRIFT_SEED, DRIFT_PARTS);
    return (time, out) => driftApartAt(drift, time, out);
  }
  const twist = sceneTwistBreathe(scene.positions);
  return (time, out) => twistBreatheAt(twist, time, out);
}

export const createMotionSimulation: EffectSimulationFactory = (): EffectSimulation => {
  let rest = new Float32Array(0);
  let mesh: Mesh = { positions: new Float32Array(0), indices: null };
  let bvh: BVH | null = null;
  let motion: ((time: number, out: Float32Array) => number) | null = null;
  let rays: Float64Array = new Float64Array(0);
  const outT = new Float64Array(PROBE_RAYS);
  const outPrim = new Int32Array(PROBE_RAYS);
  let policy: RebuildPolicy = 'threshold';
  let threshold = 1.3;
  let lastRebuildMs = 0;
  let rebuilds = 0;
  /** The frame the tree and mesh are at. */
  let at = 0;
  /** Node ids of the box set the page has (null: it needs a full one, e.g. the first frame or after a rebuild). */
  let pageNodeIds: Uint32Array | null = null;

  const setParams = (p: EffectParams): void => {
    if (p.policy === 'threshold' || p.policy === 'refit' || p.policy === 'rebuild') policy = p.policy;
    if (typeof p.threshold === 'number' && p.threshold >= 1) threshold = p.threshold;
  };

  const build = (): number => {
    const t0 = performance.now();
    bvh = buildBVH(mesh, { strategy: 'sah-binned', maxLeafSize: 4 });
    return performance.now() - t0;
  };

  /** Back to frame 0: the rest pose and a fresh tree. */
  const reset = (): void => {
    mesh.positions.set(rest);
    lastRebuildMs = build();
    rebuilds = 0;
    at = 0;
    pageNodeIds = null;
  };

  /** Moves to `frame` and refits or rebuilds as the policy says. Throws naming a non-finite vertex (nothing moved). */
  const advance = (frame: number, next: Float32Array) => {
    const bad = motion!(frame / FRAME_RATE, next);
    if (bad >= 0) throw new Error(`vertex ${bad} is not finite after the displacement`);
    mesh.positions.set(next);
    at = frame;
    let refitMs = NaN;
    let quality = NaN;
    let rebuilt = false;
    if (policy !== 'rebuild') {
      const t0 = performance.now();
      quality = refit(bvh!, mesh).qualityRatio;
      refitMs = performance.now() - t0;
    }
    if (policy === 'rebuild' || (policy === 'threshold' && quality > threshold)) {
      lastRebuildMs = build();
      rebuilt = true;
      rebuilds++;
    }
    return { refitMs, quality, rebuilt };
  };

  return {
    start(scene: EffectScene) {
      setParams(scene.params);
      rest = scene.positions.slice();
      mesh = { positions: scene.positions.slice(), indices: scene.indices };
      motion = motionOf(scene);
      rays = probeRays(scene.positions, 7);
      reset();
    },
    setParams,
    step(frame: number) {
      if (bvh === null || motion === null) throw new Error('the motion simulation has not started');
      const next = new Float32Array(mesh.positions.length);
      // Out of sequence (a seek): replay from frame 0 under the current policy, so frame k is always the same.
      if (frame !== at + 1) {
        const saved = { rest: mesh.positions.slice(), at };
        try {
          reset();
          // Always rebuild: the tree at a frame is a fresh build whatever came before, so no replay is needed.
          if (policy === 'rebuild') rebuilds = frame - 1;
          else for (let f = 1; f < frame; f++) advance(f, next);
        } catch (e) {
          // The last good frame stays (the page keeps showing it).
          mesh.positions.set(saved.rest);
          lastRebuildMs = build();
          at = saved.at;
          pageNodeIds = null;
          throw e;
        }
      }
      const { refitMs, quality, rebuilt } = advance(frame, next);
      const tree = bvh as BVH;
      const after = rebuilt ? 1 : quality;
      const counters = { boxTests: 0, triangleTests: 0, nodesVisited: 0 };
      traceClosestBatch(tree, mesh, rays, outT, outPrim, { counters });
      const transfer: ArrayBufferLike[] = [next.buffer];
      let boxes: BoxSet | null = null;
      let bounds: Float32Array | null = null;
      if (rebuilt || pageNodeIds === null) {
        boxes = boxSetOf(tree);
        pageNodeIds = boxes.nodeIds.slice();
        transfer.push(boxes.bounds.buffer, boxes.nodeIds.buffer, boxes.depthStart.buffer, boxes.isLeaf.buffer);
      } else {
        // A refit: same topology, so only the bounds travel, in the order of the boxes the page already has.
        bounds = boundsInBoxOrder(tree, pageNodeIds, new Float32Array(6 * pageNodeIds.length));
        transfer.push(bounds.buffer);
      }
      const data = {
        positions: next,
        /** A whole box set (a rebuild, or the page's first frame), else null and `bounds` holds the refitted boxes. */
        boxes,
        bounds,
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
        stats: boxes ? treeStatsOf(tree, { buildMs: lastRebuildMs, engine: 'ts' }) : null,
      };
      return { data, transfer };
    },
  };
};
