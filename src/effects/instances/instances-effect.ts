/**
 * The instancing effect's page module (src/effects/types.ts): draws the tumbling instances as one instanced mesh per
 * BLAS (a frame moves them by its transforms, transferred from the worker: 12 floats per instance, no geometry), the
 * TLAS rebuilt this frame as the tree on screen, and in the panel: the TLAS rebuild ms of each frame next to what ONE
 * flat BVH over all the scene's triangles cost to build (measured once, same core and builder), charted over frames;
 * the box and instance tests per ray of 64 fixed rays through the moving scene; a ray cast through the moving scene
 * whose every step the player plays (TLAS boxes, each instance entered with its transform, the BLAS walk inside, in
 * object space and drawn in world space); and the cost heatmap of the camera's view, recomputed every frame.
 */
import * as Plot from '@observablehq/plot';
import * as THREE from 'three';
import type { AppState, Vec3 } from '../../app/state';
import type { InstanceHit } from '../../core/query/instances';
import type { DrawFrame } from '../../ui/modes/registry';
import { BOX_EDGES } from '../../view/box-lines';
import { CLOSEST_HIT_COLOR, CURRENT_COLOR, HIT_COLOR, MISS_COLOR, VISITED_COLOR } from '../../view/palette';
import type { BoxSet, TreeStats } from '../../worker/protocol';
import type { EffectContext, EffectFrameData, EffectModule, EffectParams, EffectTimeline, EffectView } from '../types';
import { EV, EVENT_FLOATS } from './events';
import { plotWordsAsHtml } from '../../ui/plot-words';
import { el } from '../../ui/dom';

interface Library {
  names: string[];
  meshes: { positions: Float32Array; indices: Uint32Array | null }[];
  nodeBounds: Float32Array[];
  blasTriangles: number[];
  blasOf: Uint32Array;
}

interface RecordedRay {
  events: Float64Array;
  transforms: Float64Array;
  hit: InstanceHit;
}

interface FrameData {
  transforms: Float32Array;
  boxes: BoxSet;
  stats: TreeStats;
  tlasMs: number;
  flatMs: number;
  flatTriangles: number;
  instances: number;
  engine: string;
  boxTestsPerRay: number;
  instanceTestsPerRay: number;
  ray: RecordedRay | null;
  heatmap: { width: number; height: number; rgba: Uint8ClampedArray; max: number; mean: number } | null;
  library: Library | null;
}

const MESH_COLORS = [0x9a8f80, 0xc9b48a, 0xd9d2c5];
const HISTORY = 240;
const CHART_EVERY = 10;
/** Heatmap width in pixels (the height follows the view's aspect). */
const HEAT_WIDTH = 120;

const fmt = new Intl.NumberFormat('en-US');
const ms = (x: number) => (Number.isFinite(x) ? `${x.toFixed(2)} ms` : '–');
const num = (x: number, d = 3) => (Number.isFinite(x) ? x.toFixed(d) : '–');

/** A recorded ray's steps as the player's timeline: a cursor over the events (the state's step). */
class StepList implements EffectTimeline {
  cursor = -1;
  constructor(
    readonly ray: RecordedRay,
    private readonly onSeek: () => void,
  ) {}
  get length(): number {
    return this.ray.events.length / EVENT_FLOATS;
  }
  seek(k: number): number {
    this.cursor = Math.max(-1, Math.min(this.length - 1, k));
    this.onSeek();
    return this.cursor;
  }
  /** Field f of event k. */
  at(k: number, f: number): number {
    return this.ray.events[k * EVENT_FLOATS + f];
  }
}

/** What is going on at step k: the instance entered (or -1) and the event. */
interface StepContext {
  instance: number;
  blas: number;
  /** Index of the instance's transform in the ray's transform list. */
  xf: number;
  best: { instance: number; prim: number; t: number } | null;
}

class InstancesView implements EffectView {
  readonly section = el('div', { class: 'motion-effect instances-effect', 'data-testid': 'instances-effect' });
  private readonly readouts = el('dl', { class: 'motion-readouts', 'data-testid': 'instances-readouts' });
  private readonly chart = el('div', { class: 'motion-chart', 'data-testid': 'instances-chart' });
  private readonly cast = el('button', { type: 'button', 'data-testid': 'instances-cast' }, 'Cast a ray');
  private readonly heat = el('input', {
    type: 'checkbox',
    id: 'instances-heatmap',
    'data-testid': 'instances-heatmap',
  });
  private readonly rayOut = el('p', {
    class: 'instances-ray',
    'data-testid': 'instances-ray',
    'aria-live': 'polite',
  });
  private library: Library | null = null;
  private meshes: THREE.InstancedMesh[] = [];
  /** Per instance: its mesh and slot in that mesh. */
  private slotOf = new Uint32Array(0);
  private last: FrameData | null = null;
  private rows: { frame: number; tlasMs: number; boxTestsPerRay: number }[] = [];
  private framesSeen = 0;
  private steps: StepList | null = null;
  private castPending = false;
  private readonly unsubscribeCamera: () => void;
  /** The oriented BLAS box and the tested triangle of the current step, in world space. */
  private readonly obb = new THREE.LineSegments(
    new THREE.BufferGeometry().setAttribute('position', new THREE.BufferAttribute(new Float32Array(72), 3)),
    new THREE.LineBasicMaterial({ color: CURRENT_COLOR, depthTest: false, transparent: true }),
  );
  private readonly tri = new THREE.LineLoop(
    new THREE.BufferGeometry().setAttribute('position', new THREE.BufferAttribute(new Float32Array(9), 3)),
    new THREE.LineBasicMaterial({ color: CLOSEST_HIT_COLOR, depthTest: false, transparent: true }),
  );

  constructor(private readonly ctx: EffectContext) {
    const heatLabel = el('label', { for: 'instances-heatmap' });
    heatLabel.append(this.heat, ' Cost heatmap of the moving scene (box tests per pixel)');
    this.cast.addEventListener('click', () => this.castRay());
    this.heat.addEventListener('change', () => this.paramsChanged());
    this.section.append(
      el('h3', {}, 'Two-level BVH: a TLAS over the BLASes'),
      this.readouts,
      this.chart,
      this.cast,
      this.rayOut,
      heatLabel,
    );
    this.obb.frustumCulled = false;
    this.obb.renderOrder = 3;
    this.obb.visible = false;
    this.tri.frustumCulled = false;
    this.tri.renderOrder = 3;
    this.tri.visible = false;
    ctx.view.addObject(this.obb, this.tri);
    // A click or tap on the view casts the ray through that pixel: the two-level traversal in the worker finds the
    // instance and triangle under it (the drawn instances are not the view's pick mesh).
    ctx.view.setIntents({ onAimRay: (origin, direction) => this.aimRay(origin, direction) });
    // The heatmap follows the camera: a camera move sends new camera rays (the frame is redrawn when paused).
    this.unsubscribeCamera = ctx.view.onCamera((moving) => {
      if (!moving && this.heat.checked) this.paramsChanged();
    });
  }

  /** The state's ray goes to the simulation only in this mode; the heatmap's camera while it is shown. */
  params(s: Readonly<AppState>): EffectParams {
    const ray = s.mode === 'instances' && s.ray ? [...s.ray.origin, ...s.ray.direction].join(',') : '';
    return { ray, camera: this.heat.checked ? this.cameraParam() : '' };
  }

  private cameraParam(): string {
    const { origin, corners } = this.ctx.view.cameraRays();
    const { width, height } = this.ctx.view.cssSize();
    const w = HEAT_WIDTH;
    const h = Math.max(1, Math.round((HEAT_WIDTH * height) / width));
    return [...origin, ...corners, w, h].map((x) => (Number.isInteger(x) ? String(x) : x.toPrecision(9))).join(',');
  }

  private paramsChanged(): void {
    if (!this.heat.checked) this.ctx.view.setHeatmap(null);
    // A no-op state change would not reach the runner: send the params directly.
    this.ctx.setParams(this.params(this.ctx.store.get()));
  }

  stateChanged(): void {
    this.cast.disabled = this.library === null;
  }

  /** The camera's ray through a clicked pixel, at the frame on screen; pauses (only in this mode, once drawn). */
  private aimRay(origin: Vec3, direction: Vec3): void {
    if (!this.last || this.ctx.store.get().mode !== 'instances') return;
    this.castFrom(origin, direction);
  }

  /** Makes a ray the state's (9 significant digits, as a link keeps it) and plays its steps when recorded. */
  private castFrom(origin: Vec3, direction: Vec3): void {
    const round = (v: Vec3) => v.map((x) => Number(x.toPrecision(9))) as Vec3;
    this.castPending = true;
    this.ctx.store.set({
      mode: 'instances',
      ray: { origin: round(origin), direction: round(direction) },
      step: -1,
      motionPlaying: false,
    });
  }

  /** A ray from the camera to the instance nearest the middle of the view, at the frame on screen; pauses. */
  private castRay(): void {
    const d = this.last;
    if (!d) return;
    const cam = this.ctx.view.getCamera();
    let best = -1;
    let bestD = Infinity;
    const xf = d.transforms;
    const { width, height } = this.ctx.view.cssSize();
    for (let i = 0; i < d.instances; i++) {
      const p = this.ctx.view.project([xf[12 * i + 3], xf[12 * i + 7], xf[12 * i + 11]]);
      if (!p) continue;
      const q = Math.hypot(p[0] / width - 0.5, p[1] / height - 0.5);
      if (q < bestD) {
        bestD = q;
        best = i;
      }
    }
    if (best < 0) return;
    const target: Vec3 = [xf[12 * best + 3], xf[12 * best + 7], xf[12 * best + 11]];
    this.castFrom(cam.position, target.map((x, k) => x - cam.position[k]) as Vec3);
  }

  frame(data: EffectFrameData): void {
    const d = data as unknown as FrameData;
    if (d.library) this.makeMeshes(d.library);
    this.placeInstances(d.transforms);
    this.ctx.replaceTree(d.boxes, d.stats);
    if (this.heat.checked && d.heatmap) {
      this.ctx.view.setHeatmap({ width: d.heatmap.width, height: d.heatmap.height, rgba: d.heatmap.rgba });
    } else if (!this.heat.checked) this.ctx.view.setHeatmap(null);
    this.last = d;
    this.framesSeen++;
    this.rows.push({ frame: this.framesSeen, tlasMs: d.tlasMs, boxTestsPerRay: d.boxTestsPerRay });
    if (this.rows.length > HISTORY) this.rows.splice(0, this.rows.length - HISTORY);
    this.setRay(d.ray);
    this.showReadouts();
    if (this.framesSeen % CHART_EVERY === 1) this.drawChart();
    this.cast.disabled = false;
  }

  private makeMeshes(lib: Library): void {
    this.library = lib;
    for (const m of this.meshes) {
      this.ctx.view.removeObject(m);
      m.geometry.dispose();
      (m.material as THREE.Material).dispose();
    }
    const counts = lib.meshes.map(() => 0);
    this.slotOf = new Uint32Array(lib.blasOf.length);
    for (let i = 0; i < lib.blasOf.length; i++) this.slotOf[i] = counts[lib.blasOf[i]]++;
    this.meshes = lib.meshes.map((m, b) => {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(m.positions, 3));
      if (m.indices) g.setIndex(new THREE.BufferAttribute(m.indices, 1));
      g.computeVertexNormals();
      const mat = new THREE.MeshStandardMaterial({ color: MESH_COLORS[b % 3], roughness: 0.8, side: THREE.DoubleSide });
      const im = new THREE.InstancedMesh(g, mat, counts[b]);
      im.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
      im.frustumCulled = false;
      return im;
    });
    this.ctx.view.addObject(...this.meshes);
    this.ctx.view.setMeshVisible(false);
  }

  /** Row-major 3x4 transforms into the instanced meshes' column-major 4x4 matrices, in place. */
  private placeInstances(xf: Float32Array): void {
    const lib = this.library;
    if (!lib) return;
    const arrays = this.meshes.map((m) => m.instanceMatrix.array as Float32Array);
    for (let i = 0; i < lib.blasOf.length; i++) {
      const a = arrays[lib.blasOf[i]];
      const o = 16 * this.slotOf[i];
      const x = 12 * i;
      a[o] = xf[x];
      a[o + 1] = xf[x + 4];
      a[o + 2] = xf[x + 8];
      a[o + 3] = 0;
      a[o + 4] = xf[x + 1];
      a[o + 5] = xf[x + 5];
      a[o + 6] = xf[x + 9];
      a[o + 7] = 0;
      a[o + 8] = xf[x + 2];
      a[o + 9] = xf[x + 6];
      a[o + 10] = xf[x + 10];
      a[o + 11] = 0;
      a[o + 12] = xf[x + 3];
      a[o + 13] = xf[x + 7];
      a[o + 14] = xf[x + 11];
      a[o + 15] = 1;
    }
    for (const m of this.meshes) m.instanceMatrix.needsUpdate = true;
  }

  private setRay(ray: RecordedRay | null): void {
    const had = this.steps !== null;
    const s = this.ctx.store.get();
    if (!ray) {
      this.steps = null;
      this.rayOut.textContent = '';
      this.ctx.view.ray.setRayVisible(false);
      if (had) this.ctx.timelineChanged();
      return;
    }
    const cursor = this.steps ? this.steps.cursor : s.step;
    this.steps = new StepList(ray, () => this.ctx.view.requestRender());
    this.steps.cursor = Math.min(cursor, this.steps.length - 1);
    const h = ray.hit;
    const names = this.library?.names ?? [];
    this.rayOut.textContent =
      h.instance >= 0
        ? `The ray hits instance ${h.instance} (a ${names[this.library!.blasOf[h.instance]] ?? 'mesh'}), its triangle ${h.prim}, at t = ${h.t.toFixed(3)}; ${this.steps.length} steps.`
        : `The ray misses every instance; ${this.steps.length} steps.`;
    if (s.ray) this.ctx.view.ray.setRay(s.ray.origin, s.ray.direction, 0, h.instance >= 0 ? h.t : 1);
    this.ctx.view.ray.setRayVisible(s.mode === 'instances');
    const autoplay = this.castPending;
    this.castPending = false;
    this.ctx.timelineChanged({ autoplay });
  }

  private showReadouts(): void {
    const d = this.last;
    const lib = this.library;
    if (!d || !lib) return;
    const recent = this.rows.slice(-30).map((r) => r.tlasMs);
    const med = recent.length ? [...recent].sort((a, b) => a - b)[Math.floor(recent.length / 2)] : NaN;
    const blases = lib.names.map((n, b) => `${n} ${fmt.format(lib.blasTriangles[b])}`).join(', ');
    const items: [string, string][] = [
      ['Instances', `${fmt.format(d.instances)} of ${lib.names.length} meshes`],
      ['BLASes (triangles each, built once)', blases],
      ['Triangles in the scene', fmt.format(d.flatTriangles)],
      [`TLAS rebuild this frame (${d.engine.toUpperCase()})`, ms(d.tlasMs)],
      ['TLAS rebuild, median of the last 30 frames', ms(med)],
      ['One flat BVH over every triangle (built once)', ms(d.flatMs)],
      ['Flat rebuild / TLAS rebuild', Number.isFinite(med) && med > 0 ? `${(d.flatMs / med).toFixed(0)}x` : '–'],
      ['Box tests per ray (64 fixed rays)', num(d.boxTestsPerRay, 1)],
      ['Instances entered per ray', num(d.instanceTestsPerRay, 2)],
    ];
    if (d.heatmap && this.heat.checked) {
      items.push(['Heatmap: box tests per pixel', `mean ${d.heatmap.mean.toFixed(1)}, max ${d.heatmap.max}`]);
    }
    this.readouts.replaceChildren(...items.flatMap(([k, v]) => [el('dt', {}, k), el('dd', {}, v)]));
  }

  private drawChart(): void {
    const d = this.last;
    if (!d) return;
    const width = Math.max(240, Math.min(360, this.chart.clientWidth || 320));
    const rows = this.rows.filter((r) => r.tlasMs > 0);
    const plot = Plot.plot({
      width,
      height: 120,
      marginLeft: 48,
      x: { label: 'frame' },
      y: { label: 'build ms (log)', type: 'log', grid: true },
      marks: [
        Plot.ruleY([d.flatMs], { stroke: '#d9822b', strokeDasharray: '4 3' }),
        Plot.line(rows, { x: 'frame', y: 'tlasMs', stroke: '#2b6cb0' }),
      ],
    });
    this.chart.replaceChildren(
      plot,
      el(
        'p',
        { class: 'motion-chart-caption' },
        'Blue: the TLAS rebuilt each frame. Dashed orange: one flat BVH over all the triangles, built once. Measured in this run.',
      ),
    );
    plotWordsAsHtml(this.chart);
  }

  // ---- the recorded ray's steps ----

  timeline(): EffectTimeline | null {
    return this.ctx.store.get().motionPlaying ? null : this.steps;
  }

  /** Which instance the walk is inside at step k, and the closest hit so far. */
  private contextAt(k: number): StepContext {
    const st = this.steps!;
    const c: StepContext = { instance: -1, blas: -1, xf: -1, best: null };
    for (let j = 0; j <= k; j++) {
      const kind = st.at(j, 0);
      if (kind === EV.enter) {
        c.instance = st.at(j, 2);
        c.blas = st.at(j, 3);
        c.xf = st.at(j, 4);
      } else if (kind === EV.leave) {
        if (st.at(j, 3) === 1) c.best = { instance: st.at(j, 2), prim: st.at(j, 4), t: st.at(j, 5) };
        if (j < k) c.instance = c.blas = c.xf = -1;
      }
    }
    return c;
  }

  private transformText(xf: number): string {
    const t = this.steps!.ray.transforms.subarray(12 * xf, 12 * xf + 12);
    const row = (r: number) => `${[0, 1, 2, 3].map((c) => t[4 * r + c].toFixed(2)).join(' ')}`;
    return `[${row(0)} | ${row(1)} | ${row(2)}]`;
  }

  describeStep(k: number): string {
    const st = this.steps;
    if (!st || k < 0 || k >= st.length) return 'start';
    const kind = st.at(k, 0);
    const level = st.at(k, 1) === 0 ? 'TLAS' : 'BLAS';
    const a = st.at(k, 2);
    const names = this.library?.names ?? [];
    switch (kind) {
      case EV.box:
        return `${level} box of node ${a} tested: ${st.at(k, 4) === 1 ? `hit at t = ${st.at(k, 5).toFixed(3)}` : 'missed'}`;
      case EV.order:
        return `${level} node ${a}: both children hit, nearer node ${st.at(k, 3)} first`;
      case EV.push:
        return `${level} node ${a} pushed (stack depth ${st.at(k, 3)})`;
      case EV.pop:
        return `${level} node ${a} popped`;
      case EV.prune:
        return `${level} node ${a} pruned (${st.at(k, 3) === 0 ? 'box missed' : 'beyond the closest hit'}), ${fmt.format(st.at(k, 4))} ${level === 'TLAS' ? 'instances' : 'triangles'} skipped`;
      case EV.node:
        return `${level} node ${a} visited`;
      case EV.leaf:
        return level === 'TLAS'
          ? `TLAS leaf ${a}: ${st.at(k, 4)} instance${st.at(k, 4) === 1 ? '' : 's'} to enter`
          : `BLAS leaf ${a}: ${st.at(k, 4)} triangles to test`;
      case EV.triangle:
        return `BLAS triangle ${st.at(k, 3)} tested: ${st.at(k, 4) === 1 ? `hit at t = ${st.at(k, 5).toFixed(3)}` : 'missed'}`;
      case EV.best:
        return `closer hit in this instance: triangle ${a} at t = ${st.at(k, 5).toFixed(3)}`;
      case EV.blasDone:
        return `BLAS walk done: ${st.at(k, 3) === 1 ? `hit triangle ${a}` : 'no hit'}`;
      case EV.enter:
        return `enters instance ${a} (BLAS ${st.at(k, 3)}, the ${names[st.at(k, 3)] ?? 'mesh'}), transform ${this.transformText(st.at(k, 4))}: the ray moves into its object space`;
      case EV.leave:
        return st.at(k, 3) === 1
          ? `leaves instance ${a}: new closest hit, its triangle ${st.at(k, 4)} at t = ${st.at(k, 5).toFixed(3)}`
          : `leaves instance ${a}: nothing closer`;
      case EV.done:
        return st.at(k, 4) === 1
          ? `done: instance ${a}, triangle ${st.at(k, 3)}, t = ${st.at(k, 5).toFixed(3)}; ${st.at(k, 6)} box tests, ${st.at(k, 7)} triangle tests, ${st.at(k, 8)} instances entered`
          : `done: no hit; ${st.at(k, 6)} box tests, ${st.at(k, 8)} instances entered`;
      default:
        return `step ${k}`;
    }
  }

  drawStep(frame: DrawFrame): number {
    const st = this.steps;
    const s = this.ctx.store.get();
    this.obb.visible = false;
    this.tri.visible = false;
    if (!st || s.motionPlaying) {
      this.ctx.view.ray.setHit(null);
      return -1;
    }
    this.ctx.view.ray.setRayVisible(true);
    const k = st.cursor;
    const c = k >= 0 ? this.contextAt(k) : { instance: -1, blas: -1, xf: -1, best: null };
    this.ctx.view.ray.setHit(c.best ? c.best.t : null);
    let current = -1;
    // The TLAS boxes tested so far that hit (blue) and the last tested (hit solid, miss dashed orange).
    for (let j = 0; j <= k; j++) {
      if (st.at(j, 1) !== 0) continue;
      const kind = st.at(j, 0);
      if (kind === EV.node || kind === EV.leaf) current = st.at(j, 2);
      if (kind === EV.box && st.at(j, 4) === 1) frame.marks[st.at(j, 2)] = 1;
    }
    if (k >= 0 && st.at(k, 1) === 0 && st.at(k, 0) === EV.box) {
      const o = frame.boxOverlay(st.at(k, 2), st.at(k, 4) === 1 ? HIT_COLOR : MISS_COLOR, 1, st.at(k, 4) !== 1);
      if (o) frame.overlay.push(o);
    }
    if (current >= 0) {
      const o = frame.boxOverlay(current, VISITED_COLOR, 0.9, false);
      if (o) frame.overlay.push(o);
    }
    // Inside an instance: its BLAS box of this step as the oriented box it is in the world, and the tested triangle.
    if (c.instance >= 0 && this.library && k >= 0 && st.at(k, 1) === 1) {
      const kind = st.at(k, 0);
      const xf = st.ray.transforms.subarray(12 * c.xf, 12 * c.xf + 12);
      if (kind === EV.box || kind === EV.node || kind === EV.leaf || kind === EV.prune) {
        this.showObb(this.library.nodeBounds[c.blas], st.at(k, 2), xf, kind === EV.box && st.at(k, 4) !== 1);
      } else if (kind === EV.triangle) {
        this.showTriangle(this.library.meshes[c.blas], st.at(k, 3), xf, st.at(k, 4) === 1);
      }
      frame.labels.push({ position: [xf[3], xf[7], xf[11]], text: `instance ${c.instance}`, kind: 'info' });
    }
    return current;
  }

  private showObb(bounds: Float32Array, node: number, m: Float64Array, missed: boolean): void {
    const o = 6 * node;
    const p = this.obb.geometry.getAttribute('position') as THREE.BufferAttribute;
    const arr = p.array as Float32Array;
    for (let e = 0; e < 24; e++) {
      const c = BOX_EDGES[e];
      const x = bounds[o + (c & 1 ? 3 : 0)];
      const y = bounds[o + (c & 2 ? 4 : 1)];
      const z = bounds[o + (c & 4 ? 5 : 2)];
      arr[3 * e] = m[0] * x + m[1] * y + m[2] * z + m[3];
      arr[3 * e + 1] = m[4] * x + m[5] * y + m[6] * z + m[7];
      arr[3 * e + 2] = m[8] * x + m[9] * y + m[10] * z + m[11];
    }
    p.needsUpdate = true;
    (this.obb.material as THREE.LineBasicMaterial).color.setHex(missed ? MISS_COLOR : CURRENT_COLOR);
    this.obb.visible = true;
  }

  private showTriangle(mesh: Library['meshes'][number], prim: number, m: Float64Array, hit: boolean): void {
    const p = this.tri.geometry.getAttribute('position') as THREE.BufferAttribute;
    const arr = p.array as Float32Array;
    for (let c = 0; c < 3; c++) {
      const v = mesh.indices ? 3 * mesh.indices[3 * prim + c] : 9 * prim + 3 * c;
      const [x, y, z] = [mesh.positions[v], mesh.positions[v + 1], mesh.positions[v + 2]];
      arr[3 * c] = m[0] * x + m[1] * y + m[2] * z + m[3];
      arr[3 * c + 1] = m[4] * x + m[5] * y + m[6] * z + m[7];
      arr[3 * c + 2] = m[8] * x + m[9] * y + m[10] * z + m[11];
    }
    p.needsUpdate = true;
    (this.tri.material as THREE.LineBasicMaterial).color.setHex(hit ? CLOSEST_HIT_COLOR : MISS_COLOR);
    this.tri.visible = true;
  }

  /** Index of the first event of this kind in the recorded ray (-1: none). */
  private firstStepOf(kind: number): number {
    const st = this.steps;
    if (!st) return -1;
    for (let k = 0; k < st.length; k++) if (st.at(k, 0) === kind) return k;
    return -1;
  }

  narration(): string {
    const st = this.steps;
    const s = this.ctx.store.get();
    if (st && !s.motionPlaying && st.cursor >= 0) return this.describeStep(st.cursor);
    const d = this.last;
    if (!d) return 'The instances tumble: each frame only the top-level tree over them is rebuilt.';
    return `Frame: TLAS over ${fmt.format(d.instances)} instances rebuilt in ${d.tlasMs.toFixed(2)} ms; one flat BVH over all ${fmt.format(d.flatTriangles)} triangles took ${d.flatMs.toFixed(0)} ms to build.`;
  }

  snapshot(): Record<string, unknown> {
    const d = this.last;
    return {
      instances: d?.instances ?? null,
      tlasMs: d?.tlasMs ?? null,
      flatMs: d?.flatMs ?? null,
      boxTestsPerRay: d?.boxTestsPerRay ?? null,
      rayHit: d?.ray ? { ...d.ray.hit } : null,
      raySteps: this.steps?.length ?? 0,
      firstEnterStep: this.firstStepOf(EV.enter),
      heatmap: d?.heatmap ? { width: d.heatmap.width, height: d.heatmap.height, max: d.heatmap.max } : null,
      meshesDrawn: this.meshes.length,
      chartFrames: this.rows.length,
    };
  }

  dispose(): void {
    this.unsubscribeCamera();
    this.ctx.view.setIntents({ onAimRay: undefined });
    for (const m of this.meshes) {
      this.ctx.view.removeObject(m);
      m.geometry.dispose();
      (m.material as THREE.Material).dispose();
    }
    this.ctx.view.removeObject(this.obb, this.tri);
    this.ctx.view.setMeshVisible(true);
    this.ctx.view.setHeatmap(null);
    this.section.remove();
  }
}

export const instancesEffect: EffectModule = {
  id: 'instancing',
  simulation: 'instancing',
  // A paused frame is recorded (the state's ray with its steps), and recorded again when the ray or camera changes.
  records: true,
  createView: (ctx) => new InstancesView(ctx),
};
