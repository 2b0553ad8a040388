/**
 * The 3D view, page side: the canvas element, the label layer, pointer and keys, OrbitControls driving the camera,
 * picking (the CPU copy of the mesh and the box list) and the labels' placement. What is drawn is drawn by the
 * renderer side (render-core.ts), in the render worker on the canvas's OffscreenCanvas, or on the page as the
 * fallback (render-host.ts): each requestRender sends it, once per animation frame, the camera and what changed
 * (RenderCommands; the overlay, the ray layer and the effects' plain three.js objects through the object mirror).
 * The renderer reports each frame it drew, so renderCount, renderPending and whenFramed say what is on screen.
 * Renders on demand only: a still scene draws no frames. The view keeps no app state of its own.
 */
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import type { BoxSet, MeshAttributes } from '../worker/protocol';
import { BoxSelection, type BoxFilter, type DrawnBoxSet, type InstanceRange } from './box-selection';
import { MirrorSource, assertMirrorable, transferablesOf } from './object-mirror';
import { OverlayBoxes, type OverlayBox } from './overlay-boxes';
import { RayLayer, type Vec3 } from './ray-layer';
import type { FrameReport, FromRenderer, RenderCommand, StreamedArray } from './render-protocol';
import { mainHost, workerHost, type RenderHost, type RenderHostKind } from './render-host';

export interface SceneData {
  positions: Float32Array;
  indices: Uint32Array;
  boxes: BoxSet;
  camera: { direction: [number, number, number]; up: [number, number, number] };
  /** Normals and bounds computed in the worker (src/worker/mesh-attributes.ts); derived here when absent. */
  attributes?: MeshAttributes;
}

export interface ViewLabel {
  position: Vec3;
  text: string;
  /** CSS modifier: hit, miss, pruned, beyond, hitpoint, info. */
  kind: string;
}

/** What pointer input on the canvas means to the app. */
export interface ViewIntents {
  /** A click (no drag) on the mesh (onMesh) or the background: aim the ray at `point`. */
  onAim?(point: Vec3, onMesh: boolean): void;
  /**
   * The same click as the camera's ray through the clicked pixel (origin: the camera; direction: unit), for a scene
   * whose drawn geometry is not the view's mesh (instances): the core's own traversal then finds what it hits.
   */
  onAimRay?(origin: Vec3, direction: Vec3): void;
  /** The ray origin handle is being dragged (final = the pointer was released). */
  onOriginDrag?(origin: Vec3, final: boolean): void;
  /** The deepest drawn box under the pointer changed (-1: none). Box index into the BoxSet. */
  onHoverBox?(box: number): void;
  /** Shift-click: select the deepest drawn box under the pointer (-1: none). */
  onSelectBox?(box: number): void;
}

/** A point an effect lets the learner drag: its object's position is the point; onDrag gets the new one. */
export interface EffectHandle {
  object: THREE.Object3D;
  onDrag(point: Vec3, final: boolean): void;
}

export interface HeatmapImage {
  width: number;
  height: number;
  /** RGBA, row 0 = top. */
  rgba: Uint8ClampedArray;
}

const CLICK_SLOP_PX = 5;
const HANDLE_GRAB_PX = 16;
/** A finger is less exact than a mouse: the origin dot can be grabbed from further away by touch. */
const HANDLE_GRAB_TOUCH_PX = 28;

/** What the renderer reported last, and what the page has sent since. */
interface RendererStatus {
  ready: boolean;
  gpu: string;
  /** Frames the renderer drew (its report). */
  count: number;
  /** The last frame message the renderer had applied when it drew. */
  seq: number;
  ranges: InstanceRange[];
  uploading: boolean;
  pending: boolean;
}

/**
 * Elements per chunk of a streamed array (256 KB of floats: a 1 MB chunk's copy and post took 30-90 ms of one task
 * at load 16 in a profile), and the main-thread time spent streaming per task.
 */
const STREAM_CHUNK = 64 * 1024;
const STREAM_SLICE_MS = 6;

interface Stream {
  id: number;
  /** A newer stream of the same slot replaces one not yet complete. */
  slot: string;
  parts: { path: string; array: StreamedArray; offset: number }[];
  /** Queued once every chunk is posted. */
  command: RenderCommand;
}

export interface SceneViewOptions {
  /** Where the renderer runs: the render worker (default where possible) or the page (`?render=main`). */
  render?: RenderHostKind;
}

/**
 * The sphere the camera frames: the mesh's bounding sphere grown to hold the root box's corners too. The root box
 * is drawn and reaches past the mesh's sphere (its half-diagonal is the larger radius), so framing the mesh alone
 * clipped the root box at the view's edge.
 */
export function framingSphere(meshSphere: THREE.Sphere, boxes: BoxSet | null): THREE.Sphere {
  const out = meshSphere.clone();
  const b = boxes?.bounds;
  if (!b || b.length < 6) return out;
  const min = new THREE.Vector3(b[0], b[1], b[2]);
  const max = new THREE.Vector3(b[3], b[4], b[5]);
  if (!(max.x >= min.x && max.y >= min.y && max.z >= min.z)) return out;
  const root = new THREE.Sphere(min.clone().add(max).multiplyScalar(0.5), min.distanceTo(max) / 2);
  return out.radius > 0 ? out.union(root) : root;
}

export class SceneView {
  /** The canvas on the page (its drawing is done by the renderer side, possibly in the render worker). */
  readonly canvas: HTMLCanvasElement;
  readonly ray = new RayLayer();
  private host!: RenderHost;
  private readonly camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1000);
  private readonly controls: OrbitControls;
  private readonly overlay = new OverlayBoxes();
  /** The page's objects the renderer draws a mirror of (overlay, ray layer, effects' objects); never drawn here. */
  private readonly objects = new THREE.Group();
  private readonly mirror = new MirrorSource(this.objects);
  private overlayBoxes = 0;
  private readonly labelLayer: HTMLElement;
  private labels: { label: ViewLabel; el: HTMLElement }[] = [];
  /** The mesh on the CPU, for picking. */
  private pickMesh: THREE.Mesh | null = null;
  private data: SceneData | null = null;
  private boxSet: BoxSet | null = null;
  private selection: BoxSelection | null = null;
  /** The ranges the filter asks for (the renderer reports those it drew: drawnBoxes). */
  private wanted: InstanceRange[] = [];
  private boxesVisible = true;
  private boxesDimmed = false;
  private meshVisible = true;
  private meshOpacity = 1;
  private heatmap: HeatmapImage | null = null;
  private sphere = new THREE.Sphere(new THREE.Vector3(), 1);
  /** Commands for the renderer, sent with the next frame message. */
  private queue: RenderCommand[] = [];
  private transfers: Transferable[] = [];
  private seq = 0;
  /** The frame message that carried the latest data or boxes (uploads follow it). */
  private dataSeq = -1;
  private status: RendererStatus = {
    ready: false,
    gpu: '',
    count: 0,
    seq: 0,
    ranges: [],
    uploading: false,
    pending: false,
  };
  private frameRequested = false;
  private suspended = false;
  private frameWanted = false;
  /** The renderer has confirmed the suspension (its count then is final until resumed). */
  private held = false;
  private readonly resizeObserver: ResizeObserver;
  private intents: ViewIntents = {};
  private readonly cameraListeners = new Set<(moving: boolean) => void>();
  private readonly gestureListeners = new Set<() => void>();
  private framing: SceneData['camera'] | null = null;
  /** The camera is where the scene's framing put it (no gesture or link moved it since): a resize frames again. */
  private atFraming = false;
  private down: { x: number; y: number; id: number } | null = null;
  private dragging = false;
  /** A draggable point an effect put in the scene (the nearest-point probe, the moving mesh, the second camera). */
  private effectHandle: EffectHandle | null = null;
  /** Which handle the current drag holds. */
  private dragged: 'ray' | 'effect' = 'ray';
  private hoverPending = false;
  private hoverXY: [number, number] | null = null;
  private hovered = -1;
  private readonly raycaster = new THREE.Raycaster();
  private size = { width: 1, height: 1, ratio: 1 };
  private sizeKey = '';
  private frameProbes: { seq: number; resolve: (t: { render: number; present: number }) => void }[] = [];
  private pixelRequests = new Map<number, (px: { width: number; height: number; data: Uint8Array }) => void>();
  private nextPixelId = 1;
  private streams: Stream[] = [];
  private streamId = 0;
  private streamScheduled = false;
  /** Yields between stream slices (a message, not a timer: no 4 ms clamp). */
  private readonly streamTick = new MessageChannel();
  /** Why the render worker was given up for the page's renderer (null: it was not). */
  fallbackReason: string | null = null;

  constructor(
    private readonly container: HTMLElement,
    options: SceneViewOptions = {},
  ) {
    this.canvas = this.makeCanvas();
    container.appendChild(this.canvas);
    this.labelLayer = document.createElement('div');
    this.labelLayer.className = 'view-labels';
    this.labelLayer.setAttribute('aria-hidden', 'true');
    container.appendChild(this.labelLayer);
    this.startHost(options.render ?? 'worker');
    this.streamTick.port1.onmessage = () => {
      this.streamScheduled = false;
      this.streamSlice();
    };

    this.objects.add(this.overlay.group, this.ray.group);

    // Registered before OrbitControls so a grab of the ray origin can switch the controls off first.
    this.listen(this.canvas);
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.addEventListener('change', () => {
      this.requestRender();
      for (const fn of this.cameraListeners) fn(true);
    });
    this.controls.addEventListener('end', () => {
      this.atFraming = false;
      for (const fn of this.cameraListeners) fn(false);
      for (const fn of this.gestureListeners) fn();
    });

    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
    this.watchPixelRatio();
    this.resize();
  }

  private makeCanvas(): HTMLCanvasElement {
    const canvas = document.createElement('canvas');
    canvas.setAttribute('data-testid', 'view-canvas');
    // It takes keys (arrows turn the camera), so it is an interactive widget, not an image; its description
    // (aria-describedby, set by the page) is the view's state in words.
    canvas.setAttribute('role', 'application');
    canvas.setAttribute('aria-roledescription', '3D view');
    canvas.setAttribute(
      'aria-label',
      'The mesh and its bounding boxes. Keys: arrows turn the camera, + and - zoom, Space plays, D describes the view, ? lists every key. Click or tap to aim the ray, shift-click to select a box, drag to turn.',
    );
    canvas.tabIndex = 0;
    canvas.style.width = '100%';
    canvas.style.height = '100%';
    canvas.style.display = 'block';
    return canvas;
  }

  private listen(canvas: HTMLCanvasElement): void {
    canvas.addEventListener('pointerdown', (e) => this.pointerDown(e));
    canvas.addEventListener('pointermove', (e) => this.pointerMove(e));
    canvas.addEventListener('pointerup', (e) => this.pointerUp(e));
    canvas.addEventListener('pointerleave', () => this.setHovered(-1));
    canvas.addEventListener('keydown', (e) => this.keyDown(e));
  }

  private startHost(kind: RenderHostKind): void {
    const receive = (msg: FromRenderer) => this.receive(msg);
    if (kind === 'worker') {
      try {
        this.host = workerHost(this.canvas, receive);
        return;
      } catch (e) {
        this.fallbackReason = e instanceof Error ? e.message : String(e);
      }
    }
    this.host = mainHost(this.canvas, receive);
  }

  /**
   * The render worker could not draw (no WebGL 2 in workers, a failed start): the page's own renderer takes over, on
   * a fresh canvas (the old one belongs to the worker now), and is sent the whole state again.
   */
  private fallBack(reason: string): void {
    this.fallbackReason = reason;
    console.warn(`BVH Lab: drawing on the page instead of the render worker (${reason})`);
    this.host.dispose();
    const fresh = this.makeCanvas();
    for (const a of ['aria-describedby']) {
      const v = this.canvas.getAttribute(a);
      if (v !== null) fresh.setAttribute(a, v);
    }
    this.canvas.replaceWith(fresh);
    (this as { canvas: HTMLCanvasElement }).canvas = fresh;
    this.listen(fresh);
    this.controls.disconnect();
    this.controls.connect(fresh);
    this.status = { ...this.status, ready: false, pending: false };
    this.host = mainHost(fresh, (msg) => this.receive(msg));
    this.resendAll();
  }

  /** Which host draws: the render worker or the page. */
  get renderHost(): RenderHostKind {
    return this.host.kind;
  }

  /** The GPU the renderer reported (SwiftShader: software WebGL); empty until it is ready. */
  get gpu(): string {
    return this.status.gpu;
  }

  /** Kept for callers that only need the element (the renderer itself may live in another thread). */
  get renderer(): { domElement: HTMLCanvasElement } {
    return { domElement: this.canvas };
  }

  private receive(msg: FromRenderer): void {
    switch (msg.kind) {
      case 'ready':
        this.status.ready = true;
        this.status.gpu = msg.gpu;
        break;
      case 'failed':
        if (this.host.kind === 'worker' && !this.status.ready) this.fallBack(msg.message);
        else console.error(`BVH Lab renderer: ${msg.message}`);
        break;
      case 'framed':
        this.framed(msg);
        break;
      case 'held':
        this.status.count = msg.count;
        this.held = this.suspended;
        break;
      case 'presented': {
        const done = this.frameProbes.filter((p) => p.seq <= msg.seq);
        this.frameProbes = this.frameProbes.filter((p) => p.seq > msg.seq);
        for (const p of done) p.resolve({ render: msg.renderMs, present: msg.present });
        break;
      }
      case 'pixels': {
        const r = this.pixelRequests.get(msg.id);
        this.pixelRequests.delete(msg.id);
        r?.({ width: msg.width, height: msg.height, data: msg.data });
        break;
      }
    }
  }

  private framed(r: FrameReport): void {
    this.status.count = r.count;
    this.status.seq = r.seq;
    this.status.ranges = r.ranges;
    this.status.uploading = r.uploading;
    this.status.pending = r.pending;
  }

  /** Everything the renderer draws, queued again (a new renderer: the fallback). */
  private resendAll(): void {
    this.queue = [];
    this.transfers = [];
    this.sizeKey = '';
    this.resize();
    this.streams = [];
    if (this.data && this.boxSet) this.queueData(this.data, this.boxSet);
    if (this.heatmap) this.send({ type: 'heatmap', image: this.heatmap });
    this.mirror.forget();
    this.requestRender();
  }

  private send(c: RenderCommand, transfer: Transferable[] = []): void {
    this.queue.push(c);
    this.transfers.push(...transfer);
  }

  setIntents(intents: ViewIntents): void {
    // Merged: the page shell sets hover and selection, ray mode sets aiming and dragging.
    this.intents = { ...this.intents, ...intents };
  }

  /** Called when the user has moved the camera (a drag, wheel or key ended), not when the page moved it. */
  onCameraGesture(fn: () => void): () => void {
    this.gestureListeners.add(fn);
    return () => this.gestureListeners.delete(fn);
  }

  /** Frames the scene as its description says (the camera of a state without one). */
  resetCamera(): void {
    if (!this.framing) return;
    this.frame(this.framing);
    this.requestRender();
    for (const fn of this.cameraListeners) fn(false);
  }

  /** Called with moving = true on every camera change and false when a camera gesture ends. */
  onCamera(fn: (moving: boolean) => void): () => void {
    this.cameraListeners.add(fn);
    return () => this.cameraListeners.delete(fn);
  }

  setData(data: SceneData): void {
    this.clear();
    const cpu = new THREE.BufferGeometry();
    cpu.setAttribute('position', new THREE.BufferAttribute(data.positions, 3));
    cpu.setIndex(new THREE.BufferAttribute(data.indices, 1));
    if (data.attributes) {
      const { center, radius } = data.attributes.sphere;
      cpu.boundingSphere = new THREE.Sphere(new THREE.Vector3(...center), radius);
    } else {
      cpu.computeBoundingSphere();
    }
    // Picking reads this copy; the renderer draws its own (normals are worked out there when absent).
    this.pickMesh = new THREE.Mesh(cpu);
    this.data = data;
    this.setBoxSet(data.boxes);
    this.sphere = cpu.boundingSphere?.clone() ?? new THREE.Sphere();
    if (!(this.sphere.radius > 0)) this.sphere.radius = 1;
    this.ray.setMesh(data.positions, data.indices, this.sphere.radius);
    this.overlay.setDashScale(this.sphere.radius * 0.02);
    this.meshVisible = true;
    this.meshOpacity = 1;
    this.queueData(data, data.boxes);
    this.framing = data.camera;
    this.frame(data.camera);
    this.requestRender();
  }

  private queueData(data: SceneData, boxes: BoxSet): void {
    const s = this.sphere;
    this.send({ type: 'clear' });
    this.stream(
      'data',
      {
        type: 'data',
        positions: data.positions,
        indices: data.indices,
        normals: data.attributes?.normals ?? null,
        sphere: [s.center.x, s.center.y, s.center.z, s.radius],
        boxes: drawnPart(boxes),
      },
      ['positions', 'indices', ...(data.attributes ? ['normals'] : []), ...BOX_PATHS],
    );
  }

  /**
   * Sends a command whose big arrays go ahead as chunks, each copied and transferred in its own slice of main-thread
   * time (a structured clone of the 871k dragon's arrays was one 1.2 s task: docs/performance.md). The command itself
   * follows the last chunk, with the renderer state that must hold after it (filter, switches).
   */
  private stream(slot: string, command: RenderCommand, paths: string[]): void {
    this.streams = this.streams.filter((x) => x.slot !== slot);
    const id = ++this.streamId;
    const skeleton = { ...command, stream: id } as Record<string, unknown>;
    const parts: Stream['parts'] = [];
    for (const path of paths) {
      const [head, tail] = path.split('.');
      const holder = tail ? (skeleton[head] = { ...(skeleton[head] as object) }) : skeleton;
      const key = tail ?? head;
      const a = (holder as Record<string, StreamedArray>)[key];
      if (a.length === 0) continue;
      (holder as Record<string, StreamedArray>)[key] = new (a.constructor as new (n: number) => StreamedArray)(0);
      parts.push({ path, array: a, offset: 0 });
    }
    this.streams.push({ id, slot, parts, command: skeleton as RenderCommand });
    this.pumpStreams();
  }

  private pumpStreams(): void {
    if (this.streamScheduled || this.streams.length === 0) return;
    this.streamScheduled = true;
    this.streamTick.port2.postMessage(null);
  }

  private streamSlice(): void {
    const t0 = performance.now();
    while (this.streams.length > 0 && performance.now() - t0 < STREAM_SLICE_MS) {
      const s = this.streams[0];
      const part = s.parts[0];
      if (!part) {
        this.streams.shift();
        this.send(s.command);
        if (s.command.type === 'data' || s.command.type === 'boxes') {
          this.dataSeq = this.seq + 1;
          this.sendSwitches();
        }
        this.requestRender();
        continue;
      }
      const n = Math.min(part.array.length - part.offset, STREAM_CHUNK);
      const data = part.array.slice(part.offset, part.offset + n);
      const { path, offset } = part;
      this.host.post({ kind: 'chunk', stream: s.id, path, length: part.array.length, offset, data }, [data.buffer]);
      part.offset += n;
      if (part.offset >= part.array.length) s.parts.shift();
    }
    this.pumpStreams();
  }

  /** The page's filter and switches, for a renderer that has just replaced its boxes or mesh. */
  private sendSwitches(): void {
    if (this.selection) this.send({ type: 'box-filter', filter: this.selection.getFilter() });
    this.send({ type: 'boxes-visible', visible: this.boxesVisible });
    this.send({ type: 'boxes-dimmed', dimmed: this.boxesDimmed });
    this.send({ type: 'mesh-visible', visible: this.meshVisible });
    this.send({ type: 'mesh-opacity', opacity: this.meshOpacity });
  }

  private setBoxSet(boxes: BoxSet): void {
    const filter = this.selection?.getFilter();
    this.boxSet = boxes;
    this.selection = new BoxSelection(boxes);
    if (filter) this.selection.setFilter({ ...filter, only: null });
    this.wanted = this.selection.ranges().filter((r) => r.count > 0);
  }

  /**
   * Moves the mesh's vertices (a frame of a moving scene: same vertex count), keeping the camera; the normals follow
   * (worked out by the renderer). Returns false (and changes nothing) when the count differs.
   */
  setPositions(positions: Float32Array): boolean {
    const attr = this.pickMesh?.geometry.getAttribute('position') as THREE.BufferAttribute | undefined;
    if (!attr || attr.array.length !== positions.length) return false;
    (attr.array as Float32Array).set(positions);
    attr.needsUpdate = true;
    this.stream('positions', { type: 'positions', positions }, ['positions']);
    this.requestRender();
    return true;
  }

  /** Replaces the tree's boxes (a rebuilt tree over the same mesh), keeping the mesh, camera and filter. */
  setBoxes(boxes: BoxSet): void {
    this.setBoxSet(boxes);
    this.stream('boxes', { type: 'boxes', boxes: drawnPart(boxes) }, BOX_PATHS);
    this.requestRender();
  }

  /**
   * New bounds for the boxes on screen (a refitted tree: same nodes, same order), copied into the box buffers in
   * place and re-uploaded: no new geometry. Returns false (and changes nothing) when the box count differs.
   */
  updateBoxBounds(bounds: Float32Array): boolean {
    if (!this.boxSet || bounds.length !== this.boxSet.bounds.length) return false;
    this.boxSet.bounds.set(bounds);
    this.stream('box-bounds', { type: 'box-bounds', bounds }, ['bounds']);
    this.requestRender();
    return true;
  }

  get center(): Vec3 {
    return [this.sphere.center.x, this.sphere.center.y, this.sphere.center.z];
  }
  get radius(): number {
    return this.sphere.radius;
  }

  /** Deepest box level of the current tree (-1 when there is none). */
  get maxDepth(): number {
    return this.selection ? this.selection.maxDepth : -1;
  }

  setDepthRange(min: number, max: number): void {
    if (this.selection) this.setBoxFilter({ ...this.selection.getFilter(), minDepth: min, maxDepth: max });
  }

  setBoxFilter(filter: BoxFilter): void {
    if (this.selection) {
      this.selection.setFilter(filter);
      this.wanted = this.selection.ranges().filter((r) => r.count > 0);
      this.send({ type: 'box-filter', filter: { ...filter } });
    }
    this.requestRender();
  }

  setBoxesVisible(visible: boolean): void {
    this.boxesVisible = visible;
    this.send({ type: 'boxes-visible', visible });
    this.requestRender();
  }

  setBoxesDimmed(dimmed: boolean): void {
    this.boxesDimmed = dimmed;
    this.send({ type: 'boxes-dimmed', dimmed });
    this.requestRender();
  }

  /** Shows or hides the scene's mesh (an effect that draws the scene its own way, e.g. as instanced meshes). */
  setMeshVisible(visible: boolean): void {
    this.meshVisible = visible;
    this.send({ type: 'mesh-visible', visible });
    this.requestRender();
  }

  setMeshOpacity(opacity: number): void {
    if (!this.data) return;
    this.meshOpacity = opacity;
    this.send({ type: 'mesh-opacity', opacity });
    this.requestRender();
  }

  setOverlay(boxes: readonly OverlayBox[]): void {
    this.overlay.set(boxes);
    this.overlayBoxes = boxes.length;
    this.requestRender();
  }

  /** Boxes drawn on top of the tree's boxes now (the mode's highlights, hover, selection): tests. */
  overlayCount(): number {
    return this.overlayBoxes;
  }

  /**
   * Node ids of the boxes the renderer drew in its last frame, and the instance ranges it drew them with (tests;
   * wait for a frame after a change, e.g. whenFramed, for this to include it).
   */
  drawnBoxes(): { nodes: number[]; ranges: InstanceRange[] } {
    if (!this.selection || !this.boxSet) return { nodes: [], ranges: [] };
    const ranges = this.status.ranges.map((r) => ({ ...r }));
    return { nodes: this.selection.nodeIdsOf(ranges), ranges };
  }

  /** The tree's boxes as drawn now: shown at all, dimmed to one grey, and the depths with a box on screen. */
  boxesDrawn(): { visible: boolean; dimmed: boolean; depths: number[] } {
    if (!this.selection || !this.boxesVisible) return { visible: false, dimmed: false, depths: [] };
    const depths = [...new Set(this.wanted.map((r) => r.depth))].sort((x, y) => x - y);
    return { visible: depths.length > 0, dimmed: this.boxesDimmed, depths };
  }

  visibleBoxCount(): number {
    return this.wanted.reduce((s, r) => s + r.count, 0);
  }

  setLabels(labels: readonly ViewLabel[]): void {
    for (const l of this.labels) l.el.remove();
    this.labels = labels.map((label) => {
      const el = document.createElement('div');
      el.className = `view-label view-label--${label.kind}`;
      el.textContent = label.text;
      this.labelLayer.appendChild(el);
      return { label, el };
    });
    this.placeLabels();
    this.requestRender();
  }

  /** Shows a heatmap image over the whole view (null: back to the normal scene). */
  setHeatmap(image: HeatmapImage | null): void {
    this.heatmap = image;
    this.send({ type: 'heatmap', image });
    this.requestRender();
  }

  get heatmapShown(): boolean {
    return this.heatmap !== null;
  }

  /** Camera rays for a w x h image of the current view: origin and directions through the 4 image corners. */
  cameraRays(): { origin: Vec3; corners: number[] } {
    this.camera.updateMatrixWorld();
    const o = this.camera.position;
    const corners: number[] = [];
    for (const [x, y] of [
      [-1, 1],
      [1, 1],
      [-1, -1],
      [1, -1],
    ]) {
      const p = new THREE.Vector3(x, y, 1).unproject(this.camera).sub(o);
      corners.push(p.x, p.y, p.z);
    }
    return { origin: [o.x, o.y, o.z], corners };
  }

  /** Size of the drawing area in CSS pixels. */
  cssSize(): { width: number; height: number } {
    return { width: Math.max(1, this.container.clientWidth), height: Math.max(1, this.container.clientHeight) };
  }

  viewDirection(): Vec3 {
    const d = new THREE.Vector3();
    this.camera.getWorldDirection(d);
    return [d.x, d.y, d.z];
  }

  // ---- pointer and keyboard ----

  private pointerRay(clientX: number, clientY: number): THREE.Ray {
    const r = this.canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    return this.raycaster.ray;
  }

  /** Screen position (CSS px relative to the view) of a 3D point; null when behind the camera. */
  project(p: Vec3): [number, number] | null {
    this.camera.updateMatrixWorld();
    const v = new THREE.Vector3(...p).project(this.camera);
    if (v.z > 1) return null;
    // The size the renderer was last given (the container may have been resized since; the next frame follows).
    const { width, height } = this.size;
    return [((v.x + 1) / 2) * width, ((1 - v.y) / 2) * height];
  }

  /** Where the ray through a client point meets the mesh, or else the plane through the centre facing the camera. */
  aimPoint(clientX: number, clientY: number): { point: Vec3; onMesh: boolean } {
    const ray = this.pointerRay(clientX, clientY);
    if (this.pickMesh) {
      const hits = this.raycaster.intersectObject(this.pickMesh, false);
      if (hits.length > 0) {
        const p = hits[0].point;
        return { point: [p.x, p.y, p.z], onMesh: true };
      }
    }
    const normal = new THREE.Vector3(...this.viewDirection());
    const plane = new THREE.Plane().setFromNormalAndCoplanarPoint(normal, this.sphere.center);
    const p = new THREE.Vector3();
    if (!ray.intersectPlane(plane, p)) p.copy(ray.at(this.sphere.radius * 2, p));
    return { point: [p.x, p.y, p.z], onMesh: false };
  }

  /** The deepest drawn box the pointer ray passes through (nearest entry among equals), -1 if none. */
  boxAt(clientX: number, clientY: number): number {
    const sel = this.selection;
    const set = this.boxSet;
    if (!sel || !set || !this.boxesVisible) return -1;
    const ray = this.pointerRay(clientX, clientY);
    const box = new THREE.Box3();
    const hit = new THREE.Vector3();
    let best = -1;
    let bestDepth = -1;
    let bestT = Infinity;
    // Only the levels drawn can be hit: the default range keeps this to the top few levels even on big trees.
    const [lo, hi] = sel.levelSpan();
    for (let d = lo; d < hi; d++) {
      for (let b = set.depthStart[d]; b < set.depthStart[d + 1]; b++) {
        if (d < bestDepth || !sel.passes(b, d)) continue;
        const o = b * 6;
        box.min.set(set.bounds[o], set.bounds[o + 1], set.bounds[o + 2]);
        box.max.set(set.bounds[o + 3], set.bounds[o + 4], set.bounds[o + 5]);
        if (!ray.intersectBox(box, hit)) continue;
        const t = hit.distanceTo(ray.origin);
        if (d > bestDepth || t < bestT) {
          best = b;
          bestDepth = d;
          bestT = t;
        }
      }
    }
    return best;
  }

  /**
   * Adds an effect's own objects to the scene (a second mesh, a probe, a frustum); removeObject takes them out. The
   * effect owns and disposes them. They stay plain three.js objects on the page, mutated as usual: the renderer
   * draws a mirror of them (object-mirror.ts; an object it cannot mirror is refused here, by name).
   */
  addObject(...objects: THREE.Object3D[]): void {
    for (const o of objects) assertMirrorable(o);
    this.objects.add(...objects);
    this.requestRender();
  }

  removeObject(...objects: THREE.Object3D[]): void {
    this.objects.remove(...objects);
    this.requestRender();
  }

  /** The effect's draggable point (null: none). Grabbed like the ray's origin handle, and dragged in the view plane. */
  setEffectHandle(handle: EffectHandle | null): void {
    this.effectHandle = handle;
  }

  private handleGrabbed(clientX: number, clientY: number, touch = false): boolean {
    const h = this.effectHandle;
    if (h && h.object.visible && this.nearPoint(clientX, clientY, h.object.position, touch)) {
      this.dragged = 'effect';
      return true;
    }
    if (!this.ray.rayVisible) return false;
    this.dragged = 'ray';
    return this.nearPoint(clientX, clientY, this.ray.handle.position, touch);
  }

  private nearPoint(clientX: number, clientY: number, p: THREE.Vector3, touch = false): boolean {
    const s = this.project([p.x, p.y, p.z]);
    if (!s) return false;
    const r = this.canvas.getBoundingClientRect();
    return (
      Math.hypot(clientX - r.left - s[0], clientY - r.top - s[1]) <= (touch ? HANDLE_GRAB_TOUCH_PX : HANDLE_GRAB_PX)
    );
  }

  private pointerDown(e: PointerEvent): void {
    if (e.button !== 0) return;
    this.down = { x: e.clientX, y: e.clientY, id: e.pointerId };
    if (this.handleGrabbed(e.clientX, e.clientY, e.pointerType === 'touch')) {
      this.dragging = true;
      this.controls.enabled = false;
      this.canvas.setPointerCapture(e.pointerId);
      e.preventDefault();
    }
  }

  private dragPoint(e: PointerEvent): Vec3 {
    const ray = this.pointerRay(e.clientX, e.clientY);
    const normal = new THREE.Vector3(...this.viewDirection());
    const from =
      this.dragged === 'effect' && this.effectHandle ? this.effectHandle.object.position : this.ray.handle.position;
    const plane = new THREE.Plane().setFromNormalAndCoplanarPoint(normal, from);
    const p = new THREE.Vector3();
    if (!ray.intersectPlane(plane, p)) p.copy(from);
    return [p.x, p.y, p.z];
  }

  private drag(point: Vec3, final: boolean): void {
    if (this.dragged === 'effect') this.effectHandle?.onDrag(point, final);
    else this.intents.onOriginDrag?.(point, final);
  }

  private pointerMove(e: PointerEvent): void {
    if (this.dragging) {
      this.drag(this.dragPoint(e), false);
      return;
    }
    if (e.buttons !== 0) return;
    this.hoverXY = [e.clientX, e.clientY];
    if (this.hoverPending) return;
    this.hoverPending = true;
    requestAnimationFrame(() => {
      this.hoverPending = false;
      if (this.hoverXY) this.setHovered(this.boxAt(this.hoverXY[0], this.hoverXY[1]));
    });
  }

  private setHovered(box: number): void {
    if (box === this.hovered) return;
    this.hovered = box;
    if (box < 0) this.hoverXY = null;
    this.intents.onHoverBox?.(box);
  }

  private pointerUp(e: PointerEvent): void {
    const down = this.down;
    this.down = null;
    if (this.dragging) {
      this.dragging = false;
      this.controls.enabled = true;
      this.drag(this.dragPoint(e), true);
      return;
    }
    if (!down || down.id !== e.pointerId) return;
    if (Math.hypot(e.clientX - down.x, e.clientY - down.y) > CLICK_SLOP_PX) return;
    if (e.shiftKey) {
      this.intents.onSelectBox?.(this.boxAt(e.clientX, e.clientY));
      return;
    }
    if (this.intents.onAimRay) {
      const r = this.pointerRay(e.clientX, e.clientY);
      this.intents.onAimRay([r.origin.x, r.origin.y, r.origin.z], [r.direction.x, r.direction.y, r.direction.z]);
    }
    const aim = this.aimPoint(e.clientX, e.clientY);
    this.intents.onAim?.(aim.point, aim.onMesh);
  }

  /** Keyboard camera: arrows orbit around the target, + and - zoom (the canvas must have focus). */
  private keyDown(e: KeyboardEvent): void {
    const step = Math.PI / 24;
    let turned = true;
    const offset = this.camera.position.clone().sub(this.controls.target);
    const sph = new THREE.Spherical().setFromVector3(offset);
    if (e.key === 'ArrowLeft') sph.theta -= step;
    else if (e.key === 'ArrowRight') sph.theta += step;
    else if (e.key === 'ArrowUp') sph.phi = Math.max(0.05, sph.phi - step);
    else if (e.key === 'ArrowDown') sph.phi = Math.min(Math.PI - 0.05, sph.phi + step);
    else if (e.key === '+' || e.key === '=') sph.radius *= 0.9;
    else if (e.key === '-') sph.radius /= 0.9;
    else turned = false;
    if (!turned) return;
    e.preventDefault();
    e.stopPropagation();
    offset.setFromSpherical(sph);
    this.camera.position.copy(this.controls.target).add(offset);
    this.controls.update();
    this.atFraming = false;
    for (const fn of this.cameraListeners) fn(false);
    for (const fn of this.gestureListeners) fn();
  }

  // ---- framing, sizing, drawing ----

  private frame(cam: SceneData['camera']): void {
    const sphere = framingSphere(this.sphere, this.data?.boxes ?? null);
    const dir = new THREE.Vector3(...cam.direction).normalize();
    // The narrower of the two fields of view decides: on an upright phone the width, not the height, is tighter.
    const halfV = THREE.MathUtils.degToRad(this.camera.fov / 2);
    const halfH = Math.atan(Math.tan(halfV) * Math.max(1e-3, this.camera.aspect));
    const dist = ((sphere.radius || 1) / Math.sin(Math.min(halfV, halfH))) * 1.05;
    this.camera.up.set(...cam.up);
    this.camera.position.copy(sphere.center).addScaledVector(dir, dist);
    this.camera.near = dist / 100;
    this.camera.far = dist * 10;
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(sphere.center);
    this.controls.update();
    this.atFraming = true;
  }

  /** Re-renders at the new pixel ratio when the page moves to a screen of another density (or zooms). */
  private watchPixelRatio(): void {
    if (typeof matchMedia !== 'function') return;
    const mq = matchMedia(`(resolution: ${window.devicePixelRatio || 1}dppx)`);
    mq.addEventListener(
      'change',
      () => {
        this.resize();
        this.watchPixelRatio();
      },
      { once: true },
    );
  }

  private resize(): void {
    const { width: w, height: h } = this.cssSize();
    const ratio = Math.min(window.devicePixelRatio || 1, 2);
    // The renderer reallocates its drawing buffer on a size message (hundreds of ms in software WebGL): only a real
    // change of size or density sends one. The ResizeObserver also fires for layout changes that keep the size.
    const key = `${w}x${h}@${ratio}`;
    if (key === this.sizeKey) return;
    this.sizeKey = key;
    this.size = { width: w, height: h, ratio };
    this.send({ type: 'size', width: w, height: h, ratio });
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    // A new shape of view (a phone turned, the one-column layout) needs its own distance to keep the scene in view.
    if (this.atFraming && this.framing) this.frame(this.framing);
    this.requestRender();
    for (const fn of this.cameraListeners) fn(false);
  }

  private placeLabels(): void {
    // A label that would overlap an earlier one is pushed down a line, so stacked boxes stay readable.
    const taken: [number, number, number][] = []; // centre x, top y, half width
    for (const { label, el } of this.labels) {
      const s = this.project(label.position);
      if (!s) {
        el.hidden = true;
        continue;
      }
      el.hidden = false;
      const [x] = s;
      let y = s[1];
      const half = (el.offsetWidth || 120) / 2 + 4;
      while (taken.some(([tx, ty, th]) => Math.abs(tx - x) < th + half && Math.abs(ty - y) < 20)) y += 20;
      taken.push([x, y, half]);
      el.style.transform = `translate(${Math.round(x)}px, ${Math.round(y)}px)`;
    }
  }

  /** The camera as the app state keeps it: where it is and the point it orbits (looks at). */
  getCamera(): { position: Vec3; target: Vec3 } {
    const p = this.camera.position;
    const t = this.controls.target;
    return { position: [p.x, p.y, p.z], target: [t.x, t.y, t.z] };
  }

  /** Puts the camera at `position` looking at `target` (a link's camera); the scene's own up vector stays. */
  setCamera(cam: { position: Vec3; target: Vec3 }): void {
    this.atFraming = false;
    this.camera.position.set(...cam.position);
    this.controls.target.set(...cam.target);
    // Near and far stay as the scene's framing set them; far grows if the camera was moved out beyond it.
    const dist = this.camera.position.distanceTo(this.controls.target);
    if (dist + this.sphere.radius > this.camera.far) {
      this.camera.far = (dist + this.sphere.radius) * 2;
      this.camera.updateProjectionMatrix();
    }
    this.controls.update();
    this.requestRender();
    for (const fn of this.cameraListeners) fn(false);
  }

  /**
   * While suspended (an embedded frame scrolled out of view, a hidden tab) no frame is drawn; a frame asked for
   * meanwhile is drawn once on resume.
   */
  setSuspended(suspended: boolean): void {
    if (this.suspended === suspended) return;
    this.suspended = suspended;
    this.held = false;
    // The renderer holds back frames already sent too (it may be behind the page by a frame or more).
    this.host.post({ kind: 'suspend', suspended });
    if (!suspended && this.frameWanted) {
      this.frameWanted = false;
      this.requestRender();
    }
  }

  /**
   * A frame is asked for and not drawn yet: not sent to the renderer, sent and not drawn, or the renderer has
   * more frames of its own to draw (uploads). Tests wait for it to clear before counting frames.
   */
  get renderPending(): boolean {
    // Suspended: nothing more is drawn once the renderer has said it holds frames back (frames sent before that
    // are drawn and counted first).
    if (this.suspended) return !this.held;
    return (
      this.frameRequested ||
      this.frameWanted ||
      this.streams.length > 0 ||
      this.status.seq < this.seq ||
      this.status.pending
    );
  }

  /** Frames the renderer drew so far (tests read it to prove that a still scene draws nothing). */
  get renderCount(): number {
    return this.status.count;
  }

  /** Asks for one frame; several requests before the next animation frame send one frame message. */
  requestRender(): void {
    if (this.suspended) {
      this.frameWanted = true;
      return;
    }
    if (this.frameRequested) return;
    this.frameRequested = true;
    requestAnimationFrame(() => {
      this.frameRequested = false;
      if (this.suspended) this.frameWanted = true;
      else this.flush(false);
    });
  }

  /**
   * Sends the renderer the camera and everything that changed since the last frame message, as one message; the
   * labels follow the camera here, on the page.
   */
  private flush(probe: boolean): void {
    this.objects.updateMatrixWorld();
    this.camera.updateMatrixWorld();
    this.send({
      type: 'camera',
      matrix: this.camera.matrixWorld.toArray(),
      projection: this.camera.projectionMatrix.toArray(),
    });
    const ops = this.mirror.diff();
    if (ops.length > 0) this.send({ type: 'mirror', ops }, transferablesOf(ops));
    const commands = this.queue;
    const transfer = this.transfers;
    this.queue = [];
    this.transfers = [];
    this.seq++;
    this.host.post({ kind: 'frame', seq: this.seq, commands, probe }, transfer);
    this.placeLabels();
  }

  /** True while GPU uploads are still being spread over frames (tests wait for the full picture). */
  get uploading(): boolean {
    return (
      this.streams.some((x) => x.slot === 'data' || x.slot === 'boxes') ||
      this.status.seq < this.dataSeq ||
      this.status.uploading
    );
  }

  /**
   * Resolves once the next frame is drawn and on screen: `render` = ms of that frame's draw in the renderer (GPU
   * buffers created and uploaded for new data, draw calls issued), `present` = ms from its end to the renderer's
   * next animation frame.
   */
  whenFramed(): Promise<{ render: number; present: number }> {
    return new Promise((resolve) => {
      if (this.suspended) {
        this.frameWanted = true;
        this.frameProbes.push({ seq: this.seq + 1, resolve });
        return;
      }
      this.frameRequested = false;
      this.flush(true);
      this.frameProbes.push({ seq: this.seq, resolve });
    });
  }

  /**
   * Draws the current state now and reads the drawing buffer back (tests): RGBA rows, bottom row first. Asynchronous:
   * the renderer may be in the worker.
   */
  readPixels(): Promise<{ width: number; height: number; data: Uint8Array }> {
    this.frameRequested = false;
    this.flush(false);
    const id = this.nextPixelId++;
    return new Promise((resolve) => {
      this.pixelRequests.set(id, resolve);
      this.host.post({ kind: 'read-pixels', id });
    });
  }

  private clear(): void {
    // What was still streaming belongs to the scene going away.
    this.streams = [];
    this.pickMesh?.geometry.dispose();
    this.pickMesh = null;
    this.data = null;
    this.boxSet = null;
    this.selection = null;
    this.wanted = [];
    this.heatmap = null;
    this.send({ type: 'clear' });
    this.setLabels([]);
    this.overlay.set([]);
    this.overlayBoxes = 0;
    this.ray.setRayVisible(false);
    this.ray.setSplitPlane(null);
  }

  dispose(): void {
    this.clear();
    this.resizeObserver.disconnect();
    this.streamTick.port1.close();
    this.controls.dispose();
    this.overlay.dispose();
    this.ray.dispose();
    this.host.dispose();
  }
}

const BOX_PATHS = ['boxes.bounds', 'boxes.nodeIds', 'boxes.depthStart', 'boxes.leafStart', 'boxes.isLeaf'];

/** The parts of a BoxSet the renderer draws from (not the topology, which only the page's tree view reads). */
function drawnPart(b: BoxSet): DrawnBoxSet {
  return { bounds: b.bounds, nodeIds: b.nodeIds, depthStart: b.depthStart, leafStart: b.leafStart, isLeaf: b.isLeaf };
}
