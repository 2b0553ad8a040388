/**
 * Turns three.js loader output (BufferGeometry parts with optional world matrices) into one core
 * Mesh, and validates the result: finite float32 coordinates, indices in range, at least one
 * triangle, then the core's own validateMesh. Problems become MeshFileErrors naming the vertex or
 * triangle (and the source line when the format parser can tell it).
 */
import type { BufferAttribute, BufferGeometry, InterleavedBufferAttribute, Matrix4 } from 'three';
import { MeshError } from '../core/errors';
import { validateMesh } from '../core/validate';
import type { Mesh } from '../core/types';
import { MeshFileError } from './errors';

export interface GeometryPart {
  geometry: BufferGeometry;
  /** World transform to apply to the positions (glTF / grouped OBJ), or null for identity. */
  matrix: Matrix4 | null;
}

/** Maps a vertex or triangle number of the merged mesh back to its source line, when known. */
export interface SourceLines {
  vertexLine?(vertex: number): number | undefined;
  vertexByteOffset?(vertex: number): number | undefined;
  triangleLine?(triangle: number): number | undefined;
}

const AXES = ['x', 'y', 'z'];
/** 2^27 vertices (1.5 GiB of positions): more cannot be held, so say so instead of failing to allocate. */
const MAX_VERTICES = 1 << 27;

/** Copies positions into a Float32Array (applying `matrix`), without any per-vertex allocation. */
function readPositions(
  attr: BufferAttribute | InterleavedBufferAttribute,
  matrix: Matrix4 | null,
  out: Float32Array,
  at: number,
): void {
  const n = attr.count;
  const plain = !('isInterleavedBufferAttribute' in attr) && !attr.normalized && attr.itemSize === 3;
  const src = plain ? (attr as BufferAttribute).array : null;
  const e = matrix ? matrix.elements : null;
  for (let i = 0; i < n; i++) {
    const x = src ? src[3 * i] : attr.getX(i);
    const y = src ? src[3 * i + 1] : attr.getY(i);
    const z = src ? src[3 * i + 2] : attr.getZ(i);
    const o = at + 3 * i;
    if (e) {
      // Column-major 4x4 affine transform (three.js Matrix4 layout); w is 1 for positions.
      out[o] = e[0] * x + e[4] * y + e[8] * z + e[12];
      out[o + 1] = e[1] * x + e[5] * y + e[9] * z + e[13];
      out[o + 2] = e[2] * x + e[6] * y + e[10] * z + e[14];
    } else {
      out[o] = x;
      out[o + 1] = y;
      out[o + 2] = z;
    }
  }
}

/** Merges geometry parts, in order, into one Mesh (non-indexed only if every part is). */
export function mergeGeometryParts(fileName: string, parts: GeometryPart[]): Mesh {
  let vertexCount = 0;
  let indexCount = 0;
  let anyIndexed = false;
  for (const p of parts) {
    const pos = p.geometry.getAttribute('position');
    if (!pos || pos.itemSize < 3)
      throw new MeshFileError(fileName, 'no-triangles', 'a geometry has no 3D vertex positions');
    vertexCount += pos.count;
    if (p.geometry.index) anyIndexed = true;
  }
  for (const p of parts) {
    const pos = p.geometry.getAttribute('position');
    indexCount += p.geometry.index ? p.geometry.index.count : pos.count;
  }
  if (vertexCount > MAX_VERTICES || indexCount > MAX_VERTICES) {
    throw new MeshFileError(
      fileName,
      'too-large',
      `the mesh would have ${Math.max(vertexCount, indexCount)} vertices or indices (limit ${MAX_VERTICES})`,
    );
  }
  const positions = new Float32Array(vertexCount * 3);
  const indices = anyIndexed ? new Uint32Array(indexCount) : null;
  let vBase = 0;
  let iAt = 0;
  for (const p of parts) {
    const pos = p.geometry.getAttribute('position');
    readPositions(pos, p.matrix, positions, vBase * 3);
    if (indices) {
      const index = p.geometry.index;
      if (index) {
        const arr = index.array;
        for (let k = 0; k < index.count; k++) {
          const v = arr[k];
          if (!(v >= 0 && v < pos.count) || !Number.isInteger(v)) {
            throw new MeshFileError(
              fileName,
              'index-out-of-range',
              `triangle ${Math.floor((iAt + k) / 3)} references vertex ${v}, but its geometry has ${pos.count} vertices`,
            );
          }
          indices[iAt + k] = vBase + v;
        }
        iAt += index.count;
      } else {
        for (let k = 0; k < pos.count; k++) indices[iAt + k] = vBase + k;
        iAt += pos.count;
      }
    }
    vBase += pos.count;
  }
  return { positions, indices };
}

/** Validates a parsed mesh; throws MeshFileError naming the first problem found. */
export function checkMesh(fileName: string, mesh: Mesh, lines: SourceLines = {}): Mesh {
  const { positions, indices } = mesh;
  const vertexCount = positions.length / 3;
  for (let i = 0; i < positions.length; i++) {
    const c = positions[i];
    if (c - c !== 0) {
      const v = (i / 3) | 0;
      throw new MeshFileError(
        fileName,
        'non-finite',
        `vertex ${v} has a non-finite coordinate (${AXES[i % 3]} = ${c}; NaN, infinite, or beyond float32 range)`,
        { line: lines.vertexLine?.(v), byteOffset: lines.vertexByteOffset?.(v) },
      );
    }
  }
  const triangleCount = indices ? indices.length / 3 : vertexCount / 3;
  if (!Number.isInteger(triangleCount)) {
    throw new MeshFileError(fileName, 'invalid-mesh', `vertex/index count is not a multiple of 3`);
  }
  if (indices) {
    for (let k = 0; k < indices.length; k++) {
      if (indices[k] >= vertexCount) {
        const t = (k / 3) | 0;
        throw new MeshFileError(
          fileName,
          'index-out-of-range',
          `triangle ${t} references vertex ${indices[k]}, but there are only ${vertexCount} vertices`,
          { line: lines.triangleLine?.(t) },
        );
      }
    }
  }
  if (triangleCount === 0) throw new MeshFileError(fileName, 'no-triangles', 'the file contains no triangles');
  try {
    validateMesh(mesh);
  } catch (e) {
    if (e instanceof MeshError) {
      throw new MeshFileError(fileName, 'invalid-mesh', e.message, { cause: e });
    }
    throw e;
  }
  return mesh;
}
