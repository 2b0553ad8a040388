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

const GLB_MAGIC = 0x46546c67; // 'glTF'
const CHUNK_JSON = 0x4e4f534a;
const CHUNK_BIN = 0x004e4942;
/** Extensions that only affect appearance: safe to drop together with the materials. */
const APPEARANCE_EXTENSION = /^(KHR_materials_|KHR_texture_|EXT_texture_|KHR_lights_punctual$|MSFT_texture_dds$)/;

interface GlbParts {
  json: string;
  bin: Uint8Array | null;
}

function splitGlb(fileName: string, bytes: Uint8Array): GlbParts {
  if (bytes.length < 20) throw new MeshFileError(fileName, 'truncated', `GLB file is ${bytes.length} bytes, shorter than its 20-byte headers`);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (view.getUint32(0, true) !== GLB_MAGIC) throw new MeshFileError(fileName, 'bad-header', 'GLB file does not start with "glTF"');
  const version = view.getUint32(4, true);
  if (version !== 2) throw new MeshFileError(fileName, 'unsupported', `GLB container version ${version} (only glTF 2.0 is supported)`);
  const length = view.getUint32(8, true);
  if (length > bytes.length) {
    throw new MeshFileError(fileName, 'truncated', `truncated GLB: header says ${length} bytes, the file has ${bytes.length}`, {
      byteOffset: bytes.length,
    });
  }
  let at = 12;
  let json: string | null = null;
  let bin: Uint8Array | null = null;
  while (at + 8 <= length) {
    const chunkLength = view.getUint32(at, true);
    const type = view.getUint32(at + 4, true);
    if (at + 8 + chunkLength > length) {
      throw new MeshFileError(fileName, 'truncated', `truncated GLB: chunk at byte ${at} needs ${chunkLength} bytes`, { byteOffset: at });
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
    throw new MeshFileError(fileName, 'syntax', `glTF buffer ${index} has undecodable data: URI content (${describeThrown(e)})`);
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
    throw new MeshFileError(fileName, 'unsupported', `glTF version ${doc.asset.version.slice(0, 10)} (only 2.x is supported)`);
  }
  const buffers = Array.isArray(doc.buffers) ? doc.buffers : [];
  const datas: Uint8Array[] = buffers.map((b, i) => {
    if (!isObject(b)) throw new MeshFileError(fileName, 'syntax', `glTF buffer ${i} is not an object`);
    if (b.uri === undefined) {
      if (i === 0 && glbBin) return glbBin;
      throw new MeshFileError(fileName, 'syntax', `glTF buffer ${i} has no uri and there is no GLB binary chunk for it`);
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
      if (!isObject(v) || typeof v.buffer !== 'number' || !(v.buffer >= 0 && v.buffer < datas.length) || !Number.isInteger(v.buffer)) {
        throw new MeshFileError(fileName, 'syntax', `glTF bufferView ${i} refers to a missing buffer`);
      }
      v.byteOffset = (typeof v.byteOffset === 'number' ? v.byteOffset : 0) + bases[v.buffer];
      v.buffer = 0;
    });
  }
  doc.buffers = datas.length > 0 ? [{ byteLength: total }] : [];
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
    if (Array.isArray(list)) doc[key] = list.filter((e) => typeof e === 'string' && !APPEARANCE_EXTENSION.test(e));
  }
  return buildGlb(JSON.stringify(doc), datas.length > 0 ? combined : null);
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
    const gltf = await new GLTFLoader().parseAsync(data, '');
    const scene: Object3D | undefined = gltf.scene ?? gltf.scenes?.[0];
    parts = scene ? collectParts(scene) : [];
  } catch (e) {
    if (e instanceof MeshFileError) throw e;
    throw new MeshFileError(fileName, 'loader-error', `GLTFLoader failed: ${describeThrown(e)}`, { cause: e });
  }
  if (parts.length === 0) throw new MeshFileError(fileName, 'no-triangles', 'the glTF scene has no triangle meshes');
  return checkMesh(fileName, mergeGeometryParts(fileName, parts));
}
