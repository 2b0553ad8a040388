/**
 * The packed mesh layout: the gallery's big meshes converted at build time (scripts/pack-meshes.ts) into the bytes
 * the core's Mesh is made of, so loading one in the page is a decompression and two typed-array views, with no
 * parsing (the 871k dragon's ASCII PLY took about a second to parse). User files keep the real parsers.
 *
 * Layout (little-endian, every section 4-byte aligned), usually gzipped on disk (.bvhmesh.gz):
 *   offset 0   u8[4]  magic "BVHM"
 *   offset 4   u32    version (1)
 *   offset 8   u32    vertex count V
 *   offset 12  u32    triangle count T
 *   offset 16  f32[3V] positions (x, y, z per vertex, exactly the parser's values)
 *   then       u32[3T] indices (three per triangle, each < V)
 */
import type { Mesh } from '../core/types';
import { MeshFileError } from './errors';

export const PACKED_MAGIC = 'BVHM';
export const PACKED_VERSION = 1;
const HEADER_BYTES = 16;

/** True when the bytes start with the packed layout's magic. */
export function isPackedMesh(bytes: Uint8Array): boolean {
  return bytes.length >= 4 && bytes[0] === 0x42 && bytes[1] === 0x56 && bytes[2] === 0x48 && bytes[3] === 0x4d;
}

/** The packed bytes of an indexed mesh (a triangle soup is indexed 0, 1, 2, ...). */
export function encodePackedMesh(mesh: Mesh): Uint8Array {
  const v = mesh.positions.length / 3;
  const indices = mesh.indices ?? Uint32Array.from({ length: v }, (_, i) => i);
  const t = indices.length / 3;
  const out = new Uint8Array(HEADER_BYTES + 12 * v + 12 * t);
  const view = new DataView(out.buffer);
  for (let k = 0; k < 4; k++) out[k] = PACKED_MAGIC.charCodeAt(k);
  view.setUint32(4, PACKED_VERSION, true);
  view.setUint32(8, v, true);
  view.setUint32(12, t, true);
  new Float32Array(out.buffer, HEADER_BYTES, 3 * v).set(mesh.positions);
  new Uint32Array(out.buffer, HEADER_BYTES + 12 * v, 3 * t).set(indices);
  return out;
}

/**
 * Views of the packed bytes as a Mesh (a copy only when the bytes are not 4-byte aligned). Checks the header, the
 * size and every index, so a damaged file is an error that names it, never a wrong mesh.
 */
export function decodePackedMesh(fileName: string, input: Uint8Array): Mesh {
  const bad = (why: string, kind: 'bad-header' | 'truncated' | 'index-out-of-range' = 'bad-header') =>
    new MeshFileError(fileName, kind, `packed mesh: ${why}`);
  if (!isPackedMesh(input)) throw bad('the file does not start with "BVHM"');
  if (input.length < HEADER_BYTES) {
    throw bad(`the header needs ${HEADER_BYTES} bytes, the file has ${input.length}`, 'truncated');
  }
  const bytes = input.byteOffset % 4 === 0 ? input : input.slice();
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const version = view.getUint32(4, true);
  if (version !== PACKED_VERSION) throw bad(`version ${version}, this build reads version ${PACKED_VERSION}`);
  const v = view.getUint32(8, true);
  const t = view.getUint32(12, true);
  const want = HEADER_BYTES + 12 * v + 12 * t;
  if (bytes.length !== want) {
    throw bad(`${v} vertices and ${t} triangles need ${want} bytes, the file has ${bytes.length}`, 'truncated');
  }
  const positions = new Float32Array(bytes.buffer, bytes.byteOffset + HEADER_BYTES, 3 * v);
  const indices = new Uint32Array(bytes.buffer, bytes.byteOffset + HEADER_BYTES + 12 * v, 3 * t);
  for (let i = 0; i < indices.length; i++) {
    if (indices[i] >= v) {
      throw bad(`triangle ${Math.floor(i / 3)} uses vertex ${indices[i]}, there are ${v}`, 'index-out-of-range');
    }
  }
  return { positions, indices };
}
