/**
 * The worker's mesh attributes give the picture three.js would have made on the main thread: the oracle is three.js
 * itself (BufferGeometry.computeVertexNormals and computeBoundingSphere) on the same meshes.
 */
import * as THREE from 'three';
import { describe, expect, it } from 'vitest';
import { icosphere } from '../../src/core/testing';
import { meshAttributesOf } from '../../src/worker/mesh-attributes';

function threeOf(positions: Float32Array, indices: Uint32Array) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(positions.slice(), 3));
  g.setIndex(new THREE.BufferAttribute(indices.slice(), 1));
  g.computeVertexNormals();
  g.computeBoundingSphere();
  return { normals: g.getAttribute('normal').array as Float32Array, sphere: g.boundingSphere! };
}

describe('meshAttributesOf', () => {
  it('matches three.js normals and bounding sphere on an icosphere and on a random indexed mesh', () => {
    const ico = icosphere(2);
    let s = 7;
    const rnd = () => ((s = (s * 1664525 + 1013904223) >>> 0) / 2 ** 32) * 4 - 2;
    const positions = new Float32Array(300);
    for (let i = 0; i < positions.length; i++) positions[i] = rnd() + 100;
    const indices = new Uint32Array(450);
    for (let i = 0; i < indices.length; i++) indices[i] = Math.floor(((rnd() + 2) / 4) * 99.999);
    const cases: [Float32Array, Uint32Array][] = [
      [ico.positions, ico.indices ?? Uint32Array.from({ length: ico.positions.length / 3 }, (_, i) => i)],
      [positions, indices],
    ];
    for (const [p, idx] of cases) {
      const mine = meshAttributesOf(p, idx);
      const ref = threeOf(p, idx);
      expect(mine.normals.length).toBe(ref.normals.length);
      for (let i = 0; i < ref.normals.length; i++) expect(mine.normals[i]).toBeCloseTo(ref.normals[i], 5);
      expect(mine.sphere.radius).toBeCloseTo(ref.sphere.radius, 5);
      for (let k = 0; k < 3; k++) expect(mine.sphere.center[k]).toBeCloseTo(ref.sphere.center.getComponent(k), 5);
    }
  });

  it('leaves a vertex no triangle uses at (0, 0, 0), as three.js does', () => {
    const p = new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 5, 5]);
    const mine = meshAttributesOf(p, new Uint32Array([0, 1, 2]));
    expect(Array.from(mine.normals.subarray(9))).toEqual([0, 0, 0]);
    expect(Array.from(mine.normals.subarray(0, 3))).toEqual([0, 0, 1]);
  });
});
