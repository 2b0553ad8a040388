/**
 * glTF 2.0 files (.glb binary container and .gltf JSON with embedded data: buffers) through
 * three.js's GLTFLoader, keeping geometry only.
 *
 * Before the loader runs, the JSON is sanitized: images, textures, samplers, materials, skins and
 * animations are dropped (a BVH needs positions only, and decoding images needs a DOM), and
 * external buffer URIs are refused (we have one file and must never touch the network). Mesh nodes
 * are merged in scene-graph order with their world transforms (and per-instance matrices for
 * EXT_mesh_gpu_instancing).
 */
import { type InstancedMesh, Matrix4, type Mesh as ThreeMesh, type Object3D } from 'three';
import type { Mesh } from '../core/types';
import { MeshFileError, describeThrown } from './errors';
import { type GeometryPart, checkMesh, mergeGeometryParts } from './geometry';
import { withQuietConsoleAsync } from './quiet';

const GLB_MAGIC = 0x46546c67; // 'glTF'
const CHUNK_JSON = 0x4e4f534a;
const CHUNK_BIN = 0x004e4942;
const LOADER_TIMEOUT_MS = 120_000;
const MAX_ZERO_ACCESSOR_BYTES = 1 << 28;
/** Extensions that only affect appearance (dropped with the materials) or need no support code (quantization). */
const DROPPABLE_EXTENSION =
  /^(KHR_materials_|KHR_texture_|EXT_texture_|KHR_lights_punctual$|MSFT_texture_dds$|KHR_mesh_quantization$)/;

interface GlbParts {
  json: string;
  bin: Uint8Array | null;
}

function splitGlb(fileName: string, bytes: Uint8Array): GlbParts {
  if (bytes.length < 20)
    throw new MeshFileError(
      fileName,
      'truncated',
      `GLB file is ${bytes.length} bytes, shorter than its 20-byte headers`,
    );
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (view.getUint32(0, true) !== GLB_MAGIC)
    throw new MeshFileError(fileName, 'bad-header', 'GLB file does not start with "glTF"');
  const version = view.getUint32(4, true);
  if (version !== 2)
    throw new MeshFileError(fileName, 'unsupported', `GLB container version ${version} (only glTF 2.0 is supported)`);
  const length = view.getUint32(8, true);
  if (length > bytes.length) {
    throw new MeshFileError(
      fileName,
      'truncated',
      `truncated GLB: header says ${length} bytes, the file has ${bytes.length}`,
      {
        byteOffset: bytes.length,
      },
    );
  }
  let at = 12;
  let json: string | null = null;
  let bin: Uint8Array | null = null;
  while (at + 8 <= length) {
    const chunkLength = view.getUint32(at, true);
    const type = view.getUint32(at + 4, true);
    if (at + 8 + chunkLength > length) {
      throw new MeshFileError(fileName, 'truncated', `truncated GLB: chunk at byte ${at} needs ${chunkLength} bytes`, {
        byteOffset: at,
      });
    }
    const data = bytes.subarray(at + 8, at + 8 + chunkLength);
    if (type === CHUNK_JSON && json === null) json = new TextDecoder().decode(data);
    else if (type === CHUNK_BIN && bin === null) bin = data;
    at += 8 + chunkLength;
  }
  if (json === null) throw new MeshFileError(fileName, 'bad-header', 'GLB file has no JSON chunk');
  return { json, bin };
}

function buildGlb(json: string, bin: Uint8Array | null): ArrayBuffer {
  const jsonBytes = new TextEncoder().encode(json);
  const jsonPadded = (jsonBytes.length + 3) & ~3;
  const binPadded = bin ? (bin.length + 3) & ~3 : 0;
  const total = 12 + 8 + jsonPadded + (bin ? 8 + binPadded : 0);
  const out = new Uint8Array(total);
  const view = new DataView(out.buffer);
  view.setUint32(0, GLB_MAGIC, true);
  view.setUint32(4, 2, true);
  view.setUint32(8, total, true);
  view.setUint32(12, jsonPadded, true);
  view.setUint32(16, CHUNK_JSON, true);
  out.set(jsonBytes, 20);
  out.fill(0x20, 20 + jsonBytes.length, 20 + jsonPadded); // JSON chunks are padded with spaces
  if (bin) {
    const b = 20 + jsonPadded;
    view.setUint32(b, binPadded, true);
    view.setUint32(b + 4, CHUNK_BIN, true);
    out.set(bin, b + 8);
  }
  return out.buffer;
}

type Json = Record<string, unknown>;
const isObject = (x: unknown): x is Json => typeof x === 'object' && x !== null && !Array.isArray(x);

function decodeDataUri(fileName: string, uri: string, index: number): Uint8Array {
  const comma = uri.indexOf(',');
  if (comma < 0) throw new MeshFileError(fileName, 'syntax', `glTF buffer ${index} has a malformed data: URI`);
  const meta = uri.slice(5, comma);
  const payload = uri.slice(comma + 1);
  try {
    const text = meta.endsWith(';base64') ? atob(payload) : decodeURIComponent(payload);
    const out = new Uint8Array(text.length);
    for (let i = 0; i < text.length; i++) out[i] = text.charCodeAt(i) & 0xff;
    return out;
  } catch (e) {
    throw new MeshFileError(
      fileName,
      'syntax',
      `glTF buffer ${index} has undecodable data: URI content (${describeThrown(e)})`,
    );
  }
}

/**
 * Removes everything but geometry, refuses external resources, and gathers all buffers (the GLB BIN
 * chunk and data: URIs) into one binary chunk, so the loader never fetches anything (three's
 * FileLoader needs fetch and ProgressEvent, which Node lacks). Returns the GLB to give GLTFLoader.
 */
function sanitizeGltf(fileName: string, text: string, glbBin: Uint8Array | null): ArrayBuffer {
  let doc: unknown;
  try {
    doc = JSON.parse(text);
  } catch (e) {
    throw new MeshFileError(fileName, 'syntax', `invalid glTF JSON: ${describeThrown(e)}`);
  }
  if (!isObject(doc) || !isObject(doc.asset) || typeof doc.asset.version !== 'string') {
    throw new MeshFileError(fileName, 'bad-header', 'glTF JSON has no asset.version');
  }
  if (!doc.asset.version.startsWith('2')) {
    throw new MeshFileError(
      fileName,
      'unsupported',
      `glTF version ${doc.asset.version.slice(0, 10)} (only 2.x is supported)`,
    );
  }
  const buffers = Array.isArray(doc.buffers) ? doc.buffers : [];
  const datas: Uint8Array[] = buffers.map((b, i) => {
    if (!isObject(b)) throw new MeshFileError(fileName, 'syntax', `glTF buffer ${i} is not an object`);
    if (b.uri === undefined) {
      if (i === 0 && glbBin) return glbBin;
      throw new MeshFileError(
        fileName,
        'syntax',
        `glTF buffer ${i} has no uri and there is no GLB binary chunk for it`,
      );
    }
    if (typeof b.uri === 'string' && b.uri.startsWith('data:')) return decodeDataUri(fileName, b.uri, i);
    throw new MeshFileError(
      fileName,
      'unsupported',
      `glTF buffer ${i} refers to an external file (${String(b.uri).slice(0, 60)}); use a .glb or embed the buffers as data: URIs`,
    );
  });
  // One BIN chunk holding every buffer, each starting on an 8-byte boundary (accessor alignment).
  const bases: number[] = [];
  let total = 0;
  for (const d of datas) {
    bases.push(total);
    total = (total + d.length + 7) & ~7;
  }
  const combined = new Uint8Array(total);
  datas.forEach((d, i) => combined.set(d, bases[i]));
  if (Array.isArray(doc.bufferViews)) {
    doc.bufferViews.forEach((v, i) => {
      if (
        !isObject(v) ||
        typeof v.buffer !== 'number' ||
        !(v.buffer >= 0 && v.buffer < datas.length) ||
        !Number.isInteger(v.buffer)
      ) {
        throw new MeshFileError(fileName, 'syntax', `glTF bufferView ${i} refers to a missing buffer`);
      }
      v.byteOffset = (typeof v.byteOffset === 'number' ? v.byteOffset : 0) + bases[v.buffer];
      v.buffer = 0;
    });
  }
  doc.buffers = datas.length > 0 ? [{ byteLength: total }] : [];
  checkGltfStructure(fileName, doc, total);
  for (const key of ['images', 'textures', 'samplers', 'materials', 'animations', 'skins']) delete doc[key];
  if (Array.isArray(doc.meshes)) {
    for (const m of doc.meshes) {
      if (!isObject(m) || !Array.isArray(m.primitives)) continue;
      for (const p of m.primitives) if (isObject(p)) delete p.material;
    }
  }
  if (Array.isArray(doc.nodes)) for (const n of doc.nodes) if (isObject(n)) delete n.skin;
  for (const key of ['extensionsRequired', 'extensionsUsed']) {
    const list = doc[key];
    if (Array.isArray(list)) doc[key] = list.filter((e) => typeof e === 'string' && !DROPPABLE_EXTENSION.test(e));
  }
  return buildGlb(JSON.stringify(doc), datas.length > 0 ? combined : null);
}

const COMPONENT_BYTES: Record<number, number> = { 5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4 };
const TYPE_ITEMS: Record<string, number> = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT2: 4, MAT3: 9, MAT4: 16 };
const isIndex = (x: unknown, length: number): x is number =>
  typeof x === 'number' && Number.isInteger(x) && x >= 0 && x < length;
const isCount = (x: unknown): x is number => typeof x === 'number' && Number.isInteger(x) && x >= 0 && x <= 2 ** 31;

/**
 * Checks every reference and byte range GLTFLoader will follow, so a malformed file gets a clear
 * error instead of a RangeError inside a loader promise (or, for a node cycle, a promise that never
 * settles). `viewLengths` are the bufferView byte lengths.
 */
function checkGltfStructure(fileName: string, doc: Json, bufferLength: number): void {
  const bad = (what: string) => new MeshFileError(fileName, 'syntax', `glTF ${what}`);
  const list = (key: string): unknown[] => {
    const v = doc[key];
    if (v === undefined) return [];
    if (!Array.isArray(v)) throw bad(`"${key}" is not an array`);
    return v;
  };
  const views = list('bufferViews');
  const viewLengths = views.map((v, i) => {
    if (!isObject(v) || !isCount(v.byteLength) || !isCount(v.byteOffset ?? 0))
      throw bad(`bufferView ${i} is malformed`);
    if ((v.byteOffset as number) + v.byteLength > bufferLength)
      throw bad(`bufferView ${i} extends past the end of its buffer`);
    if (
      v.byteStride !== undefined &&
      !(isCount(v.byteStride) && v.byteStride >= 4 && v.byteStride <= 252 && v.byteStride % 4 === 0)
    ) {
      throw bad(`bufferView ${i} has an invalid byteStride`);
    }
    return v.byteLength;
  });
  const accessors = list('accessors');
  accessors.forEach((a, i) => {
    if (!isObject(a)) throw bad(`accessor ${i} is not an object`);
    const size = COMPONENT_BYTES[a.componentType as number];
    const items = TYPE_ITEMS[a.type as string];
    if (!size || !items || !isCount(a.count) || a.count === 0 || !isCount(a.byteOffset ?? 0)) {
      throw bad(`accessor ${i} is malformed (componentType, type, count or byteOffset)`);
    }
    const offset = (a.byteOffset as number) ?? 0;
    if (offset % size !== 0) throw bad(`accessor ${i} is misaligned`);
    const element = size * items;
    if (a.bufferView !== undefined) {
      if (!isIndex(a.bufferView, views.length)) throw bad(`accessor ${i} refers to a missing bufferView`);
      const stride = ((views[a.bufferView] as Json).byteStride as number | undefined) ?? element;
      // GLTFLoader reads whole strides for interleaved data: floor(offset / stride) * stride + count * stride.
      const needed =
        stride !== element ? Math.floor(offset / stride) * stride + a.count * stride : offset + a.count * element;
      if (needed > viewLengths[a.bufferView])
        throw bad(`accessor ${i} reads past the end of bufferView ${a.bufferView}`);
    }
    // Without a bufferView the loader allocates zeros for the whole accessor: cap that allocation.
    else if (a.count * element > MAX_ZERO_ACCESSOR_BYTES) throw bad(`accessor ${i} without data is too large`);
    if (a.sparse !== undefined) {
      const sp = a.sparse;
      const ok =
        isObject(sp) &&
        isCount(sp.count) &&
        sp.count <= a.count &&
        isObject(sp.indices) &&
        isObject(sp.values) &&
        isIndex(sp.indices.bufferView, views.length) &&
        isIndex(sp.values.bufferView, views.length) &&
        [5121, 5123, 5125].includes(sp.indices.componentType as number) &&
        isCount(sp.indices.byteOffset ?? 0) &&
        isCount(sp.values.byteOffset ?? 0);
      if (!ok) throw bad(`accessor ${i} has a malformed sparse section`);
      const s = sp as { count: number; indices: Json; values: Json };
      const iSize = COMPONENT_BYTES[s.indices.componentType as number];
      if (
        ((s.indices.byteOffset as number) ?? 0) + s.count * iSize > viewLengths[s.indices.bufferView as number] ||
        ((s.values.byteOffset as number) ?? 0) + s.count * element > viewLengths[s.values.bufferView as number]
      ) {
        throw bad(`accessor ${i} sparse data reads past the end of its bufferView`);
      }
    }
  });
  const meshes = list('meshes');
  meshes.forEach((m, i) => {
    if (!isObject(m) || !Array.isArray(m.primitives) || m.primitives.length === 0)
      throw bad(`mesh ${i} has no primitives`);
    m.primitives.forEach((p, k) => {
      if (!isObject(p) || !isObject(p.attributes)) throw bad(`mesh ${i} primitive ${k} has no attributes`);
      const position = p.attributes.POSITION;
      if (!isIndex(position, accessors.length)) throw bad(`mesh ${i} primitive ${k} has no valid POSITION accessor`);
      const pa = accessors[position] as Json;
      if (pa.type !== 'VEC3') throw bad(`mesh ${i} primitive ${k}: POSITION must be VEC3`);
      // Only positions matter for a BVH: dropping the other attributes and morph targets skips their decoding.
      p.attributes = { POSITION: position };
      delete p.targets;
      if (p.indices !== undefined) {
        if (!isIndex(p.indices, accessors.length))
          throw bad(`mesh ${i} primitive ${k} refers to a missing index accessor`);
        const ia = accessors[p.indices] as Json;
        if (ia.type !== 'SCALAR' || ![5121, 5123, 5125].includes(ia.componentType as number)) {
          throw bad(`mesh ${i} primitive ${k}: indices must be unsigned integer scalars`);
        }
      }
      if (p.mode !== undefined && !(isCount(p.mode) && p.mode <= 6))
        throw bad(`mesh ${i} primitive ${k} has an invalid mode`);
    });
    delete m.weights;
  });
  const nodes = list('nodes');
  const parent = new Int32Array(nodes.length).fill(-1);
  nodes.forEach((n, i) => {
    if (!isObject(n)) throw bad(`node ${i} is not an object`);
    if (n.mesh !== undefined && !isIndex(n.mesh, meshes.length)) throw bad(`node ${i} refers to a missing mesh`);
    if (n.children !== undefined) {
      if (!Array.isArray(n.children)) throw bad(`node ${i} children is not an array`);
      for (const c of n.children) {
        if (!isIndex(c, nodes.length)) throw bad(`node ${i} has a missing child`);
        if (parent[c] !== -1 || c === i) throw bad(`node ${c} has more than one parent (nodes must form trees)`);
        parent[c] = i;
      }
    }
    for (const key of ['matrix', 'translation', 'rotation', 'scale']) {
      const v = n[key];
      if (v !== undefined && !(Array.isArray(v) && v.every((x) => typeof x === 'number' && Number.isFinite(x)))) {
        throw bad(`node ${i} has a malformed ${key}`);
      }
    }
    // Cameras, lights and other node extensions carry no geometry (GPU instancing does).
    delete n.camera;
    if (isObject(n.extensions)) {
      n.extensions = n.extensions.EXT_mesh_gpu_instancing
        ? { EXT_mesh_gpu_instancing: n.extensions.EXT_mesh_gpu_instancing }
        : {};
    }
  });
  // With one parent each, a cycle is the only way for a node never to reach a root.
  for (let i = 0; i < nodes.length; i++) {
    let at = i;
    for (let steps = 0; parent[at] !== -1; steps++) {
      if (steps > nodes.length) throw bad(`node ${i} is part of a cycle`);
      at = parent[at];
    }
  }
  list('scenes').forEach((sc, i) => {
    if (
      !isObject(sc) ||
      (sc.nodes !== undefined && !(Array.isArray(sc.nodes) && sc.nodes.every((n) => isIndex(n, nodes.length))))
    ) {
      throw bad(`scene ${i} refers to missing nodes`);
    }
  });
  if (doc.scene !== undefined && !isIndex(doc.scene, list('scenes').length)) throw bad('default scene does not exist');
  delete doc.cameras;
}

/** A last guard against a loader promise that never settles: the parse fails instead of hanging. */
function withTimeout<T>(p: Promise<T>, ms: number): Promise<T> {
  let timer: ReturnType<typeof setTimeout> | undefined;
  const timeout = new Promise<never>((_, reject) => {
    timer = setTimeout(() => reject(new Error(`the loader did not finish within ${ms / 1000} s`)), ms);
  });
  return Promise.race([p, timeout]).finally(() => clearTimeout(timer));
}

function collectParts(root: Object3D): GeometryPart[] {
  root.updateMatrixWorld(true);
  const parts: GeometryPart[] = [];
  root.traverse((obj) => {
    const mesh = obj as ThreeMesh;
    if (!mesh.isMesh) return;
    const instanced = obj as InstancedMesh;
    if (instanced.isInstancedMesh) {
      const m = new Matrix4();
      for (let i = 0; i < instanced.count; i++) {
        instanced.getMatrixAt(i, m);
        parts.push({ geometry: mesh.geometry, matrix: new Matrix4().multiplyMatrices(mesh.matrixWorld, m) });
      }
    } else {
      parts.push({ geometry: mesh.geometry, matrix: mesh.matrixWorld.clone() });
    }
  });
  return parts;
}

export async function parseGltf(fileName: string, bytes: Uint8Array, binary: boolean): Promise<Mesh> {
  let data: ArrayBuffer;
  if (binary) {
    const { json, bin } = splitGlb(fileName, bytes);
    data = sanitizeGltf(fileName, json, bin);
  } else {
    data = sanitizeGltf(fileName, new TextDecoder().decode(bytes), null);
  }
  const { GLTFLoader } = await import('three/examples/jsm/loaders/GLTFLoader.js');
  let parts: GeometryPart[];
  try {
    const { value: gltf } = await withQuietConsoleAsync(() =>
      withTimeout(new GLTFLoader().parseAsync(data, ''), LOADER_TIMEOUT_MS),
    );
    const scene: Object3D | undefined = gltf.scene ?? gltf.scenes?.[0];
    parts = scene ? collectParts(scene) : [];
  } catch (e) {
    if (e instanceof MeshFileError) throw e;
    throw new MeshFileError(fileName, 'loader-error', `GLTFLoader failed: ${describeThrown(e)}`, { cause: e });
  }
  if (parts.length === 0) throw new MeshFileError(fileName, 'no-triangles', 'the glTF scene has no triangle meshes');
  return checkMesh(fileName, mergeGeometryParts(fileName, parts));
}
