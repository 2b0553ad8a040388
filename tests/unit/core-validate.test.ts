/** Bad input meshes: a MeshError naming the first bad vertex or index, from validateMesh and from buildBVH. */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { buildBVH, MeshError, validateMesh, type Mesh } from '../../src/core/index';
import { meshArb } from './core-helpers';

function errorOf(mesh: Mesh): MeshError {
  try {
    buildBVH(mesh);
  } catch (e) {
    expect(e).toBeInstanceOf(MeshError);
    return e as MeshError;
  }
  throw new Error('expected a MeshError');
}

const tri = [0, 0, 0, 1, 0, 0, 0, 1, 0];

describe('validateMesh', () => {
  it('names the first vertex with a NaN coordinate and its axis', () => {
    const positions = new Float32Array([...tri, ...tri]);
    positions[3 * 4 + 1] = NaN; // vertex 4, y
    positions[3 * 5 + 2] = NaN; // a later one
    const e = errorOf({ positions, indices: null });
    expect(e.kind).toBe('nan-vertex');
    expect(e.index).toBe(4);
    expect(e.message).toBe('vertex 4 has a NaN coordinate (y)');
  });

  it('names infinite coordinates', () => {
    const positions = new Float32Array(tri);
    positions[8] = -Infinity;
    const e = errorOf({ positions, indices: null });
    expect(e.kind).toBe('infinite-vertex');
    expect(e.index).toBe(2);
    expect(e.message).toMatch(/vertex 2 has an infinite coordinate \(z\)/);
  });

  it('index out of range, naming the index position and its triangle', () => {
    const e = errorOf({ positions: new Float32Array(tri), indices: new Uint32Array([0, 1, 2, 2, 1, 3, 9, 0, 0]) });
    expect(e.kind).toBe('index-out-of-range');
    expect(e.index).toBe(5);
    expect(e.message).toMatch(/index 5 \(triangle 1\) is 3, out of range for 3 vertices/);
  });

  it('non-integer and negative indices (from untyped callers)', () => {
    const frac = { positions: new Float32Array(tri), indices: new Float64Array([0, 1, 1.5]) as unknown as Uint32Array };
    expect(errorOf(frac)).toMatchObject({ kind: 'non-integer-index', index: 2 });
    const neg = { positions: new Float32Array(tri), indices: new Float64Array([0, -1, 2]) as unknown as Uint32Array };
    expect(errorOf(neg)).toMatchObject({ kind: 'non-integer-index', index: 1 });
  });

  it('index count not divisible by 3, vertex count of a non-indexed mesh, positions not divisible by 3', () => {
    expect(errorOf({ positions: new Float32Array(tri), indices: new Uint32Array([0, 1, 2, 0]) })).toMatchObject({
      kind: 'index-count',
      index: 4,
    });
    expect(errorOf({ positions: new Float32Array(tri.slice(0, 6)), indices: null }).kind).toBe('vertex-count');
    expect(errorOf({ positions: new Float32Array(7), indices: null }).kind).toBe('position-count');
  });

  it('zero-area triangles and empty meshes are legal', () => {
    expect(() => validateMesh({ positions: new Float32Array(9), indices: null })).not.toThrow();
    expect(() => validateMesh({ positions: new Float32Array(0), indices: null })).not.toThrow();
    expect(() => validateMesh({ positions: new Float32Array(tri), indices: new Uint32Array([0, 0, 0]) })).not.toThrow();
  });

  it('property: one corrupted coordinate or index is always reported at its exact position', () => {
    fc.assert(
      fc.property(
        meshArb,
        fc.nat(),
        fc.boolean(),
        fc.constantFrom(NaN, Infinity, -Infinity),
        (mesh, pick, inVertex, bad) => {
          if (inVertex) {
            const positions = mesh.positions.slice();
            const i = pick % positions.length;
            positions[i] = bad;
            const e = errorOf({ positions, indices: mesh.indices });
            expect(e.index).toBe(Math.floor(i / 3));
            expect(e.kind).toBe(Number.isNaN(bad) ? 'nan-vertex' : 'infinite-vertex');
          } else {
            const indices = mesh.indices!.slice();
            const i = pick % indices.length;
            indices[i] = mesh.positions.length / 3 + (pick % 5);
            const e = errorOf({ positions: mesh.positions, indices });
            expect(e).toMatchObject({ kind: 'index-out-of-range', index: i });
          }
        },
      ),
      { seed: 77, numRuns: 200 },
    );
  });

  it('bad options are RangeErrors', () => {
    const m = { positions: new Float32Array(tri), indices: null };
    expect(() => buildBVH(m, { bins: 1 })).toThrow(RangeError);
    expect(() => buildBVH(m, { bins: 257 })).toThrow(RangeError);
    expect(() => buildBVH(m, { maxLeafSize: 0 })).toThrow(RangeError);
    expect(() => buildBVH(m, { strategy: 'octree' as never })).toThrow(/unknown BVH strategy/);
  });
});
