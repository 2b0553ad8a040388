/**
 * The instancing effect's simulation (runs in the effect worker): the 1,000 tumbling instances of tumble-scene.ts as a
 * two-level BVH. At start: one BLAS per mesh (built once and kept), the TLAS, and ONE flat BVH over all the scene's
 * world triangles built once with the same core and builder, to measure what rebuilding the scene as one tree would
 * cost per frame. Each frame: the instances' transforms at that time, checked (a NaN, infinite or singular one is
 * refused naming the instance; the page keeps the last good frame), and only the TLAS rebuilt, timed (WASM binned SAH;
 * the TS core when the WASM module cannot load, and the stats say so). Measured per frame on the frame's tree: the box
 * and instance tests per ray of 64 fixed rays through the moving scene; the learner's ray (the state's ray) traced
 * with every step recorded (src/core/record/instances.ts: the TLAS walk, each instance entered with its transform,
 * the BLAS walk inside it); and, when asked, the cost heatmap of the camera's view of the moving scene.
 *
 * Frames are pure functions of time (the TLAS is rebuilt from scratch), so a seek is just that frame.
 */
import type { BuildOptions, BVH, Mesh } from '../../core/types';
import { buildBVH } from '../../core/build/index';
import {
  flattenInstances,
  instancedTriangleCount,
  setInstanceTransforms,
  tlasBuilderTS,
  type InstanceScene,
  type TlasBuilder,
} from '../../core/instances';
import { closestHitInstances, type InstanceCounters, type InstanceHit } from '../../core/query/instances';
import { recordInstanceTraversal, type InstanceRecorder } from '../../core/record/instances';
import type { TraversalRecorder } from '../../core/record/recorder';
import { rayFromArray, type Ray } from '../../core/query/traverse';
import { mulberry32 } from '../../core/random';
import { paintCounts } from '../../view/colormap';
import { boxSetOf } from '../../worker/boxes';
import type { EngineName, TreeStats } from '../../worker/protocol';
import { treeStatsOf } from '../../worker/tree-stats';
import type { InstanceRayAnswers } from '../../wasm/instances';
import {
  FRAME_RATE,
  type EffectParams,
  type EffectScene,
  type EffectSimulation,
  type EffectSimulationFactory,
} from '../types';
import { EV, EVENT_FLOATS } from './events';
import { tumbleAt } from './tumble';
import { TUMBLE_EXTENT, TUMBLE_MESH_NAMES, tumbleBlases, tumbleMeshes, tumbleSceneAt } from './tumble-scene';

/** Rays of the fixed set whose costs are charted. */
export const PROBE_RAYS = 64;
/** Most heatmap pixels per frame (it is recomputed every frame while shown). */
export const MAX_INSTANCE_HEATMAP_PIXELS = 160 * 120;

/** Grow-only event writer (plain numbers into a Float64Array; one copy per frame for transfer). */
class EventLog {
  data = new Float64Array(EVENT_FLOATS * 1024);
  count = 0;
  /** Transforms of the instances entered (12 f64 each), in entry order. */
  transforms: number[] = [];
  push(kind: number, level: number, a: number, b: number, c: number, x: number, y: number, z: number, w = 0): void {
    if ((this.count + 1) * EVENT_FLOATS > this.data.length) {
      const d = new Float64Array(this.data.length * 2);
      d.set(this.data);
      this.data = d;
    }
    const o = this.count++ * EVENT_FLOATS;
    const d = this.data;
    d[o] = kind;
    d[o + 1] = level;
    d[o + 2] = a;
    d[o + 3] = b;
    d[o + 4] = c;
    d[o + 5] = x;
    d[o + 6] = y;
    d[o + 7] = z;
    d[o + 8] = w;
  }
}

function levelRecorder(log: EventLog, level: number): TraversalRecorder {
  return {
    boxTested: (node, parent, hit, tEnter) => log.push(EV.box, level, node, parent, hit ? 1 : 0, tEnter, 0, 0),
    childOrder: (node, first, second) => log.push(EV.order, level, node, first, second, 0, 0, 0),
    pushed: (node, depth) => log.push(EV.push, level, node, depth, 0, 0, 0, 0),
    popped: (node, depth) => log.push(EV.pop, level, node, depth, 0, 0, 0, 0),
    pruned: (node, reason, skipped) => log.push(EV.prune, level, node, reason, skipped, 0, 0, 0),
    nodeEntered: (node, depth) => log.push(EV.node, level, node, depth, 0, 0, 0, 0),
    leafEntered: (node, first, count) => log.push(EV.leaf, level, node, first, count, 0, 0, 0),
    triangleTested: (node, prim, hit, t) => log.push(EV.triangle, level, node, prim, hit ? 1 : 0, t, 0, 0),
    closestHitImproved: (prim, t) => log.push(EV.best, level, prim, 0, 0, t, 0, 0),
    done: (hit, prim, t, _u, _v, _any, boxTests, triangleTests) =>
      log.push(EV.blasDone, level, prim, hit ? 1 : 0, 0, t, boxTests, triangleTests),
  };
}

function instanceRecorder(log: EventLog, scene: InstanceScene): InstanceRecorder {
  return {
    tlas: levelRecorder(log, 0),
    blas: levelRecorder(log, 1),
    instanceEntered: (instance, blas, r) => {
      const k = log.transforms.length / 12;
      for (let q = 0; q < 12; q++) log.transforms.push(scene.transforms[12 * instance + q]);
      log.push(EV.enter, 0, instance, blas, k, r.ox, r.oy, r.oz);
    },
    instanceLeft: (instance, improved, prim, t) => log.push(EV.leave, 0, instance, improved ? 1 : 0, prim, t, 0, 0),
    done: (hit, instance, prim, t, c) =>
      log.push(EV.done, 0, instance, prim, hit ? 1 : 0, t, c.boxTests, c.triangleTests, c.instanceTests),
  };
}

/** Rays from a sphere around the instances' box toward seeded points inside it. */
function probeRays(seed: number): Float64Array {
  const r = mulberry32(seed);
  const rays = new Float64Array(8 * PROBE_RAYS);
  const R = 3 * TUMBLE_EXTENT;
  for (let i = 0; i < PROBE_RAYS; i++) {
    const z = 2 * r() - 1;
    const a = 2 * Math.PI * r();
    const s = Math.sqrt(1 - z * z);
    const o = [R * s * Math.cos(a), R * s * Math.sin(a), R * z];
    const t = [0, 1, 2].map(() => (r() - 0.5) * TUMBLE_EXTENT);
    rays.set([o[0], o[1], o[2], t[0] - o[0], t[1] - o[1], t[2] - o[2], 0, Infinity], 8 * i);
  }
  return rays;
}

/** The TLAS in the page's stats shape (its primitives, and so its "triangles" count, are instances). */
export function tlasStats(tlas: BVH, buildMs: number, engine: EngineName, notice: string | null): TreeStats {
  return treeStatsOf(tlas, { buildMs, engine, engineNotice: notice, primitives: 'instances' });
}

interface WasmParts {
  builder: TlasBuilder;
  traceRays: (scene: InstanceScene, rays: Float64Array) => InstanceRayAnswers;
}

/** Per ray, what the simulation counts of a batch of rays (8 f64 each): its box tests and instances entered. */
type RayTests = Pick<InstanceRayAnswers, 'boxTests' | 'instanceTests'>;

/**
 * The TS core's answer to a batch of rays (the WASM traceRays's shape, for when WASM is off): closestHitInstances per
 * ray with one reused ray and counter object, into grow-only arrays.
 */
function tsRayTests(): (scene: InstanceScene, rays: Float64Array) => RayTests {
  let out: RayTests = { boxTests: new Uint32Array(0), instanceTests: new Uint32Array(0) };
  const r: Ray = { ox: 0, oy: 0, oz: 0, dx: 0, dy: 0, dz: 0, tMin: 0, tMax: Infinity };
  const c: InstanceCounters = { boxTests: 0, triangleTests: 0, nodesVisited: 0, instanceTests: 0 };
  const hit: InstanceHit = { t: 0, prim: -1, instance: -1, u: 0, v: 0 };
  return (scene, rays) => {
    const n = rays.length / 8;
    if (out.boxTests.length < n) out = { boxTests: new Uint32Array(n), instanceTests: new Uint32Array(n) };
    for (let k = 0; k < n; k++) {
      c.boxTests = c.instanceTests = 0;
      closestHitInstances(scene, rayFromArray(r, rays, 8 * k), hit, { counters: c });
      out.boxTests[k] = c.boxTests;
      out.instanceTests[k] = c.instanceTests;
    }
    return out;
  };
}

async function loadWasmParts(): Promise<WasmParts> {
  const { createWasmInstances, createInstanceRayAnswers } = await import('../../wasm/instances');
  const inst = await createWasmInstances();
  let answers = createInstanceRayAnswers(0);
  return {
    builder: inst.builder,
    traceRays: (scene, rays) => {
      const n = rays.length / 8;
      if (answers.t.length < n) answers = createInstanceRayAnswers(n);
      inst.traceRays(scene, rays, answers);
      return answers;
    },
  };
}

/** Options of the simulation (tests give their own transforms, e.g. a singular one at some frame). */
export interface InstancesSimOptions {
  /** Writes the transforms at `frame` (12 per instance); default: the tumble. */
  transformsAt?: (frame: number, out: Float64Array) => void;
  /** Use the TS core only (tests; the page uses WASM). */
  tsOnly?: boolean;
}

export function createInstancesSimulation(options: InstancesSimOptions = {}): EffectSimulation {
  let scene: InstanceScene | null = null;
  let meshes: Mesh[] = [];
  let transformsAt = options.transformsAt ?? null;
  let next = new Float64Array(0);
  let builder: TlasBuilder = tlasBuilderTS;
  let engine: EngineName = 'ts';
  let notice: string | null = null;
  let trace: WasmParts['traceRays'] | null = null;
  const tsTrace = tsRayTests();
  let flatMs = NaN;
  let flatTriangles = 0;
  let sentLibrary = false;
  const rays = probeRays(11);
  let ray: Ray | null = null;
  let camera: { origin: number[]; corners: number[]; width: number; height: number } | null = null;
  let heatRays = new Float64Array(0);

  const setParams = (p: EffectParams): void => {
    if (typeof p.ray === 'string') {
      const v = p.ray === '' ? [] : p.ray.split(',').map(Number);
      ray =
        v.length === 6 && v.every(Number.isFinite)
          ? { ox: v[0], oy: v[1], oz: v[2], dx: v[3], dy: v[4], dz: v[5], tMin: 0, tMax: Infinity }
          : null;
    }
    if (typeof p.camera === 'string') {
      const v = p.camera === '' ? [] : p.camera.split(',').map(Number);
      camera =
        v.length === 17 && v.every(Number.isFinite) && v[15] >= 1 && v[16] >= 1
          ? {
              origin: v.slice(0, 3),
              corners: v.slice(3, 15),
              width: Math.round(v[15]),
              height: Math.round(v[16]),
            }
          : null;
    }
  };

  /** Box and instance tests per pixel of the camera's view, painted with the page's ramp. */
  const heatmap = (s: InstanceScene) => {
    if (camera === null) return null;
    const { width: w, height: h, origin: o, corners: c } = camera;
    if (w * h > MAX_INSTANCE_HEATMAP_PIXELS) return null;
    if (heatRays.length !== 8 * w * h) heatRays = new Float64Array(8 * w * h);
    for (let j = 0; j < h; j++) {
      const v = (j + 0.5) / h;
      for (let i = 0; i < w; i++) {
        const u = (i + 0.5) / w;
        const k = 8 * (j * w + i);
        for (let a = 0; a < 3; a++) {
          const l = c[a] + (c[6 + a] - c[a]) * v;
          const r = c[3 + a] + (c[9 + a] - c[3 + a]) * v;
          heatRays[k + a] = o[a];
          heatRays[k + 3 + a] = l + (r - l) * u;
        }
        heatRays[k + 6] = 0;
        heatRays[k + 7] = Infinity;
      }
    }
    const counts = new Uint32Array(w * h);
    let max = 0;
    const ans = (trace ?? tsTrace)(s, heatRays);
    for (let k = 0; k < counts.length; k++) counts[k] = ans.boxTests[k];
    let sum = 0;
    for (let k = 0; k < counts.length; k++) {
      if (counts[k] > max) max = counts[k];
      sum += counts[k];
    }
    // A ray that misses the root box still made one box test: those pixels are left clear, like a miss.
    for (let k = 0; k < counts.length; k++) if (counts[k] <= 1) counts[k] = 0;
    const rgba = new Uint8ClampedArray(4 * w * h);
    paintCounts(counts, max, rgba);
    return { width: w, height: h, rgba, max, mean: sum / counts.length };
  };

  const sim: EffectSimulation = {
    async start(s: EffectScene) {
      setParams(s.params);
      meshes = await tumbleMeshes();
      const blases = tumbleBlases(meshes);
      if (!options.tsOnly) {
        try {
          const w = await loadWasmParts();
          builder = w.builder;
          trace = w.traceRays;
          engine = 'wasm';
        } catch (e) {
          notice = `the WASM core could not load (${e instanceof Error ? e.message : String(e)}): the TS core builds the TLAS`;
        }
      }
      const made = tumbleSceneAt(blases, 0, builder);
      scene = made.scene;
      next = made.transforms.slice();
      const motion = made.motion;
      transformsAt ??= (frame, out) => tumbleAt(motion, frame / FRAME_RATE, out);
      // One flat BVH over every world triangle, built once with the same core and builder as the TLAS.
      const flat = flattenInstances(scene);
      flatTriangles = instancedTriangleCount(scene);
      const flatOptions: BuildOptions = { strategy: 'sah-binned', maxLeafSize: 4 };
      if (engine === 'wasm') {
        const { createWasmCore } = await import('../../wasm/wasm-core');
        const core = await createWasmCore();
        core.build(scene.blases[0].mesh, flatOptions); // warm-up: the measurement is of a warm module
        const t0 = performance.now();
        core.build(flat, flatOptions);
        flatMs = performance.now() - t0;
      } else {
        const t0 = performance.now();
        buildBVH(flat, flatOptions);
        flatMs = performance.now() - t0;
      }
    },
    setParams,
    step(frame: number) {
      const s = scene;
      if (s === null || transformsAt === null) throw new Error('the instances simulation has not started');
      transformsAt(frame, next);
      // Checks every transform first (naming the first bad instance) and leaves the scene as it was when one fails.
      const t0 = performance.now();
      setInstanceTransforms(s, next, builder);
      const tlasMs = performance.now() - t0;
      // The fixed rays through the moving scene.
      let boxTests = 0;
      let instanceTests = 0;
      const a = (trace ?? tsTrace)(s, rays);
      for (let i = 0; i < PROBE_RAYS; i++) {
        boxTests += a.boxTests[i];
        instanceTests += a.instanceTests[i];
      }
      // The learner's ray, every step recorded (TS core, the instrumented walk).
      let recorded: { events: Float64Array; transforms: Float64Array; hit: InstanceHit } | null = null;
      if (ray !== null) {
        const log = new EventLog();
        const hit: InstanceHit = { t: 0, prim: -1, instance: -1, u: 0, v: 0 };
        recordInstanceTraversal(s, ray, hit, instanceRecorder(log, s));
        recorded = {
          events: log.data.slice(0, log.count * EVENT_FLOATS),
          transforms: Float64Array.from(log.transforms),
          hit,
        };
      }
      const heat = heatmap(s);
      const boxes = boxSetOf(s.tlas);
      const transforms = Float32Array.from(s.transforms);
      const transfer: ArrayBufferLike[] = [
        transforms.buffer,
        boxes.bounds.buffer,
        boxes.nodeIds.buffer,
        boxes.depthStart.buffer,
        boxes.isLeaf.buffer,
      ];
      if (recorded) transfer.push(recorded.events.buffer, recorded.transforms.buffer);
      if (heat) transfer.push(heat.rgba.buffer);
      let library = null;
      if (!sentLibrary) {
        // Once: the meshes (the page draws each as one instanced mesh) and their BLAS boxes by node id.
        sentLibrary = true;
        library = {
          names: TUMBLE_MESH_NAMES.slice(),
          meshes: meshes.map((m) => ({
            positions: m.positions.slice(),
            indices: m.indices ? m.indices.slice() : null,
          })),
          nodeBounds: s.blases.map((b) => {
            const out = new Float32Array(6 * b.bvh.nodeCount);
            for (let i = 0; i < b.bvh.nodeCount; i++) out.set(b.bvh.f32.subarray(8 * i, 8 * i + 6), 6 * i);
            return out;
          }),
          blasTriangles: s.blases.map((b) => b.bvh.triangleCount),
          blasOf: s.blasOf.slice(),
        };
      }
      return {
        data: {
          transforms,
          boxes,
          stats: tlasStats(s.tlas, tlasMs, engine, notice),
          tlasMs,
          flatMs,
          flatTriangles,
          instances: s.count,
          engine,
          boxTestsPerRay: boxTests / PROBE_RAYS,
          instanceTestsPerRay: instanceTests / PROBE_RAYS,
          ray: recorded,
          heatmap: heat,
          library,
        },
        transfer,
      };
    },
    // Every frame traces the state's ray with its steps recorded, so a recorded frame is a frame.
    record: (frame: number) => sim.step(frame),
  };
  return sim;
}

export const createInstancingSimulation: EffectSimulationFactory = () => createInstancesSimulation();
