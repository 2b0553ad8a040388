/**
 * The three.js view: the lit mesh, its BVH boxes (batched), the highlight overlay, the ray layer, text labels pinned
 * to 3D points, and the cost heatmap. Renders on demand only: a frame is drawn when something changed (camera,
 * settings, data, a player step), never in a continuous loop. Pointer input is turned into intents (aim here, move
 * the origin there, hovering this box) for the app controller; the view keeps no app state of its own.
 */
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import type { BoxSet, MeshAttributes } from '../worker/protocol';
import { BoxLines, type BoxFilter, type InstanceRange } from './box-lines';
import { MeshUpload, UPLOAD_BYTES_PER_FRAME } from './mesh-upload';
import { OverlayBoxes, type OverlayBox } from './overlay-boxes';
import { BACKGROUND, MESH_COLOR } from './palette';
import { RayLayer, type Vec3 } from './ray-layer';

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

/** The lit mesh's material (also used to compile its shader program ahead of the first scene). */
function meshMaterial(): THREE.MeshStandardMaterial {
  return new THREE.MeshStandardMaterial({
    color: MESH_COLOR,
    roughness: 0.75,
    metalness: 0,
    side: THREE.DoubleSide,
    polygonOffset: true,
    polygonOffsetFactor: 1,
    polygonOffsetUnits: 1,
  });
}

const CLICK_SLOP_PX = 5;
/** Meshes with more bytes than this (positions, normals, indices) upload a slice per frame (mesh-upload.ts). */
const SPLIT_UPLOAD_BYTES = 4 * 1024 * 1024;
const HANDLE_GRAB_PX = 16;
/** A finger is less exact than a mouse: the origin dot can be grabbed from further away by touch. */
const HANDLE_GRAB_TOUCH_PX = 28;

export class SceneView {
  readonly renderer: THREE.WebGLRenderer;
  readonly ray = new RayLayer();
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1000);
  private readonly controls: OrbitControls;
  private readonly overlay = new OverlayBoxes();
  private overlayBoxes = 0;
  private readonly labelLayer: HTMLElement;
  private labels: { label: ViewLabel; el: HTMLElement }[] = [];
  private mesh: THREE.Mesh | null = null;
  /** The mesh on the CPU, for picking (the drawn geometry may live on the GPU only). */
  private pickMesh: THREE.Mesh | null = null;
  private upload: MeshUpload | null = null;
  private boxes: BoxLines | null = null;
  private boxSet: BoxSet | null = null;
  private sphere = new THREE.Sphere(new THREE.Vector3(), 1);
  private readonly heatScene = new THREE.Scene();
  private readonly heatCamera = new THREE.OrthographicCamera(-1, 1, 1, -1, 0, 1);
  private readonly heatQuad: THREE.Mesh;
  private heatTexture: THREE.DataTexture | null = null;
  private frameRequested = false;
  private suspended = false;
  private frameWanted = false;
  private warmed = false;
  private readonly resizeObserver: ResizeObserver;
  private intents: ViewIntents = {};
  private readonly cameraListeners = new Set<(moving: boolean) => void>();
  private readonly gestureListeners = new Set<() => void>();
  private framing: SceneData['camera'] | null = null;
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
  /** Frames drawn so far (tests read it to prove that a still scene draws nothing). */
  renderCount = 0;
  private sizeKey = '';
  private frameProbes: ((t: { render: number; present: number }) => void)[] = [];

  constructor(private readonly container: HTMLElement) {
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(BACKGROUND, 1);
    this.renderer.autoClear = false;
    const canvas = this.renderer.domElement;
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
    container.appendChild(canvas);
    this.labelLayer = document.createElement('div');
    this.labelLayer.className = 'view-labels';
    this.labelLayer.setAttribute('aria-hidden', 'true');
    container.appendChild(this.labelLayer);

    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x303040, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(1, 2, 1.5);
    this.camera.add(sun);
    this.scene.add(this.camera, this.overlay.group, this.ray.group);

    this.heatQuad = new THREE.Mesh(
      new THREE.PlaneGeometry(2, 2),
      new THREE.MeshBasicMaterial({ transparent: true, depthTest: false, depthWrite: false }),
    );
    this.heatQuad.visible = false;
    this.heatScene.add(this.heatQuad);

    // Registered before OrbitControls so a grab of the ray origin can switch the controls off first.
    canvas.addEventListener('pointerdown', (e) => this.pointerDown(e));
    canvas.addEventListener('pointermove', (e) => this.pointerMove(e));
    canvas.addEventListener('pointerup', (e) => this.pointerUp(e));
    canvas.addEventListener('pointerleave', () => this.setHovered(-1));
    canvas.addEventListener('keydown', (e) => this.keyDown(e));

    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.addEventListener('change', () => {
      this.requestRender();
      for (const fn of this.cameraListeners) fn(true);
    });
    this.controls.addEventListener('end', () => {
      for (const fn of this.cameraListeners) fn(false);
      for (const fn of this.gestureListeners) fn();
    });

    this.resizeObserver = new ResizeObserver(() => {
      this.resize();
      // After the first real resize, not before: the drawing buffer's reallocation waits for the GPU process, which
      // would otherwise be busy with the compiles (1.4 s of setSize in a profile at load 12).
      if (!this.warmed) {
        this.warmed = true;
        this.warmShaders();
      }
    });
    this.resizeObserver.observe(container);
    this.watchPixelRatio();
    this.resize();
  }

  /**
   * Starts compiling the shader programs of the first frames (the lit mesh, the box lines, the overlay, the ray
   * layer) at start-up, while the worker is still fetching and building. The GPU process compiles them in
   * the background; a program's first use (three.js reads its link status and uniform locations, in the first frame
   * that draws with it) waits for that compile to finish. Stand-ins with the same materials are compiled for the mesh
   * and the box lines; three.js keeps the programs, keyed by the material settings, for the real objects.
   * (Making the first uses earlier, one program per task before the scene arrives, was tried and measured: on the
   * loaded machine the compiles were not done by then, and the blocking moved before "Ready": docs/performance.md.)
   */
  private warmShaders(): void {
    const tri = new THREE.BufferGeometry();
    tri.setAttribute('position', new THREE.BufferAttribute(new Float32Array(9), 3));
    tri.setAttribute('normal', new THREE.BufferAttribute(new Float32Array(9), 3));
    tri.setIndex(new THREE.BufferAttribute(new Uint32Array([0, 1, 2]), 1));
    const material = meshMaterial();
    const mesh = new THREE.Mesh(tri, material);
    mesh.visible = false;
    const one = new Uint32Array([0, 1]);
    const lines = new BoxLines({
      bounds: new Float32Array(6),
      nodeIds: new Uint32Array(1),
      depthStart: one,
      leafStart: new Uint32Array([0]),
      isLeaf: new Uint8Array([1]),
    });
    this.scene.add(mesh, lines.object);
    // compile() prepares every object's material, shown or not: the ray layer and the overlay are in the scene.
    // (Not the heatmap quad: only the heatmap mode needs it, and the GPU process has enough to do before the first
    // frame.)
    this.renderer.compile(this.scene, this.camera);
    // Taken out of the scene but not disposed: three.js frees a program when the last material using it is
    // disposed, and these keep the programs alive for the scenes to come.
    this.scene.remove(mesh, lines.object);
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
    const attributes = data.attributes ?? null;
    const cpu = new THREE.BufferGeometry();
    cpu.setAttribute('position', new THREE.BufferAttribute(data.positions, 3));
    cpu.setIndex(new THREE.BufferAttribute(data.indices, 1));
    if (attributes) {
      // Derived in the worker: the main thread only uploads them.
      cpu.setAttribute('normal', new THREE.BufferAttribute(attributes.normals, 3));
      const { center, radius } = attributes.sphere;
      cpu.boundingSphere = new THREE.Sphere(new THREE.Vector3(...center), radius);
    } else {
      cpu.computeVertexNormals();
      cpu.computeBoundingSphere();
    }
    let geometry = cpu;
    const bytes = data.positions.byteLength * 2 + data.indices.byteLength;
    if (bytes > SPLIT_UPLOAD_BYTES) {
      // Big: the GPU copy is filled a slice per frame (render() drives it); picking reads the CPU copy.
      const normals = cpu.getAttribute('normal').array as Float32Array;
      this.upload = new MeshUpload(this.renderer, data.positions, normals, data.indices);
      geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', this.upload.position as unknown as THREE.BufferAttribute);
      geometry.setAttribute('normal', this.upload.normal as unknown as THREE.BufferAttribute);
      geometry.setIndex(this.upload.index as unknown as THREE.BufferAttribute);
      geometry.boundingSphere = cpu.boundingSphere!.clone();
      geometry.setDrawRange(0, 0);
    }
    const material = meshMaterial();
    this.mesh = new THREE.Mesh(geometry, material);
    this.pickMesh = geometry === cpu ? this.mesh : new THREE.Mesh(cpu, material);
    this.scene.add(this.mesh);
    this.boxSet = data.boxes;
    this.boxes = new BoxLines(data.boxes);
    this.scene.add(this.boxes.object);
    this.sphere = cpu.boundingSphere?.clone() ?? new THREE.Sphere();
    if (!(this.sphere.radius > 0)) this.sphere.radius = 1;
    this.ray.setMesh(data.positions, data.indices, this.sphere.radius);
    this.overlay.setDashScale(this.sphere.radius * 0.02);
    this.framing = data.camera;
    this.frame(data.camera);
    this.requestRender();
  }

  /**
   * Moves the mesh's vertices (a frame of a moving scene: same vertex count), keeping the camera; the normals follow.
   * Returns false (and changes nothing) when the count differs.
   */
  setPositions(positions: Float32Array): boolean {
    const g = this.mesh?.geometry;
    const attr = g?.getAttribute('position') as THREE.BufferAttribute | undefined;
    if (!g || !attr || attr.array.length !== positions.length) return false;
    (attr.array as Float32Array).set(positions);
    attr.needsUpdate = true;
    g.computeVertexNormals();
    this.requestRender();
    return true;
  }

  /** Replaces the tree's boxes (a rebuilt tree over the same mesh), keeping the mesh, camera and filter. */
  setBoxes(boxes: BoxSet): void {
    const filter = this.boxes?.getFilter();
    const dimmed = this.boxes ? this.boxes.isDimmed : false;
    const visible = this.boxes ? this.boxes.object.visible : true;
    if (this.boxes) {
      this.scene.remove(this.boxes.object);
      this.boxes.dispose();
    }
    this.boxSet = boxes;
    this.boxes = new BoxLines(boxes);
    if (filter) this.boxes.setFilter({ ...filter, only: null });
    this.boxes.setDimmed(dimmed);
    this.boxes.object.visible = visible;
    this.scene.add(this.boxes.object);
    this.requestRender();
  }

  /**
   * New bounds for the boxes on screen (a refitted tree: same nodes, same order), copied into the box buffers in
   * place and re-uploaded: no new geometry. Returns false (and changes nothing) when the box count differs.
   */
  updateBoxBounds(bounds: Float32Array): boolean {
    if (!this.boxes || !this.boxes.setBounds(bounds)) return false;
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
    return this.boxes ? this.boxes.maxDepth : -1;
  }

  setDepthRange(min: number, max: number): void {
    this.boxes?.setDepthRange(min, max);
    this.requestRender();
  }

  setBoxFilter(filter: BoxFilter): void {
    this.boxes?.setFilter(filter);
    this.requestRender();
  }

  setBoxesVisible(visible: boolean): void {
    if (this.boxes) this.boxes.object.visible = visible;
    this.requestRender();
  }

  setBoxesDimmed(dimmed: boolean): void {
    this.boxes?.setDimmed(dimmed);
    this.requestRender();
  }

  /** Shows or hides the scene's mesh (an effect that draws the scene its own way, e.g. as instanced meshes). */
  setMeshVisible(visible: boolean): void {
    if (this.mesh) this.mesh.visible = visible;
    this.requestRender();
  }

  setMeshOpacity(opacity: number): void {
    if (!this.mesh) return;
    const m = this.mesh.material as THREE.MeshStandardMaterial;
    m.transparent = opacity < 1;
    m.opacity = opacity;
    m.depthWrite = opacity >= 1;
    m.needsUpdate = true;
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

  /** Node ids of the boxes drawn now, and the instance ranges drawing them (tests). */
  drawnBoxes(): { nodes: number[]; ranges: InstanceRange[] } {
    return this.boxes
      ? { nodes: this.boxes.drawnNodeIds(), ranges: this.boxes.drawnRanges() }
      : { nodes: [], ranges: [] };
  }

  /** The tree's boxes as drawn now: shown at all, dimmed to one grey, and the depths with a box on screen. */
  boxesDrawn(): { visible: boolean; dimmed: boolean; depths: number[] } {
    const b = this.boxes;
    if (!b || !b.object.visible) return { visible: false, dimmed: false, depths: [] };
    const depths = [
      ...new Set(
        b
          .drawnRanges()
          .filter((r) => r.count > 0)
          .map((r) => r.depth),
      ),
    ].sort((x, y) => x - y);
    return { visible: depths.length > 0, dimmed: b.isDimmed, depths };
  }

  visibleBoxCount(): number {
    return this.boxes ? this.boxes.visibleCount() : 0;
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
    const mat = this.heatQuad.material as THREE.MeshBasicMaterial;
    if (this.heatTexture) {
      this.heatTexture.dispose();
      this.heatTexture = null;
    }
    if (image) {
      // DataTexture rows go bottom-up; the image is top-down, so flip while copying.
      const { width: w, height: h } = image;
      const flipped = new Uint8Array(w * h * 4);
      for (let y = 0; y < h; y++) flipped.set(image.rgba.subarray((h - 1 - y) * w * 4, (h - y) * w * 4), y * w * 4);
      const t = new THREE.DataTexture(flipped, w, h, THREE.RGBAFormat);
      t.colorSpace = THREE.SRGBColorSpace;
      t.magFilter = THREE.NearestFilter;
      t.minFilter = THREE.NearestFilter;
      t.needsUpdate = true;
      this.heatTexture = t;
      mat.map = t;
      mat.needsUpdate = true;
    }
    this.heatQuad.visible = image !== null;
    this.requestRender();
  }

  get heatmapShown(): boolean {
    return this.heatQuad.visible;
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
    const r = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    return this.raycaster.ray;
  }

  /** Screen position (CSS px relative to the view) of a 3D point; null when behind the camera. */
  project(p: Vec3): [number, number] | null {
    const v = new THREE.Vector3(...p).project(this.camera);
    if (v.z > 1) return null;
    // The size of the last frame drawn (the container may have been resized since; the next frame follows).
    const { x: width, y: height } = this.renderer.getSize(new THREE.Vector2());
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
    const boxes = this.boxes;
    const set = this.boxSet;
    if (!boxes || !set || !boxes.object.visible) return -1;
    const ray = this.pointerRay(clientX, clientY);
    const box = new THREE.Box3();
    const hit = new THREE.Vector3();
    let best = -1;
    let bestDepth = -1;
    let bestT = Infinity;
    // Only the levels drawn can be hit: the default range keeps this to the top few levels even on big trees.
    const [lo, hi] = boxes.levelSpan();
    for (let d = lo; d < hi; d++) {
      for (let b = set.depthStart[d]; b < set.depthStart[d + 1]; b++) {
        if (d < bestDepth || !boxes.isShown(b, d)) continue;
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
   * effect owns and disposes them.
   */
  addObject(...objects: THREE.Object3D[]): void {
    this.scene.add(...objects);
    this.requestRender();
  }

  removeObject(...objects: THREE.Object3D[]): void {
    this.scene.remove(...objects);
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
    const r = this.renderer.domElement.getBoundingClientRect();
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
      this.renderer.domElement.setPointerCapture(e.pointerId);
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
    for (const fn of this.cameraListeners) fn(false);
    for (const fn of this.gestureListeners) fn();
  }

  // ---- framing, sizing, drawing ----

  private frame(cam: SceneData['camera']): void {
    const sphere = this.sphere;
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
    // Resizing the drawing buffer reallocates it (hundreds of ms in software WebGL), even to the same size: only
    // a real change of size or density does it. The ResizeObserver also fires for layout changes that keep the size.
    const key = `${w}x${h}@${ratio}`;
    if (key === this.sizeKey) return;
    this.sizeKey = key;
    this.renderer.setPixelRatio(ratio);
    this.renderer.setSize(w, h, false);
    this.renderer.domElement.style.width = '100%';
    this.renderer.domElement.style.height = '100%';
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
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
    if (!suspended && this.frameWanted) {
      this.frameWanted = false;
      this.requestRender();
    }
  }

  /** Asks for one frame; several requests before the next animation frame draw once. */
  /** A frame is asked for and not drawn yet (tests wait for it before counting frames). */
  get renderPending(): boolean {
    return this.frameRequested || this.frameWanted;
  }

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
      else this.render();
    });
  }

  /**
   * Uploads the next slice of pending GPU data (box chunks first: the top levels are the coarse first picture, then
   * the mesh), at most UPLOAD_BYTES_PER_FRAME per frame. Returns true while more is left for later frames.
   */
  private feedGpu(): boolean {
    let more = false;
    let budget = UPLOAD_BYTES_PER_FRAME;
    if (this.boxes && this.boxes.object.visible) {
      more = this.boxes.pump(budget);
      if (more) budget = 0;
    }
    const up = this.upload;
    if (up && this.mesh) {
      if (!up.done && budget > 0) up.step(budget);
      // Drawn once complete: drawing a growing part of it every frame kept the GPU (software WebGL: the GPU
      // process) busy, and the next slice's upload then waited for it on the main thread. Until then the first
      // picture is the coarse one, the tree's top boxes.
      this.mesh.visible = up.done;
      this.mesh.geometry.setDrawRange(0, up.done ? Infinity : 0);
      if (up.done) this.upload = null;
      else more = true;
    }
    return more;
  }

  /** True while GPU uploads are still being spread over frames (tests wait for the full picture). */
  get uploading(): boolean {
    return this.upload !== null || (this.boxes !== null && this.boxes.pump(0, false));
  }

  /**
   * Resolves once the next frame is drawn and on screen: `render` = ms in that render call (GPU buffers created and
   * uploaded for new data, draw calls issued), `present` = ms from its end to the next animation frame.
   */
  whenFramed(): Promise<{ render: number; present: number }> {
    return new Promise((resolve) => {
      this.frameProbes.push(resolve);
      this.requestRender();
    });
  }

  /** Draws now (used by requestRender, and by tests that read pixels in the same task). */
  render(): void {
    const t0 = performance.now();
    if (this.feedGpu()) this.requestRender();
    this.renderer.clear();
    // Before the first scene there is nothing to draw; three.js would still make every visible (empty) layer's
    // program current, and that waits for its compile (warmShaders): up to seconds on a loaded machine.
    if (this.mesh) this.renderer.render(this.scene, this.camera);
    if (this.heatQuad.visible) this.renderer.render(this.heatScene, this.heatCamera);
    this.placeLabels();
    this.renderCount++;
    if (this.frameProbes.length > 0) {
      const probes = this.frameProbes;
      this.frameProbes = [];
      const t1 = performance.now();
      requestAnimationFrame(() => {
        const present = performance.now() - t1;
        for (const p of probes) p({ render: t1 - t0, present });
      });
    }
  }

  private clear(): void {
    if (this.mesh) {
      this.scene.remove(this.mesh);
      this.mesh.geometry.dispose();
      if (this.pickMesh && this.pickMesh !== this.mesh) this.pickMesh.geometry.dispose();
      (this.mesh.material as THREE.Material).dispose();
      this.mesh = null;
      this.pickMesh = null;
      this.upload?.dispose();
      this.upload = null;
    }
    if (this.boxes) {
      this.scene.remove(this.boxes.object);
      this.boxes.dispose();
      this.boxes = null;
    }
    this.boxSet = null;
    this.setHeatmap(null);
    this.setLabels([]);
    this.overlay.set([]);
    this.overlayBoxes = 0;
    this.ray.setRayVisible(false);
    this.ray.setSplitPlane(null);
  }

  dispose(): void {
    this.clear();
    this.resizeObserver.disconnect();
    this.controls.dispose();
    this.overlay.dispose();
    this.ray.dispose();
    this.renderer.dispose();
  }
}
