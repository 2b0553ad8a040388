/**
 * Builds the scale scenes' geometry with three.js (TorusKnotGeometry, the examples' TeapotGeometry) at the
 * segment counts planned in ./tessellated.ts, and hands back only positions and indices. Runs in the worker;
 * ./load.ts imports it lazily so the worker starts without three.js.
 */
import { TorusKnotGeometry, type BufferGeometry } from 'three';
import { TeapotGeometry } from 'three/examples/jsm/geometries/TeapotGeometry.js';
import type { Mesh } from '../core/types';
import { planTeapot, planTorusKnot, type TessellatedShape } from './tessellated';

/** Builds the mesh with three.js (positions and indices only; normals and uvs are dropped). */
export function tessellatedMesh(shape: TessellatedShape, target: number): Mesh {
  let geometry: BufferGeometry;
  if (shape === 'torus-knot') {
    const plan = planTorusKnot(target);
    geometry = new TorusKnotGeometry(1, 0.3, plan.tubularSegments, plan.radialSegments, 2, 3);
  } else {
    geometry = new TeapotGeometry(1, planTeapot(target).segments);
  }
  const position = geometry.getAttribute('position');
  // Use three's arrays directly when they already have the core's types (no copy of a 1M-triangle mesh).
  const positions =
    position.array instanceof Float32Array ? position.array : Float32Array.from(position.array as ArrayLike<number>);
  const index = geometry.getIndex();
  const indices = !index
    ? null
    : index.array instanceof Uint32Array
      ? index.array
      : Uint32Array.from(index.array as ArrayLike<number>);
  geometry.dispose();
  return { positions, indices };
}
