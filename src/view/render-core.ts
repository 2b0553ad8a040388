/**
 * The renderer side of the 3D view: the WebGLRenderer, its scene (lit mesh, instanced box lines, the mirrored
 * page objects: overlay, ray layer, effects), split GPU uploads and the heatmap quad. It draws what RenderCommands
 * say, to a canvas it is handed: an OffscreenCanvas in the render worker (render-worker.ts; the page's main thread
 * then never waits for the GPU process: docs/performance.md), or the page's canvas in the fallback (render-host.ts).
 * One code path for both hosts, so nothing here touches the DOM. The page side is SceneView (scene-view.ts).
 */
import * as THREE from 'three';
import { BoxLines } from './box-lines';
import { MeshUpload, UPLOAD_BYTES_PER_FRAME } from './mesh-upload';
import { MirrorSink } from './object-mirror';
import { BACKGROUND, MESH_COLOR } from './palette';
import type { FromRenderer, RenderCommand, StreamedArray, ToRenderer } from './render-protocol';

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

/** Meshes with more bytes than this (positions, normals, indices) upload a slice per frame (mesh-upload.ts). */
const SPLIT_UPLOAD_BYTES = 4 * 1024 * 1024;

export class RenderCore {
  readonly renderer: THREE.WebGLRenderer;
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1000);
  private readonly mirrored = new THREE.Group();
  readonly mirror = new MirrorSink(this.mirrored);
  private mesh: THREE.Mesh | null = null;
  private upload: MeshUpload | null = null;
  private boxes: BoxLines | null = null;
  private readonly heatScene = new THREE.Scene();
  private readonly heatCamera = new THREE.OrthographicCamera(-1, 1, 1, -1, 0, 1);
  private readonly heatQuad: THREE.Mesh;
  private heatTexture: THREE.DataTexture | null = null;
  private sized = false;
  private sizeKey = '';

  constructor(canvas: HTMLCanvasElement | OffscreenCanvas) {
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setClearColor(BACKGROUND, 1);
    this.renderer.autoClear = false;
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x303040, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(1, 2, 1.5);
    this.camera.add(sun);
    // The page's camera drives this one: its matrices arrive with every frame.
    this.camera.matrixAutoUpdate = false;
    this.scene.add(this.camera, this.mirrored);

    this.heatQuad = new THREE.Mesh(
      new THREE.PlaneGeometry(2, 2),
      new THREE.MeshBasicMaterial({ transparent: true, depthTest: false, depthWrite: false }),
    );
    this.heatQuad.visible = false;
    this.heatScene.add(this.heatQuad);
  }

  /** The GPU's name as WebGL reports it (SwiftShader: software), for the page's diagnostics. */
  gpuName(): string {
    const gl = this.renderer.getContext();
    const ext = gl.getExtension('WEBGL_debug_renderer_info');
    return String(ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER));
  }

  apply(c: RenderCommand): void {
    switch (c.type) {
      case 'size':
        this.resize(c.width, c.height, c.ratio);
        break;
      case 'camera':
        this.camera.matrix.fromArray(c.matrix);
        this.camera.matrixWorldNeedsUpdate = true;
        this.camera.projectionMatrix.fromArray(c.projection);
        this.camera.projectionMatrixInverse.copy(this.camera.projectionMatrix).invert();
        break;
      case 'data':
        this.setData(c);
        break;
      case 'positions':
        this.setPositions(c.positions);
        break;
      case 'boxes':
        this.setBoxes(c.boxes);
        break;
      case 'box-bounds':
        this.boxes?.setBounds(c.bounds);
        break;
      case 'box-filter':
        this.boxes?.setFilter(c.filter);
        break;
      case 'boxes-visible':
        if (this.boxes) this.boxes.object.visible = c.visible;
        break;
      case 'boxes-dimmed':
        this.boxes?.setDimmed(c.dimmed);
        break;
      case 'mesh-visible':
        if (this.mesh) this.mesh.userData.wanted = c.visible;
        this.showMesh();
        break;
      case 'mesh-opacity':
        this.setMeshOpacity(c.opacity);
        break;
      case 'heatmap':
        this.setHeatmap(c.image);
        break;
      case 'clear':
        this.clear();
        break;
      case 'mirror':
        this.mirror.apply(c.ops);
        break;
    }
  }

  private resize(w: number, h: number, ratio: number): void {
    // Resizing the drawing buffer reallocates it (hundreds of ms in software WebGL), even to the same size.
    const key = `${w}x${h}@${ratio}`;
    if (key === this.sizeKey) return;
    this.sizeKey = key;
    this.renderer.setPixelRatio(ratio);
    this.renderer.setSize(w, h, false);
    if (!this.sized) {
      this.sized = true;
      // After the first real resize, not before: the drawing buffer's allocation waits for the GPU process, which
      // would otherwise be busy with the compiles.
      this.warmShaders();
    }
  }

  /**
   * Starts compiling the shader programs of the first frames (the lit mesh, the box lines, the mirrored overlay and
   * ray layer once they are here) while the BVH worker is still fetching and building. Stand-ins with the same
   * materials are compiled for the mesh and the box lines; three.js keeps the programs, keyed by the material
   * settings, for the real objects (docs/performance.md: what a program's first use costs in software WebGL).
   */
  private warmShaders(): void {
    const tri = new THREE.BufferGeometry();
    tri.setAttribute('position', new THREE.BufferAttribute(new Float32Array(9), 3));
    tri.setAttribute('normal', new THREE.BufferAttribute(new Float32Array(9), 3));
    tri.setIndex(new THREE.BufferAttribute(new Uint32Array([0, 1, 2]), 1));
    const mesh = new THREE.Mesh(tri, meshMaterial());
    mesh.visible = false;
    const lines = new BoxLines({
      bounds: new Float32Array(6),
      nodeIds: new Uint32Array(1),
      depthStart: new Uint32Array([0, 1]),
      leafStart: new Uint32Array([0]),
      isLeaf: new Uint8Array([1]),
    });
    this.scene.add(mesh, lines.object);
    this.renderer.compile(this.scene, this.camera);
    // Taken out of the scene but not disposed: disposing the last material of a program frees the program.
    this.scene.remove(mesh, lines.object);
  }

  private setData(d: Extract<RenderCommand, { type: 'data' }>): void {
    this.clearMesh();
    const cpu = new THREE.BufferGeometry();
    cpu.setAttribute('position', new THREE.BufferAttribute(d.positions, 3));
    cpu.setIndex(new THREE.BufferAttribute(d.indices, 1));
    if (d.normals) cpu.setAttribute('normal', new THREE.BufferAttribute(d.normals, 3));
    else cpu.computeVertexNormals();
    const [x, y, z, r] = d.sphere;
    cpu.boundingSphere = new THREE.Sphere(new THREE.Vector3(x, y, z), r);
    let geometry = cpu;
    const bytes = d.positions.byteLength * 2 + d.indices.byteLength;
    if (bytes > SPLIT_UPLOAD_BYTES) {
      // Big: the GPU copy is filled a slice per frame (draw() drives it).
      const normals = cpu.getAttribute('normal').array as Float32Array;
      this.upload = new MeshUpload(this.renderer, d.positions, normals, d.indices);
      geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', this.upload.position as unknown as THREE.BufferAttribute);
      geometry.setAttribute('normal', this.upload.normal as unknown as THREE.BufferAttribute);
      geometry.setIndex(this.upload.index as unknown as THREE.BufferAttribute);
      geometry.boundingSphere = cpu.boundingSphere.clone();
      geometry.setDrawRange(0, 0);
    }
    this.mesh = new THREE.Mesh(geometry, meshMaterial());
    this.mesh.userData.wanted = true;
    this.scene.add(this.mesh);
    this.setBoxes(d.boxes);
  }

  private setPositions(positions: Float32Array): void {
    const g = this.mesh?.geometry;
    const attr = g?.getAttribute('position') as THREE.BufferAttribute | undefined;
    if (!g || !attr || !attr.array || attr.array.length !== positions.length) return;
    (attr.array as Float32Array).set(positions);
    attr.needsUpdate = true;
    g.computeVertexNormals();
  }

  private setBoxes(boxes: Extract<RenderCommand, { type: 'boxes' }>['boxes']): void {
    const filter = this.boxes?.getFilter();
    const dimmed = this.boxes ? this.boxes.isDimmed : false;
    const visible = this.boxes ? this.boxes.object.visible : true;
    if (this.boxes) {
      this.scene.remove(this.boxes.object);
      this.boxes.dispose();
    }
    this.boxes = new BoxLines(boxes);
    if (filter) this.boxes.setFilter({ ...filter, only: null });
    this.boxes.setDimmed(dimmed);
    this.boxes.object.visible = visible;
    this.scene.add(this.boxes.object);
  }

  private setMeshOpacity(opacity: number): void {
    if (!this.mesh) return;
    const m = this.mesh.material as THREE.MeshStandardMaterial;
    m.transparent = opacity < 1;
    m.opacity = opacity;
    m.depthWrite = opacity >= 1;
    m.needsUpdate = true;
  }

  /** Shown when the page wants it and its split upload (if any) is complete. */
  private showMesh(): void {
    if (this.mesh) this.mesh.visible = this.mesh.userData.wanted !== false && this.upload === null;
  }

  private setHeatmap(image: { width: number; height: number; rgba: Uint8ClampedArray } | null): void {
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
      // Drawn once complete: drawing a growing part of it every frame kept the GPU busy, and the next slice's
      // upload then waited for it. Until then the first picture is the coarse one, the tree's top boxes.
      this.mesh.geometry.setDrawRange(0, up.done ? Infinity : 0);
      if (up.done) this.upload = null;
      else more = true;
      this.showMesh();
    }
    return more;
  }

  /** True while GPU uploads are still being spread over frames. */
  get uploading(): boolean {
    return this.upload !== null || (this.boxes !== null && this.boxes.pump(0, false));
  }

  /** Draws one frame; returns true when more frames are needed (uploads continue). */
  draw(): boolean {
    const more = this.feedGpu();
    this.renderer.clear();
    // Before the first scene there is nothing to draw; three.js would still make every visible (empty) layer's
    // program current, and that waits for its compile (warmShaders).
    if (this.mesh) this.renderer.render(this.scene, this.camera);
    if (this.heatQuad.visible) this.renderer.render(this.heatScene, this.heatCamera);
    return more;
  }

  ranges(): ReturnType<BoxLines['drawnRanges']> {
    return this.boxes ? this.boxes.drawnRanges() : [];
  }

  /** The drawing buffer as it is now (preserveDrawingBuffer keeps the last frame): RGBA rows, bottom row first. */
  readPixels(): { width: number; height: number; data: Uint8Array } {
    const gl = this.renderer.getContext();
    const width = gl.drawingBufferWidth;
    const height = gl.drawingBufferHeight;
    const data = new Uint8Array(width * height * 4);
    gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, data);
    return { width, height, data };
  }

  private clearMesh(): void {
    if (this.mesh) {
      this.scene.remove(this.mesh);
      this.mesh.geometry.dispose();
      (this.mesh.material as THREE.Material).dispose();
      this.mesh = null;
      this.upload?.dispose();
      this.upload = null;
    }
  }

  private clear(): void {
    this.clearMesh();
    if (this.boxes) {
      this.scene.remove(this.boxes.object);
      this.boxes.dispose();
      this.boxes = null;
    }
    this.setHeatmap(null);
  }

  dispose(): void {
    this.clear();
    this.renderer.dispose();
  }
}

type Send = (msg: FromRenderer, transfer?: Transferable[]) => void;

const nextFrame: (cb: () => void) => void =
  typeof requestAnimationFrame === 'function' ? (cb) => requestAnimationFrame(cb) : (cb) => setTimeout(cb, 16);

/**
 * The renderer's frame loop, the same on both hosts: frame messages are applied as they come and drawn at the next
 * animation frame (several messages before it draw once); every frame drawn is reported, so the page knows what is
 * on screen (its render count, the boxes drawn, uploads still to come).
 */
export class RenderLoop {
  private core: RenderCore | null = null;
  private scheduled = false;
  private seq = 0;
  private count = 0;
  private probeSeq = -1;
  private suspended = false;
  /** A frame was due while suspended: drawn on resume. */
  private deferred = false;
  /** Arrays being assembled from chunks, per stream id and path. */
  private readonly streams = new Map<number, Map<string, StreamedArray>>();

  constructor(
    private readonly send: Send,
    private readonly makeCore: (canvas?: OffscreenCanvas) => RenderCore,
  ) {}

  handle(msg: ToRenderer): void {
    try {
      if (msg.kind === 'init') {
        this.core = this.makeCore(msg.canvas);
        this.send({ kind: 'ready', gpu: this.core.gpuName() });
        return;
      }
      if (msg.kind === 'suspend') {
        this.suspended = msg.suspended;
        if (this.suspended) this.send({ kind: 'held', count: this.count });
        if (!this.suspended && this.deferred) {
          this.deferred = false;
          this.schedule();
        }
        return;
      }
      if (msg.kind === 'chunk') {
        this.chunk(msg);
        return;
      }
      const core = this.ensureCore();
      if (msg.kind === 'frame') {
        for (const c of msg.commands) core.apply(c.stream === undefined ? c : this.assemble(c, c.stream));
        this.seq = msg.seq;
        if (msg.probe) this.probeSeq = msg.seq;
        this.schedule();
      } else {
        // Drawn now, so the pixels are those of the state the page has sent (the frame messages before this one).
        this.drawFrame();
        const px = core.readPixels();
        this.send({ kind: 'pixels', id: msg.id, ...px }, [px.data.buffer]);
      }
    } catch (e) {
      this.send({ kind: 'failed', message: e instanceof Error ? e.message : String(e) });
    }
  }

  private chunk(msg: Extract<ToRenderer, { kind: 'chunk' }>): void {
    let arrays = this.streams.get(msg.stream);
    if (!arrays) this.streams.set(msg.stream, (arrays = new Map()));
    let a = arrays.get(msg.path);
    if (!a) {
      const Ctor = msg.data.constructor as new (n: number) => StreamedArray;
      arrays.set(msg.path, (a = new Ctor(msg.length)));
    }
    a.set(msg.data, msg.offset);
  }

  /** The command with its streamed arrays put back; streams before this one were abandoned by the page. */
  private assemble(c: RenderCommand, stream: number): RenderCommand {
    const arrays = this.streams.get(stream) ?? new Map<string, StreamedArray>();
    for (const id of [...this.streams.keys()]) if (id <= stream) this.streams.delete(id);
    const out = { ...c } as Record<string, unknown>;
    for (const [path, a] of arrays) {
      const [head, tail] = path.split('.');
      if (tail === undefined) out[head] = a;
      else out[head] = { ...(out[head] as object), [tail]: a };
    }
    return out as RenderCommand;
  }

  private ensureCore(): RenderCore {
    if (!this.core) {
      this.core = this.makeCore();
      this.send({ kind: 'ready', gpu: this.core.gpuName() });
    }
    return this.core;
  }

  private schedule(): void {
    if (this.suspended) {
      this.deferred = true;
      return;
    }
    if (this.scheduled) return;
    this.scheduled = true;
    nextFrame(() => {
      this.scheduled = false;
      if (this.suspended) {
        this.deferred = true;
        return;
      }
      try {
        this.drawFrame();
      } catch (e) {
        this.send({ kind: 'failed', message: e instanceof Error ? e.message : String(e) });
      }
    });
  }

  private drawFrame(): void {
    const core = this.ensureCore();
    const t0 = performance.now();
    const more = core.draw();
    const t1 = performance.now();
    this.count++;
    if (more) this.schedule();
    const seq = this.seq;
    this.send({
      kind: 'framed',
      seq,
      count: this.count,
      renderMs: t1 - t0,
      ranges: core.ranges(),
      uploading: core.uploading,
      pending: this.scheduled || this.deferred,
    });
    if (this.probeSeq >= 0 && this.probeSeq <= seq) {
      this.probeSeq = -1;
      nextFrame(() => this.send({ kind: 'presented', seq, renderMs: t1 - t0, present: performance.now() - t1 }));
    }
  }
}
