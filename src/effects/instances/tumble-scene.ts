/**
 * The instance scene `instances-tumble` (src/scenes/registry.ts): 1,000 rigid instances of three meshes (a rock, the
 * Utah teapot at 552 triangles, the Stanford bunny at 3,674) tumbling in a box (./tumble.ts). One definition, used by
 * the page's loader (the scene's first frame flattened into one mesh, src/scenes/moving.ts), the effect's simulation
 * (one BLAS per mesh, the TLAS rebuilt per frame), the tests and the benchmark. Runs in workers and Node (three.js
 * geometry only, no DOM).
 */
import { IcosahedronGeometry } from 'three';
import { mergeVertices } from 'three/examples/jsm/utils/BufferGeometryUtils.js';
import { buildBVH } from '../../core/build/index';
import {
  createInstanceScene,
  DEFAULT_TLAS_OPTIONS,
  type Blas,
  type InstanceScene,
  type TlasBuilder,
} from '../../core/instances';
import type { Mesh } from '../../core/types';
import { meshFromNested } from '../../scenes/registry';
import { tessellatedMesh } from '../../scenes/tessellated-mesh';
import { frameOf } from '../motion/deform';
import { makeTumble, tumbleAt, tumbleSphere, type Tumble } from './tumble';

export const TUMBLE_INSTANCES = 1_000;
export const TUMBLE_SEED = 21;
/** Half-size of the box the instances tumble in, and the radius each mesh is scaled to (times 0.6..1.4). */
export const TUMBLE_EXTENT = 9;
export const TUMBLE_SIZE = 0.7;
export const TUMBLE_MESH_NAMES = ['rock', 'teapot', 'bunny'] as const;

/** A seeded lumpy rock: an icosphere (80 triangles) pushed in and out by a smooth function of direction. */
export function rockMesh(): Mesh {
  const g = mergeVertices(new IcosahedronGeometry(1, 1).deleteAttribute('normal').deleteAttribute('uv'));
  const p = Float32Array.from(g.getAttribute('position').array as ArrayLike<number>);
  for (let i = 0; i < p.length; i += 3) {
    const [x, y, z] = [p[i], p[i + 1], p[i + 2]];
    const r = 1 + 0.22 * Math.sin(3.1 * x + 1.3) * Math.sin(2.3 * y + 0.7) * Math.sin(2.7 * z + 2.1);
    p[i] = x * r * 1.2;
    p[i + 1] = y * r * 0.8;
    p[i + 2] = z * r;
  }
  const index = g.getIndex()!;
  const indices = Uint32Array.from(index.array as ArrayLike<number>);
  g.dispose();
  return { positions: p, indices };
}

/** Centres a mesh on the origin and scales it to radius 1 (its largest half-extent), so instance scales mean size. */
export function unitMesh(mesh: Mesh): Mesh {
  const { center, radius } = frameOf(mesh.positions);
  const p = new Float32Array(mesh.positions.length);
  for (let i = 0; i < p.length; i += 3) {
    p[i] = (mesh.positions[i] - center[0]) / radius;
    p[i + 1] = (mesh.positions[i + 1] - center[1]) / radius;
    p[i + 2] = (mesh.positions[i + 2] - center[2]) / radius;
  }
  return { positions: p, indices: mesh.indices };
}

/** The three meshes, in object space (unit radius), in TUMBLE_MESH_NAMES order. */
export async function tumbleMeshes(): Promise<Mesh[]> {
  const bunny = (await import('bunny')) as unknown as { positions: number[][]; cells: number[][] };
  return [rockMesh(), tessellatedMesh('teapot', 552), meshFromNested(bunny.positions, bunny.cells)].map(unitMesh);
}

/** Which mesh each instance is: about 77% rocks, 20% teapots, 3% bunnies, interleaved. */
export function tumbleBlasOf(count: number): Uint32Array {
  const out = new Uint32Array(count);
  for (let i = 0; i < count; i++) {
    const k = (i * 37) % 100;
    out[i] = k < 77 ? 0 : k < 97 ? 1 : 2;
  }
  return out;
}

export function tumbleMotion(count = TUMBLE_INSTANCES): Tumble {
  return makeTumble(count, TUMBLE_SEED, TUMBLE_EXTENT, TUMBLE_SIZE);
}

/** The BLASes (binned SAH, 4 triangles per leaf), built once. */
export function tumbleBlases(meshes: Mesh[]): Blas[] {
  return meshes.map((mesh) => ({ bvh: buildBVH(mesh, { strategy: 'sah-binned', maxLeafSize: 4 }), mesh }));
}

/** The scene at time `time` (s), its TLAS built by `builder` (default: the TS core). */
export function tumbleSceneAt(
  blases: Blas[],
  time: number,
  builder?: TlasBuilder,
  count = TUMBLE_INSTANCES,
): { scene: InstanceScene; motion: Tumble; transforms: Float64Array } {
  const motion = tumbleMotion(count);
  const transforms = new Float64Array(12 * count);
  tumbleAt(motion, time, transforms);
  const scene = createInstanceScene(blases, tumbleBlasOf(count), transforms, DEFAULT_TLAS_OPTIONS, builder);
  return { scene, motion, transforms };
}

/** The sphere the tumbling scene stays in at every time (./tumble.ts tumbleSphere), framed by the page. */
export function tumbleSceneSphere(
  meshes: Mesh[],
  count = TUMBLE_INSTANCES,
): { center: [number, number, number]; radius: number } {
  const radius = meshes.map((m) => {
    let r = 0;
    for (let i = 0; i < m.positions.length; i += 3) {
      r = Math.max(r, Math.hypot(m.positions[i], m.positions[i + 1], m.positions[i + 2]));
    }
    return r;
  });
  const blasOf = tumbleBlasOf(count);
  return tumbleSphere(
    tumbleMotion(count),
    Array.from(blasOf, (b) => radius[b]),
  );
}
