/** Mesh validation: finds the FIRST bad vertex or index and throws a MeshError naming it. */
import { MeshError } from './errors';
import type { Mesh } from './types';

const AXIS_NAMES = ['x', 'y', 'z'];

/**
 * Throws a MeshError for: a positions length not divisible by 3, a NaN or infinite coordinate (first bad vertex),
 * an index count not divisible by 3 (or, without indices, a vertex count not divisible by 3), a non-integer or
 * negative index, an index >= vertex count (first bad index position). Zero-area triangles and empty meshes are legal.
 */
export function validateMesh(mesh: Mesh): void {
  const p = mesh.positions;
  if (p.length % 3 !== 0) {
    throw new MeshError('position-count', p.length, `positions has ${p.length} floats, not a multiple of 3`);
  }
  const vertexCount = p.length / 3;
  const idx = mesh.indices;
  if (idx !== null && idx !== undefined) {
    if (idx.length % 3 !== 0) {
      throw new MeshError('index-count', idx.length, `index count ${idx.length} is not divisible by 3`);
    }
  } else if (vertexCount % 3 !== 0) {
    throw new MeshError(
      'vertex-count',
      vertexCount,
      `non-indexed mesh has ${vertexCount} vertices, not divisible by 3`,
    );
  }
  for (let i = 0; i < p.length; i++) {
    const x = p[i];
    // x - x is 0 for finite numbers and NaN for NaN and +-Infinity: one cheap test per coordinate.
    if (x - x !== 0) {
      const v = (i / 3) | 0;
      const axis = AXIS_NAMES[i % 3];
      if (x !== x) throw new MeshError('nan-vertex', v, `vertex ${v} has a NaN coordinate (${axis})`);
      throw new MeshError('infinite-vertex', v, `vertex ${v} has an infinite coordinate (${axis})`);
    }
  }
  if (idx !== null && idx !== undefined) {
    for (let i = 0; i < idx.length; i++) {
      const k = idx[i];
      if (k !== Math.floor(k) || k < 0) {
        throw new MeshError(
          'non-integer-index',
          i,
          `index ${i} (triangle ${(i / 3) | 0}) is ${k}, not a non-negative integer`,
        );
      }
      if (k >= vertexCount) {
        throw new MeshError(
          'index-out-of-range',
          i,
          `index ${i} (triangle ${(i / 3) | 0}) is ${k}, out of range for ${vertexCount} vertices`,
        );
      }
    }
  }
}

/** Triangle count of a (valid) mesh. */
export function triangleCountOf(mesh: Mesh): number {
  return mesh.indices ? mesh.indices.length / 3 : mesh.positions.length / 9;
}
