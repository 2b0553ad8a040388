/**
 * Mirrors plain three.js objects from the page into the renderer (which may run in a worker: render-core.ts), so
 * the effects, the ray layer and the overlay keep building and mutating ordinary three.js objects on the page.
 *
 * The page's MirrorSource watches a container's children (each child is one root). On every frame, diff() returns
 * the operations that bring the renderer's copy up to date: a new root is described in full (its tree, geometries,
 * materials and data textures, with typed-array copies that can be transferred); a root whose shape changed (children,
 * a geometry or material swapped, a material's `needsUpdate`) is described again; otherwise only what changed is sent:
 * local matrices, visibility, draw ranges, instance counts, a material's scalar settings and colours, and the arrays
 * of attributes whose `.version` moved (or that were added, replaced or removed). The renderer's MirrorSink applies
 * them. Both sides keep maps keyed by uuid per root; nothing is shared between roots, so a root's removal disposes
 * exactly its own GPU resources.
 *
 * Limits (the error names them): textures must be DataTextures (an image or canvas cannot cross to a worker
 * synchronously), attributes must not be interleaved. No DOM here; the sink side runs in a worker.
 */
import * as THREE from 'three';

type Arr = Float32Array | Uint32Array | Uint16Array | Uint8Array | Int32Array | Int16Array | Int8Array;

export interface AttrDesc {
  array: Arr;
  itemSize: number;
  normalized: boolean;
}

export interface GeomDesc {
  uuid: string;
  instanced: boolean;
  instanceCount: number;
  attributes: Record<string, AttrDesc>;
  index: AttrDesc | null;
  drawRange: [number, number];
  groups: { start: number; count: number; materialIndex?: number }[];
  sphere: [number, number, number, number] | null;
}

export interface TexDesc {
  uuid: string;
  data: Arr;
  width: number;
  height: number;
  format: number;
  type: number;
  colorSpace: string;
  magFilter: number;
  minFilter: number;
  generateMipmaps: boolean;
  flipY: boolean;
  wrapS: number;
  wrapT: number;
}

export interface MatDesc {
  uuid: string;
  /** Material.toJSON() (its textures by uuid, sent as TexDesc). */
  json: unknown;
}

export interface NodeDesc {
  uuid: string;
  type: 'Group' | 'Object3D' | 'Mesh' | 'InstancedMesh' | 'Line' | 'LineSegments' | 'LineLoop' | 'Points';
  name: string;
  matrix: number[];
  visible: boolean;
  renderOrder: number;
  frustumCulled: boolean;
  geometry?: string;
  material?: string | string[];
  count?: number;
  instanceMatrix?: Float32Array;
  instanceColor?: Float32Array;
  children: NodeDesc[];
}

export interface RootDesc {
  node: NodeDesc;
  geometries: GeomDesc[];
  materials: MatDesc[];
  textures: TexDesc[];
}

/** Scalar material settings followed every frame (anything else: set `needsUpdate`, and the material is resent). */
const MATERIAL_SCALARS = [
  'opacity',
  'transparent',
  'visible',
  'depthTest',
  'depthWrite',
  'side',
  'vertexColors',
  'wireframe',
  'alphaTest',
  'size',
  'sizeAttenuation',
  'dashSize',
  'gapSize',
  'scale',
  'linewidth',
  'roughness',
  'metalness',
  'polygonOffset',
  'polygonOffsetFactor',
  'polygonOffsetUnits',
] as const;
const MATERIAL_COLORS = ['color', 'emissive'] as const;

/** A scalar setting, or a colour as its linear r, g, b (the material's own working-space values, unrounded). */
type MatValue = number | boolean | [number, number, number];

function sameValue(a: MatValue | undefined, b: MatValue): boolean {
  if (Array.isArray(a) && Array.isArray(b)) return a[0] === b[0] && a[1] === b[1] && a[2] === b[2];
  return a === b;
}

export type MirrorOp =
  | { op: 'add'; root: RootDesc }
  | { op: 'remove'; root: string }
  | {
      op: 'node';
      root: string;
      uuid: string;
      matrix?: number[];
      visible?: boolean;
      renderOrder?: number;
      count?: number;
      instanceMatrix?: Float32Array;
      instanceColor?: Float32Array;
    }
  | {
      op: 'geometry';
      root: string;
      uuid: string;
      /** Attributes set (added or replaced), by name; null removes one. 'index' is the index. */
      attributes?: Record<string, AttrDesc | null>;
      drawRange?: [number, number];
      instanceCount?: number;
      sphere?: [number, number, number, number] | null;
    }
  | { op: 'material'; root: string; uuid: string; props: Record<string, MatValue> };

const MIRRORED_TYPES = new Set<NodeDesc['type']>([
  'Group',
  'Object3D',
  'Mesh',
  'InstancedMesh',
  'Line',
  'LineSegments',
  'LineLoop',
  'Points',
]);

// ---------- page side ----------

interface AttrTrack {
  attr: THREE.BufferAttribute;
  version: number;
}

interface GeomTrack {
  geometry: THREE.BufferGeometry;
  attrs: Map<string, AttrTrack>;
  drawRange: [number, number];
  instanceCount: number;
}

interface NodeTrack {
  object: THREE.Object3D;
  matrix: number[];
  visible: boolean;
  renderOrder: number;
  count: number;
  instanceMatrix: number;
  instanceColor: number;
}

interface MatTrack {
  material: THREE.Material;
  version: number;
  props: Record<string, MatValue>;
}

interface RootTrack {
  object: THREE.Object3D;
  shape: string;
  nodes: Map<string, NodeTrack>;
  geoms: Map<string, GeomTrack>;
  mats: Map<string, MatTrack>;
}

function copyArray(a: ArrayLike<number>): Arr {
  if (
    a instanceof Float32Array ||
    a instanceof Uint32Array ||
    a instanceof Uint16Array ||
    a instanceof Uint8Array ||
    a instanceof Int32Array ||
    a instanceof Int16Array ||
    a instanceof Int8Array
  ) {
    return a.slice();
  }
  return Float32Array.from(a);
}

function attrDesc(a: THREE.BufferAttribute, where: string): AttrDesc {
  if ((a as unknown as THREE.InterleavedBufferAttribute).isInterleavedBufferAttribute) {
    throw new Error(`object mirror: attribute ${where} is interleaved; the render worker takes plain attributes only`);
  }
  return { array: copyArray(a.array), itemSize: a.itemSize, normalized: a.normalized };
}

function materialsOf(o: THREE.Object3D): THREE.Material[] {
  const m = (o as THREE.Mesh).material;
  if (!m) return [];
  return Array.isArray(m) ? m : [m];
}

function nodeType(o: THREE.Object3D): NodeDesc['type'] {
  // InstancedMesh keeps Mesh's type string.
  if ((o as THREE.InstancedMesh).isInstancedMesh) return 'InstancedMesh';
  const t = o.type as NodeDesc['type'];
  if ((o as THREE.Scene).isScene) return 'Group';
  if (!MIRRORED_TYPES.has(t)) {
    throw new Error(
      `object mirror: "${o.name || o.uuid}" is a ${o.type}; the render worker draws Group, Mesh, InstancedMesh, Line, LineSegments, LineLoop and Points`,
    );
  }
  return t;
}

/** The tree's shape: what forces a full description again when it changes. */
function shapeOf(root: THREE.Object3D): string {
  const parts: string[] = [];
  root.traverse((o) => {
    const g = (o as THREE.Mesh).geometry as THREE.BufferGeometry | undefined;
    parts.push(
      o.uuid,
      o.type,
      g ? g.uuid : '-',
      materialsOf(o)
        .map((m) => `${m.uuid}:${m.version}`)
        .join(','),
      String(o.children.length),
    );
  });
  return parts.join('|');
}

function sphereOf(g: THREE.BufferGeometry): [number, number, number, number] | null {
  const s = g.boundingSphere;
  return s ? [s.center.x, s.center.y, s.center.z, s.radius] : null;
}

function localMatrix(o: THREE.Object3D): number[] {
  if (o.matrixAutoUpdate) o.updateMatrix();
  return o.matrix.elements.slice();
}

function materialProps(m: THREE.Material): Record<string, MatValue> {
  const out: Record<string, MatValue> = {};
  const rec = m as unknown as Record<string, unknown>;
  for (const k of MATERIAL_SCALARS) {
    const v = rec[k];
    if (typeof v === 'number' || typeof v === 'boolean') out[k] = v;
  }
  for (const k of MATERIAL_COLORS) {
    const c = rec[k];
    if (c instanceof THREE.Color) out[k] = [c.r, c.g, c.b];
  }
  return out;
}

function texDesc(t: THREE.Texture, where: string): TexDesc {
  const img = t.image as { data?: Arr; width?: number; height?: number } | null;
  if (!(t as THREE.DataTexture).isDataTexture || !img || !img.data) {
    throw new Error(
      `object mirror: texture of ${where} is not a DataTexture; the render worker cannot receive images or canvases`,
    );
  }
  return {
    uuid: t.uuid,
    data: copyArray(img.data),
    width: img.width ?? 0,
    height: img.height ?? 0,
    format: t.format,
    type: t.type,
    colorSpace: t.colorSpace,
    magFilter: t.magFilter,
    minFilter: t.minFilter,
    generateMipmaps: t.generateMipmaps,
    flipY: t.flipY,
    wrapS: t.wrapS,
    wrapT: t.wrapT,
  };
}

const TEXTURE_SLOTS = ['map', 'alphaMap', 'aoMap', 'emissiveMap', 'lightMap', 'bumpMap', 'normalMap'] as const;

function geomDesc(g: THREE.BufferGeometry, where: string): GeomDesc {
  const attributes: Record<string, AttrDesc> = {};
  for (const [name, a] of Object.entries(g.attributes)) {
    attributes[name] = attrDesc(a as THREE.BufferAttribute, `${where}.${name}`);
  }
  const ig = g as THREE.InstancedBufferGeometry;
  return {
    uuid: g.uuid,
    instanced: ig.isInstancedBufferGeometry === true,
    instanceCount: ig.isInstancedBufferGeometry ? ig.instanceCount : 0,
    attributes,
    index: g.index ? attrDesc(g.index, `${where}.index`) : null,
    drawRange: [g.drawRange.start, g.drawRange.count],
    groups: g.groups.map((x) => ({ ...x })),
    sphere: sphereOf(g),
  };
}

/**
 * Material.toJSON() without its textures, which are named by uuid only (they travel as TexDesc, typed arrays):
 * three.js would serialise their images as plain arrays (tens of ms for the ray layer's two 64 x 64 sprites).
 */
function materialJSON(mat: THREE.Material): Record<string, unknown> {
  const rec = mat as unknown as Record<string, THREE.Texture | null | undefined>;
  const held: [string, THREE.Texture][] = [];
  for (const slot of TEXTURE_SLOTS) {
    const t = rec[slot];
    if (t) {
      held.push([slot, t]);
      rec[slot] = null;
    }
  }
  try {
    const json = mat.toJSON() as unknown as Record<string, unknown>;
    for (const [slot, t] of held) json[slot] = t.uuid;
    return json;
  } finally {
    for (const [slot, t] of held) rec[slot] = t;
  }
}

/** Describes a root in full and starts tracking it. Throws (naming the object) what cannot be mirrored. */
function describe(root: THREE.Object3D): { desc: RootDesc; track: RootTrack } {
  const track: RootTrack = { object: root, shape: shapeOf(root), nodes: new Map(), geoms: new Map(), mats: new Map() };
  const geometries: GeomDesc[] = [];
  const materials: MatDesc[] = [];
  const textures: TexDesc[] = [];
  const seenTex = new Set<string>();
  const visit = (o: THREE.Object3D): NodeDesc => {
    const where = o.name || `${o.type} ${o.uuid}`;
    const desc: NodeDesc = {
      uuid: o.uuid,
      type: nodeType(o),
      name: o.name,
      matrix: localMatrix(o),
      visible: o.visible,
      renderOrder: o.renderOrder,
      frustumCulled: o.frustumCulled,
      children: [],
    };
    const nt: NodeTrack = {
      object: o,
      matrix: desc.matrix,
      visible: o.visible,
      renderOrder: o.renderOrder,
      count: 0,
      instanceMatrix: -1,
      instanceColor: -1,
    };
    const g = (o as THREE.Mesh).geometry as THREE.BufferGeometry | undefined;
    if (g) {
      desc.geometry = g.uuid;
      if (!track.geoms.has(g.uuid)) {
        const gd = geomDesc(g, where);
        geometries.push(gd);
        const attrs = new Map<string, AttrTrack>();
        for (const [name, a] of Object.entries(g.attributes)) {
          attrs.set(name, { attr: a as THREE.BufferAttribute, version: (a as THREE.BufferAttribute).version });
        }
        if (g.index) attrs.set('index', { attr: g.index, version: g.index.version });
        track.geoms.set(g.uuid, { geometry: g, attrs, drawRange: gd.drawRange, instanceCount: gd.instanceCount });
      }
    }
    const mats = materialsOf(o);
    if (mats.length > 0) {
      const m = (o as THREE.Mesh).material;
      desc.material = Array.isArray(m) ? mats.map((x) => x.uuid) : mats[0].uuid;
      for (const mat of mats) {
        if (track.mats.has(mat.uuid)) continue;
        const rec = mat as unknown as Record<string, THREE.Texture | null | undefined>;
        for (const slot of TEXTURE_SLOTS) {
          const t = rec[slot];
          if (t && !seenTex.has(t.uuid)) {
            seenTex.add(t.uuid);
            textures.push(texDesc(t, `${where} (${slot})`));
          }
        }
        const json = materialJSON(mat);
        materials.push({ uuid: mat.uuid, json });
        track.mats.set(mat.uuid, { material: mat, version: mat.version, props: materialProps(mat) });
      }
    }
    const im = o as THREE.InstancedMesh;
    if (im.isInstancedMesh) {
      desc.count = im.count;
      nt.count = im.count;
      desc.instanceMatrix = im.instanceMatrix.array.slice() as Float32Array;
      nt.instanceMatrix = im.instanceMatrix.version;
      if (im.instanceColor) {
        desc.instanceColor = im.instanceColor.array.slice() as Float32Array;
        nt.instanceColor = im.instanceColor.version;
      }
    }
    track.nodes.set(o.uuid, nt);
    desc.children = o.children.map(visit);
    return desc;
  };
  const node = visit(root);
  return { desc: { node, geometries, materials, textures }, track };
}

/** Throws, naming the object, when `object` cannot be mirrored (so the caller hears of it when adding it). */
export function assertMirrorable(object: THREE.Object3D): void {
  describe(object);
}

export class MirrorSource {
  private readonly roots = new Map<string, RootTrack>();

  /** @param container its children are the mirrored roots (added and removed on the page as usual). */
  constructor(private readonly container: THREE.Object3D) {}

  /** Everything that changed since the last call, in order; forget() makes the next call describe every root. */
  diff(): MirrorOp[] {
    const ops: MirrorOp[] = [];
    const present = new Set<string>();
    for (const root of this.container.children) {
      present.add(root.uuid);
      const track = this.roots.get(root.uuid);
      if (!track || track.object !== root || shapeOf(root) !== track.shape) {
        const d = describe(root);
        this.roots.set(root.uuid, d.track);
        ops.push({ op: 'add', root: d.desc });
        continue;
      }
      this.diffRoot(root.uuid, track, ops);
    }
    for (const id of [...this.roots.keys()]) {
      if (present.has(id)) continue;
      this.roots.delete(id);
      ops.push({ op: 'remove', root: id });
    }
    return ops;
  }

  /** The renderer lost its copies (a new renderer): every root is described again on the next diff(). */
  forget(): void {
    this.roots.clear();
  }

  private diffRoot(root: string, track: RootTrack, ops: MirrorOp[]): void {
    for (const [uuid, n] of track.nodes) {
      const o = n.object;
      const op: Extract<MirrorOp, { op: 'node' }> = { op: 'node', root, uuid };
      let changed = false;
      const m = localMatrix(o);
      if (m.some((v, i) => v !== n.matrix[i])) {
        op.matrix = m;
        n.matrix = m;
        changed = true;
      }
      if (o.visible !== n.visible) {
        op.visible = n.visible = o.visible;
        changed = true;
      }
      if (o.renderOrder !== n.renderOrder) {
        op.renderOrder = n.renderOrder = o.renderOrder;
        changed = true;
      }
      const im = o as THREE.InstancedMesh;
      if (im.isInstancedMesh) {
        if (im.count !== n.count) {
          op.count = n.count = im.count;
          changed = true;
        }
        if (im.instanceMatrix.version !== n.instanceMatrix) {
          op.instanceMatrix = im.instanceMatrix.array.slice() as Float32Array;
          n.instanceMatrix = im.instanceMatrix.version;
          changed = true;
        }
        if (im.instanceColor && im.instanceColor.version !== n.instanceColor) {
          op.instanceColor = im.instanceColor.array.slice() as Float32Array;
          n.instanceColor = im.instanceColor.version;
          changed = true;
        }
      }
      if (changed) ops.push(op);
    }
    for (const [uuid, g] of track.geoms) this.diffGeometry(root, uuid, g, ops);
    for (const [uuid, t] of track.mats) {
      const props = materialProps(t.material);
      const out: Record<string, MatValue> = {};
      let changed = false;
      for (const [k, v] of Object.entries(props)) {
        if (!sameValue(t.props[k], v)) {
          out[k] = v;
          changed = true;
        }
      }
      t.props = props;
      if (changed) ops.push({ op: 'material', root, uuid, props: out });
    }
  }

  private diffGeometry(root: string, uuid: string, t: GeomTrack, ops: MirrorOp[]): void {
    const g = t.geometry;
    const op: Extract<MirrorOp, { op: 'geometry' }> = { op: 'geometry', root, uuid };
    let changed = false;
    const now = new Map<string, THREE.BufferAttribute>();
    for (const [name, a] of Object.entries(g.attributes)) now.set(name, a as THREE.BufferAttribute);
    if (g.index) now.set('index', g.index);
    const attrs: Record<string, AttrDesc | null> = {};
    for (const [name, a] of now) {
      const prev = t.attrs.get(name);
      if (prev && prev.attr === a && prev.version === a.version) continue;
      attrs[name] = attrDesc(a, `${uuid}.${name}`);
      t.attrs.set(name, { attr: a, version: a.version });
      changed = true;
    }
    for (const name of [...t.attrs.keys()]) {
      if (now.has(name)) continue;
      attrs[name] = null;
      t.attrs.delete(name);
      changed = true;
    }
    if (changed) {
      op.attributes = attrs;
      // The page's bounds as they are now (null: the renderer works them out again from the new data).
      op.sphere = sphereOf(g);
    }
    if (g.drawRange.start !== t.drawRange[0] || g.drawRange.count !== t.drawRange[1]) {
      op.drawRange = t.drawRange = [g.drawRange.start, g.drawRange.count];
      changed = true;
    }
    const ig = g as THREE.InstancedBufferGeometry;
    if (ig.isInstancedBufferGeometry && ig.instanceCount !== t.instanceCount) {
      op.instanceCount = t.instanceCount = ig.instanceCount;
      changed = true;
    }
    if (changed) ops.push(op);
  }
}

/** The typed arrays in `ops` whose buffers can be transferred (all are copies made for the message). */
export function transferablesOf(ops: readonly MirrorOp[]): ArrayBuffer[] {
  const out = new Set<ArrayBuffer>();
  const add = (a: Arr | undefined | null) => {
    if (a && a.buffer instanceof ArrayBuffer) out.add(a.buffer);
  };
  for (const op of ops) {
    if (op.op === 'add') {
      for (const g of op.root.geometries) {
        for (const a of Object.values(g.attributes)) add(a.array);
        add(g.index?.array);
      }
      for (const t of op.root.textures) add(t.data);
      const walk = (n: NodeDesc) => {
        add(n.instanceMatrix);
        add(n.instanceColor);
        n.children.forEach(walk);
      };
      walk(op.root.node);
    } else if (op.op === 'geometry' && op.attributes) {
      for (const a of Object.values(op.attributes)) add(a?.array);
    } else if (op.op === 'node') {
      add(op.instanceMatrix);
      add(op.instanceColor);
    }
  }
  return [...out];
}

// ---------- renderer side ----------

interface SinkRoot {
  object: THREE.Object3D;
  nodes: Map<string, THREE.Object3D>;
  geoms: Map<string, THREE.BufferGeometry>;
  mats: Map<string, THREE.Material>;
  textures: THREE.Texture[];
}

function makeAttr(d: AttrDesc): THREE.BufferAttribute {
  return new THREE.BufferAttribute(d.array, d.itemSize, d.normalized);
}

function makeGeometry(d: GeomDesc): THREE.BufferGeometry {
  const g = d.instanced ? new THREE.InstancedBufferGeometry() : new THREE.BufferGeometry();
  for (const [name, a] of Object.entries(d.attributes)) g.setAttribute(name, makeAttr(a));
  if (d.index) g.setIndex(makeAttr(d.index));
  g.setDrawRange(d.drawRange[0], d.drawRange[1]);
  for (const x of d.groups) g.addGroup(x.start, x.count, x.materialIndex);
  if (d.instanced) (g as THREE.InstancedBufferGeometry).instanceCount = d.instanceCount;
  setSphere(g, d.sphere);
  return g;
}

function setSphere(g: THREE.BufferGeometry, s: [number, number, number, number] | null): void {
  g.boundingSphere = s ? new THREE.Sphere(new THREE.Vector3(s[0], s[1], s[2]), s[3]) : null;
}

function makeTexture(d: TexDesc): THREE.DataTexture {
  const t = new THREE.DataTexture(
    d.data,
    d.width,
    d.height,
    d.format as THREE.PixelFormat,
    d.type as THREE.TextureDataType,
  );
  t.colorSpace = d.colorSpace as THREE.ColorSpace;
  t.magFilter = d.magFilter as THREE.MagnificationTextureFilter;
  t.minFilter = d.minFilter as THREE.MinificationTextureFilter;
  t.generateMipmaps = d.generateMipmaps;
  t.flipY = d.flipY;
  t.wrapS = d.wrapS as THREE.Wrapping;
  t.wrapT = d.wrapT as THREE.Wrapping;
  t.needsUpdate = true;
  return t;
}

const ONE_MATERIAL_KINDS: Record<
  'Line' | 'LineSegments' | 'LineLoop' | 'Points',
  new (g?: THREE.BufferGeometry, m?: THREE.Material) => THREE.Object3D
> = {
  Line: THREE.Line,
  LineSegments: THREE.LineSegments,
  LineLoop: THREE.LineLoop,
  Points: THREE.Points,
};

function makeObject(d: NodeDesc, r: SinkRoot): THREE.Object3D {
  const geometry = d.geometry ? r.geoms.get(d.geometry) : undefined;
  const mat = d.material;
  const material = Array.isArray(mat) ? mat.map((u) => r.mats.get(u)!) : mat ? r.mats.get(mat) : undefined;
  let o: THREE.Object3D;
  switch (d.type) {
    case 'Mesh':
      o = new THREE.Mesh(geometry, material);
      break;
    case 'InstancedMesh': {
      const im = new THREE.InstancedMesh(geometry, material, d.count ?? 0);
      if (d.instanceMatrix) im.instanceMatrix = new THREE.InstancedBufferAttribute(d.instanceMatrix, 16);
      if (d.instanceColor) im.instanceColor = new THREE.InstancedBufferAttribute(d.instanceColor, 3);
      im.count = d.count ?? 0;
      o = im;
      break;
    }
    case 'Line':
    case 'LineSegments':
    case 'LineLoop':
    case 'Points':
      o = new ONE_MATERIAL_KINDS[d.type](geometry, material as THREE.Material);
      break;
    default:
      o = new THREE.Group();
  }
  o.uuid = d.uuid;
  o.name = d.name;
  o.matrixAutoUpdate = false;
  o.matrix.fromArray(d.matrix);
  o.matrixWorldNeedsUpdate = true;
  o.visible = d.visible;
  o.renderOrder = d.renderOrder;
  o.frustumCulled = d.frustumCulled;
  r.nodes.set(d.uuid, o);
  for (const c of d.children) o.add(makeObject(c, r));
  return o;
}

export class MirrorSink {
  private readonly roots = new Map<string, SinkRoot>();

  /** @param parent the renderer's object the mirrored roots are added to, in the page's order. */
  constructor(private readonly parent: THREE.Object3D) {}

  apply(ops: readonly MirrorOp[]): void {
    for (const op of ops) {
      if (op.op === 'add') this.add(op.root);
      else if (op.op === 'remove') this.remove(op.root);
      else this.update(op);
    }
  }

  /** The mirrored root with this uuid (tests compare it with the page's). */
  root(uuid: string): THREE.Object3D | undefined {
    return this.roots.get(uuid)?.object;
  }

  get size(): number {
    return this.roots.size;
  }

  private add(d: RootDesc): void {
    this.remove(d.node.uuid);
    const r: SinkRoot = {
      object: new THREE.Group(),
      nodes: new Map(),
      geoms: new Map(),
      mats: new Map(),
      textures: [],
    };
    const textures: Record<string, THREE.Texture> = {};
    for (const t of d.textures) {
      const tex = makeTexture(t);
      textures[t.uuid] = tex;
      r.textures.push(tex);
    }
    const loader = new THREE.MaterialLoader();
    loader.setTextures(textures);
    for (const m of d.materials) {
      const mat = loader.parse(m.json as object);
      r.mats.set(m.uuid, mat);
    }
    for (const g of d.geometries) r.geoms.set(g.uuid, makeGeometry(g));
    r.object = makeObject(d.node, r);
    this.roots.set(d.node.uuid, r);
    this.parent.add(r.object);
  }

  private remove(uuid: string): void {
    const r = this.roots.get(uuid);
    if (!r) return;
    this.roots.delete(uuid);
    this.parent.remove(r.object);
    for (const g of r.geoms.values()) g.dispose();
    for (const m of r.mats.values()) m.dispose();
    for (const t of r.textures) t.dispose();
    for (const o of r.nodes.values())
      if ((o as THREE.InstancedMesh).isInstancedMesh) (o as THREE.InstancedMesh).dispose();
  }

  private update(op: Exclude<MirrorOp, { op: 'add' } | { op: 'remove' }>): void {
    const r = this.roots.get(op.root);
    if (!r) return;
    if (op.op === 'node') {
      const o = r.nodes.get(op.uuid);
      if (!o) return;
      if (op.matrix) {
        o.matrix.fromArray(op.matrix);
        o.matrixWorldNeedsUpdate = true;
      }
      if (op.visible !== undefined) o.visible = op.visible;
      if (op.renderOrder !== undefined) o.renderOrder = op.renderOrder;
      const im = o as THREE.InstancedMesh;
      if (im.isInstancedMesh) {
        if (op.count !== undefined) im.count = op.count;
        if (op.instanceMatrix) {
          if (op.instanceMatrix.length === im.instanceMatrix.array.length) {
            im.instanceMatrix.array.set(op.instanceMatrix);
            im.instanceMatrix.needsUpdate = true;
          } else im.instanceMatrix = new THREE.InstancedBufferAttribute(op.instanceMatrix, 16);
        }
        if (op.instanceColor) {
          if (im.instanceColor && op.instanceColor.length === im.instanceColor.array.length) {
            im.instanceColor.array.set(op.instanceColor);
            im.instanceColor.needsUpdate = true;
          } else im.instanceColor = new THREE.InstancedBufferAttribute(op.instanceColor, 3);
        }
        // The instances moved: their bounds are worked out again when culling needs them.
        if (op.instanceMatrix || op.count !== undefined) im.boundingSphere = null;
      }
    } else if (op.op === 'geometry') {
      const g = r.geoms.get(op.uuid);
      if (!g) return;
      if (op.attributes) {
        for (const [name, a] of Object.entries(op.attributes)) {
          const cur = (name === 'index' ? g.index : g.getAttribute(name)) as THREE.BufferAttribute | null;
          if (a === null) {
            if (name === 'index') g.setIndex(null);
            else g.deleteAttribute(name);
          } else if (cur && cur.array.length === a.array.length && cur.itemSize === a.itemSize) {
            // Same size: the GPU buffer is updated in place.
            (cur.array as Arr).set(a.array);
            cur.needsUpdate = true;
          } else if (name === 'index') g.setIndex(makeAttr(a));
          else g.setAttribute(name, makeAttr(a));
        }
      }
      if (op.sphere !== undefined) setSphere(g, op.sphere);
      if (op.drawRange) g.setDrawRange(op.drawRange[0], op.drawRange[1]);
      if (op.instanceCount !== undefined) (g as THREE.InstancedBufferGeometry).instanceCount = op.instanceCount;
    } else {
      const m = r.mats.get(op.uuid);
      if (!m) return;
      const rec = m as unknown as Record<string, unknown>;
      for (const [k, v] of Object.entries(op.props)) {
        if (Array.isArray(v)) (rec[k] as THREE.Color).setRGB(v[0], v[1], v[2]);
        else rec[k] = v;
      }
      // transparent, vertexColors, side and the like change the program.
      if ('transparent' in op.props || 'vertexColors' in op.props || 'alphaTest' in op.props || 'side' in op.props)
        m.needsUpdate = true;
    }
  }
}
