/**
 * Scenes of instances for the CLI: a JSON file accepted wherever a MESH is,
 *   { "instances": [ { "mesh": "rock.ply", "transform": [m00, m01, m02, m03, m10, ..., m23] }, ... ] }
 * (mesh paths relative to the JSON file, or builtin mesh ids; the transform a row-major 3x4 object-to-world
 * matrix). Each distinct mesh becomes one BLAS; the TLAS is built over the instances (src/core/instances.ts).
 * `bvhlab stats` reports the TLAS and each BLAS, `bvhlab trace` reports { t, prim, instance } per hit with t in
 * world space along the given ray. Every error names the JSON file and the instance.
 */
import { readFile } from 'node:fs/promises';
import { dirname, isAbsolute, resolve } from 'node:path';
import { buildBVH } from '../core/build/index';
import {
  createInstanceScene,
  DEFAULT_TLAS_OPTIONS,
  InstanceError,
  instancedTriangleCount,
  tlasBuilderTS,
  TRANSFORM_FLOATS,
  type Blas,
  type InstanceScene,
  type TlasBuilder,
} from '../core/instances';
import { computeMetrics } from '../core/metrics';
import { anyHitInstances, closestHitInstances, type InstanceCounters, type InstanceHit } from '../core/query/instances';
import { rayFromArray, type Ray } from '../core/query/traverse';
import type { BuildOptions, BVH, Mesh, TriangleTest } from '../core/types';
import { MeshFileError } from '../mesh/errors';
import { isBuiltinMeshId } from '../mesh/node';
import { type Output, timeMs } from './common';
import { CliError } from './errors';
import { loadMeshArg } from './load';

/** True when a MESH argument names a scene-of-instances JSON file. */
export function isInstanceSceneArg(arg: string): boolean {
  return /\.json$/i.test(arg);
}

/** One instance as the JSON gives it. */
export interface InstanceSpec {
  mesh: string;
  transform: number[];
}

/** Checks a parsed scene document; errors name the file and the instance. */
export function parseInstanceSpecs(fileName: string, doc: unknown): InstanceSpec[] {
  const list = (doc as { instances?: unknown } | null)?.instances;
  if (typeof doc !== 'object' || doc === null || !Array.isArray(list)) {
    throw new CliError(`${fileName}: expected { "instances": [ { "mesh": ..., "transform": [12 numbers] }, ... ] }`);
  }
  if (list.length === 0) throw new CliError(`${fileName}: "instances" is empty`);
  return list.map((item: unknown, i): InstanceSpec => {
    const it = item as { mesh?: unknown; transform?: unknown } | null;
    if (typeof it !== 'object' || it === null) throw new CliError(`${fileName}: instance ${i} is not an object`);
    if (typeof it.mesh !== 'string' || it.mesh === '') {
      throw new CliError(`${fileName}: instance ${i}: "mesh" must be a file path or builtin mesh id`);
    }
    const m = it.transform;
    if (!Array.isArray(m) || m.length !== TRANSFORM_FLOATS) {
      throw new CliError(
        `${fileName}: instance ${i}: "transform" must be 12 numbers (a row-major 3x4 matrix), got ${Array.isArray(m) ? `${m.length} entries` : JSON.stringify(m)}`,
      );
    }
    for (let k = 0; k < TRANSFORM_FLOATS; k++) {
      if (typeof m[k] !== 'number') {
        throw new CliError(`${fileName}: instance ${i}: transform entry ${k} is not a number: ${JSON.stringify(m[k])}`);
      }
    }
    return { mesh: it.mesh, transform: m as number[] };
  });
}

/** A loaded scene and how it was made (for stats). */
export interface LoadedInstances {
  scene: InstanceScene;
  /** The mesh argument of each BLAS as the JSON wrote it. */
  meshNames: string[];
  blasBuildMs: number[];
  tlasBuildMs: number;
  core: 'ts' | 'wasm';
  /** Instance queries of the chosen core. */
  closest(ray: Ray, hit: InstanceHit, triangle: TriangleTest, counters: InstanceCounters): boolean;
  any(ray: Ray, triangle: TriangleTest, counters: InstanceCounters): boolean;
}

/** Reads the scene JSON, loads each distinct mesh once, builds the BLASes and the TLAS with the chosen core. */
export async function loadInstanceScene(
  path: string,
  options: BuildOptions,
  core: 'ts' | 'wasm',
): Promise<LoadedInstances> {
  let text: string;
  try {
    text = await readFile(path, 'utf8');
  } catch (e) {
    const code = (e as NodeJS.ErrnoException).code;
    throw new CliError(
      `${path}: ${code === 'ENOENT' ? 'no such file' : `cannot read the file (${code ?? String(e)})`}`,
    );
  }
  let doc: unknown;
  try {
    doc = JSON.parse(text);
  } catch (e) {
    throw new CliError(`${path}: invalid JSON (${(e as Error).message.replace(/\s+/g, ' ')})`);
  }
  const specs = parseInstanceSpecs(path, doc);
  const base = dirname(path);
  const ids = new Map<string, number>();
  const meshNames: string[] = [];
  const meshes: Mesh[] = [];
  const blasOf: number[] = [];
  for (let i = 0; i < specs.length; i++) {
    const name = specs[i].mesh;
    let id = ids.get(name);
    if (id === undefined) {
      const file = isBuiltinMeshId(name) || isAbsolute(name) ? name : resolve(base, name);
      let mesh: Mesh;
      try {
        mesh = await loadMeshArg(file);
      } catch (e) {
        if (e instanceof CliError || e instanceof MeshFileError) {
          throw new CliError(`${path}: instance ${i}: ${e.message}`);
        }
        throw e;
      }
      const nt = mesh.indices ? mesh.indices.length / 3 : mesh.positions.length / 9;
      if (nt === 0) throw new CliError(`${path}: instance ${i}: ${name} has no triangles`);
      id = meshes.length;
      ids.set(name, id);
      meshes.push(mesh);
      meshNames.push(name);
    }
    blasOf.push(id);
  }
  const transforms = specs.flatMap((s) => s.transform);
  let builder: TlasBuilder = tlasBuilderTS;
  let buildBlas: (mesh: Mesh) => BVH = (mesh) => buildBVH(mesh, options);
  let closest: LoadedInstances['closest'];
  let any: LoadedInstances['any'];
  if (core === 'wasm') {
    const { createWasmCore } = await import('../wasm/wasm-core');
    const { createWasmInstances } = await import('../wasm/instances');
    const wasmCore = await createWasmCore();
    const wasm = await createWasmInstances();
    builder = wasm.builder;
    buildBlas = (mesh) => (options.strategy === 'sah-sweep' ? buildBVH(mesh, options) : wasmCore.build(mesh, options));
    closest = (ray, hit, triangle, counters) => wasm.closestHit(scene, ray, hit, { triangle, counters });
    any = (ray, triangle, counters) => wasm.anyHit(scene, ray, { triangle, counters });
  } else {
    closest = (ray, hit, triangle, counters) => closestHitInstances(scene, ray, hit, { triangle, counters });
    any = (ray, triangle, counters) => anyHitInstances(scene, ray, { triangle, counters });
  }
  const blasBuildMs: number[] = [];
  const blases: Blas[] = meshes.map((mesh) => {
    let bvh: BVH | null = null;
    blasBuildMs.push(timeMs(() => (bvh = buildBlas(mesh))));
    return { bvh: bvh as unknown as BVH, mesh };
  });
  const tlasOptions: BuildOptions = {
    ...DEFAULT_TLAS_OPTIONS,
    ...(options.strategy !== undefined ? { strategy: options.strategy } : {}),
    ...(options.bins !== undefined ? { bins: options.bins } : {}),
  };
  let scene = null as unknown as InstanceScene;
  let tlasBuildMs: number;
  try {
    tlasBuildMs = timeMs(() => {
      scene = createInstanceScene(blases, blasOf, transforms, tlasOptions, builder);
    });
  } catch (e) {
    if (e instanceof InstanceError) throw new CliError(`${path}: ${e.message}`);
    throw e;
  }
  return { scene, meshNames, blasBuildMs, tlasBuildMs, core, closest, any };
}

interface TreeStats {
  nodes: number;
  leaves: number;
  maxDepth: number;
  meanLeafDepth: number;
  sahCost: number;
  buildMs: number;
  bytes: number;
}

function treeStats(bvh: BVH, buildMs: number): TreeStats {
  const m = computeMetrics(bvh);
  return {
    nodes: m.nodes,
    leaves: m.leaves,
    maxDepth: m.maxDepth,
    meanLeafDepth: m.meanLeafDepth,
    sahCost: m.sahCost,
    buildMs,
    bytes: m.bytes,
  };
}

/** `bvhlab stats scene.json`: the TLAS and each BLAS. */
export async function instanceStats(
  path: string,
  options: BuildOptions,
  core: 'ts' | 'wasm',
  json: boolean,
  io: Output,
): Promise<void> {
  const L = await loadInstanceScene(path, options, core);
  const { scene } = L;
  const uses = new Array<number>(scene.blases.length).fill(0);
  for (let i = 0; i < scene.count; i++) uses[scene.blasOf[i]]++;
  const result = {
    instances: scene.count,
    triangles: instancedTriangleCount(scene),
    tlas: { strategy: scene.tlas.strategy, instances: scene.count, ...treeStats(scene.tlas, L.tlasBuildMs) },
    blases: scene.blases.map((b, k) => ({
      mesh: L.meshNames[k],
      instances: uses[k],
      triangles: b.bvh.triangleCount,
      strategy: b.bvh.strategy,
      ...treeStats(b.bvh, L.blasBuildMs[k]),
    })),
  };
  if (json) {
    io.out(JSON.stringify(result));
    return;
  }
  io.out(`scene          ${path}`);
  io.out(`core           ${core}`);
  io.out(`instances      ${result.instances}`);
  io.out(`triangles      ${result.triangles} (over all instances)`);
  const t = result.tlas;
  io.out(
    `TLAS           ${t.strategy}, ${t.nodes} nodes, ${t.leaves} leaves, depth ${t.maxDepth}, SAH ${t.sahCost.toFixed(3)}, ${t.buildMs.toFixed(2)} ms, ${t.bytes} bytes`,
  );
  result.blases.forEach((b, k) => {
    io.out(
      `BLAS ${k}         ${b.mesh}: ${b.instances} instances, ${b.triangles} triangles, ${b.nodes} nodes, depth ${b.maxDepth}, SAH ${b.sahCost.toFixed(3)}, ${b.buildMs.toFixed(1)} ms, ${b.bytes} bytes`,
    );
  });
}

const MAX_TEXT_LINES = 50;

/** `bvhlab trace scene.json --rays RAYS.json`: { t, prim, instance } per hit (or booleans with --any). */
export async function instanceTrace(
  path: string,
  rays: ArrayLike<number>,
  options: BuildOptions,
  core: 'ts' | 'wasm',
  flags: { any: boolean; json: boolean; triangle: TriangleTest },
  io: Output,
): Promise<void> {
  const L = await loadInstanceScene(path, options, core);
  const n = (rays.length / 6) | 0;
  const counters: InstanceCounters = { boxTests: 0, triangleTests: 0, nodesVisited: 0, instanceTests: 0 };
  const ray: Ray = { ox: 0, oy: 0, oz: 0, dx: 0, dy: 0, dz: 0, tMin: 0, tMax: Infinity };
  const hit: InstanceHit = { t: 0, prim: -1, instance: -1, u: 0, v: 0 };
  const hits: (boolean | null | { t: number; prim: number; instance: number })[] = [];
  let hitCount = 0;
  const ms = timeMs(() => {
    for (let i = 0; i < n; i++) {
      rayFromArray(ray, rays, 6 * i);
      if (flags.any) {
        const h = L.any(ray, flags.triangle, counters);
        hits.push(h);
        if (h) hitCount++;
      } else if (L.closest(ray, hit, flags.triangle, counters)) {
        hits.push({ t: hit.t, prim: hit.prim, instance: hit.instance });
        hitCount++;
      } else hits.push(null);
    }
  });
  const stats = {
    rays: n,
    hits: hitCount,
    ms,
    boxTests: counters.boxTests,
    triangleTests: counters.triangleTests,
    instanceTests: counters.instanceTests,
  };
  if (flags.json) {
    io.out(JSON.stringify({ hits, stats }));
    return;
  }
  hits.slice(0, MAX_TEXT_LINES).forEach((h, i) => {
    if (h === null || h === false) io.out(`ray ${i}: miss`);
    else if (h === true) io.out(`ray ${i}: hit`);
    else io.out(`ray ${i}: t ${h.t} instance ${h.instance} triangle ${h.prim}`);
  });
  if (n > MAX_TEXT_LINES) io.out(`... ${n - MAX_TEXT_LINES} more rays (use --json for all)`);
  io.out(
    `${n} rays, ${hitCount} hits, ${ms.toFixed(2)} ms, ${counters.boxTests} box tests, ${counters.triangleTests} triangle tests, ${counters.instanceTests} instances entered (${core} core, ${L.scene.count} instances, ${flags.triangle})`,
  );
}
