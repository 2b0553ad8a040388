/**
 * The first frame of the moving scenes (src/scenes/registry.ts, source kind 'moving'); their effect (src/effects)
 * moves them from there. Loaded in the worker, lazily.
 *
 * drift-apart: the bunny as a triangle soup (each triangle its own three vertices, in the bunny's triangle order),
 * because its parts drift apart and must not share vertices; the motion (src/effects/motion/deform.ts) groups the
 * triangles into parts.
 * instances-tumble: the instance scene's first frame (src/effects/instances/tumble-scene.ts) flattened into one
 * world-space mesh (every instance's triangles transformed): what the page shows, and builds one flat BVH over, before
 * the effect takes over with the two-level tree.
 */
import type { Mesh } from '../core/types';
import type { MeshAttributes } from '../worker/protocol';
import type { StageTimings } from '../mesh/parse';
import { meshFromNested, type MovingGenerator, type SceneDescription } from './registry';

/** A mesh with every triangle's corners copied out (no shared vertices), same triangle order. */
export function triangleSoup(mesh: Mesh): Mesh {
  const p = mesh.positions;
  const ix = mesh.indices;
  const n = ix ? ix.length / 3 : p.length / 9;
  const out = new Float32Array(9 * n);
  for (let t = 0; t < n; t++) {
    for (let c = 0; c < 3; c++) {
      const v = ix ? 3 * ix[3 * t + c] : 9 * t + 3 * c;
      out[9 * t + 3 * c] = p[v];
      out[9 * t + 3 * c + 1] = p[v + 1];
      out[9 * t + 3 * c + 2] = p[v + 2];
    }
  }
  const indices = new Uint32Array(3 * n);
  for (let i = 0; i < indices.length; i++) indices[i] = i;
  return { positions: out, indices };
}

export async function movingMesh(generator: MovingGenerator, timings?: StageTimings): Promise<Mesh> {
  if (generator === 'instances-tumble') {
    const t0 = performance.now();
    const { flattenInstances } = await import('../core/instances');
    const { tumbleBlases, tumbleMeshes, tumbleSceneAt } = await import('../effects/instances/tumble-scene');
    const meshes = await tumbleMeshes();
    const { scene } = tumbleSceneAt(tumbleBlases(meshes), 0);
    const flat = flattenInstances(scene);
    if (timings) timings.parse += performance.now() - t0;
    return flat;
  }
  if (generator !== 'drift-apart') throw new Error(`unknown moving scene "${String(generator)}"`);
  const t0 = performance.now();
  const bunny = (await import('bunny')) as unknown as { positions: number[][]; cells: number[][] };
  const t1 = performance.now();
  const mesh = triangleSoup(meshFromNested(bunny.positions, bunny.cells));
  if (timings) {
    timings.fetch += t1 - t0;
    timings.parse += performance.now() - t1;
  }
  return mesh;
}

/**
 * The sphere a moving scene fills over its whole motion, worked out from the motion itself (null: the scene does not
 * move). The page frames its camera on it, so what moves stays in view: the drifted parts, the twisting and breathing
 * bunny (bunny-breathing, a mesh scene with the motion effect) and the tumbling instances.
 */
export async function movingBounds(scene: SceneDescription, mesh: Mesh): Promise<MeshAttributes['sphere'] | null> {
  if (scene.source.kind === 'moving' && scene.source.generator === 'instances-tumble') {
    const { tumbleMeshes, tumbleSceneSphere } = await import('../effects/instances/tumble-scene');
    return tumbleSceneSphere(await tumbleMeshes());
  }
  const deform = await import('../effects/motion/deform');
  if (scene.source.kind === 'moving' && scene.source.generator === 'drift-apart') {
    return deform.driftApartCycleSphere(deform.makeDriftApart(mesh, deform.DRIFT_SEED, deform.DRIFT_PARTS));
  }
  if (scene.effects.includes('motion')) return deform.twistBreatheSphere(deform.sceneTwistBreathe(mesh.positions));
  return null;
}
