/**
 * Two-level BVH over rigid instances (TLAS over BLASes): each instance is a bottom-level tree (a BLAS: a BVH of one
 * mesh, in object space) placed in the world by a row-major 3x4 object-to-world transform
 *   [m00 m01 m02 m03, m10 m11 m12 m13, m20 m21 m22 m23]   world = M * object + (m03, m13, m23).
 * The top-level tree (TLAS) is an ordinary BVH in the shared node format whose primitives are instances: it is built
 * by the same builders over the instances' world boxes (the BLAS root box carried through the transform, rounded
 * outward to f32), so when the instances move only the TLAS is rebuilt and the BLASes stay as they are.
 *
 * Every transform is checked before use: a NaN or infinite entry, or a singular (or numerically singular) linear part,
 * is refused with an InstanceError naming the instance. The inverses (world to object) are computed here once per
 * change, in f64, so both cores' queries (query/instances.ts and the WASM core) move rays with the same numbers.
 */
import { f32Down, f32Up, resolveOptions, type PrimData } from './build/common';
import { buildLbvh } from './build/lbvh';
import { buildMedian } from './build/median';
import { buildSahBinned } from './build/sah-binned';
import { buildSahSweep } from './build/sah-sweep';
import { sahCost } from './metrics';
import type { BuildOptions, BVH, Mesh } from './types';

/** Floats per transform (row-major 3x4). */
export const TRANSFORM_FLOATS = 12;

/** A bottom-level tree: a BVH and the mesh it was built over (object space). */
export interface Blas {
  bvh: BVH;
  mesh: Mesh;
}

/** A scene of instances and its top-level tree. Arrays are owned by the scene; change them through the functions here. */
export interface InstanceScene {
  blases: Blas[];
  /** Number of instances. */
  count: number;
  /** BLAS index of each instance. */
  blasOf: Uint32Array;
  /** Object-to-world transforms, 12 f64 per instance (row-major 3x4). */
  transforms: Float64Array;
  /** World-to-object transforms (the inverses), 12 f64 per instance. */
  inverses: Float64Array;
  /** World box of each instance: 6 f32 (min xyz, max xyz), rounded outward. */
  worldBoxes: Float32Array;
  /** The top-level tree: its primitives are instance indices (primIndices maps leaf order to instances). */
  tlas: BVH;
  /** Options the TLAS is (re)built with. */
  tlasOptions: BuildOptions;
}

/** A transform or instance list is unusable: `instance` is the instance it names (-1 when none). */
export class InstanceError extends Error {
  readonly instance: number;
  constructor(instance: number, message: string) {
    super(message);
    this.name = 'InstanceError';
    this.instance = instance;
  }
}

/** The TLAS defaults: binned SAH with one instance per leaf (entering an instance costs a whole BLAS walk). */
export const DEFAULT_TLAS_OPTIONS: BuildOptions = { strategy: 'sah-binned', maxLeafSize: 1 };

/**
 * A linear part whose |determinant| is below this fraction of the product of its row lengths (the Hadamard bound,
 * which it reaches for orthogonal rows) is treated as singular: its inverse would amplify rounding by over 2^40.
 */
const SINGULAR_RATIO = 2 ** -40;

const ENTRY_NAMES = ['m00', 'm01', 'm02', 'm03', 'm10', 'm11', 'm12', 'm13', 'm20', 'm21', 'm22', 'm23'];

/**
 * Checks transform `i` (at m[o .. o+12)) and writes its inverse at inv[oi .. oi+12). Returns null, or the problem
 * (without the instance name) when the transform is refused.
 */
export function invertTransform(m: ArrayLike<number>, o: number, inv: Float64Array, oi: number): string | null {
  for (let k = 0; k < TRANSFORM_FLOATS; k++) {
    const x = m[o + k];
    // x - x is 0 only for a finite number (NaN for NaN, +-Infinity, and anything that is not a number).
    if (x - x !== 0) {
      const what = typeof x !== 'number' ? `not a number (${String(x)})` : x !== x ? 'NaN' : 'infinite';
      return `transform entry ${ENTRY_NAMES[k]} is ${what}`;
    }
  }
  const a = m[o],
    b = m[o + 1],
    c = m[o + 2],
    d = m[o + 4],
    e = m[o + 5],
    f = m[o + 6],
    g = m[o + 8],
    h = m[o + 9],
    k = m[o + 10];
  // Cofactors of the 3x3 linear part (adjugate = transposed cofactors).
  const A = e * k - f * h;
  const B = f * g - d * k;
  const C = d * h - e * g;
  const det = a * A + b * B + c * C;
  // Row lengths by sqrt of sums (Math.hypot is several times slower, and this runs per instance per frame).
  const rows = Math.sqrt(a * a + b * b + c * c) * Math.sqrt(d * d + e * e + f * f) * Math.sqrt(g * g + h * h + k * k);
  if (!(Math.abs(det) > rows * SINGULAR_RATIO) || !(rows < Infinity)) {
    return `transform is singular (determinant ${det})`;
  }
  const r = 1 / det;
  const i00 = A * r,
    i01 = (c * h - b * k) * r,
    i02 = (b * f - c * e) * r;
  const i10 = B * r,
    i11 = (a * k - c * g) * r,
    i12 = (c * d - a * f) * r;
  const i20 = C * r,
    i21 = (b * g - a * h) * r,
    i22 = (a * e - b * d) * r;
  const tx = m[o + 3],
    ty = m[o + 7],
    tz = m[o + 11];
  inv[oi] = i00;
  inv[oi + 1] = i01;
  inv[oi + 2] = i02;
  inv[oi + 3] = -(i00 * tx + i01 * ty + i02 * tz);
  inv[oi + 4] = i10;
  inv[oi + 5] = i11;
  inv[oi + 6] = i12;
  inv[oi + 7] = -(i10 * tx + i11 * ty + i12 * tz);
  inv[oi + 8] = i20;
  inv[oi + 9] = i21;
  inv[oi + 10] = i22;
  inv[oi + 11] = -(i20 * tx + i21 * ty + i22 * tz);
  for (let q = 0; q < TRANSFORM_FLOATS; q++) {
    if (inv[oi + q] - inv[oi + q] !== 0) return `transform is singular (its inverse overflows)`;
  }
  return null;
}

/**
 * The world box of a BLAS root box `box` (6 f32 at box[bo ..]) under transform m[o ..], written to out[oo .. oo+6)
 * rounded outward to f32. Per world axis i: t_i + sum_j min/max(m_ij lo_j, m_ij hi_j) (Arvo 1990), summed in the order
 * j = 0, 1, 2; the WASM core's instanceRecords mirrors it exactly so both cores build the same TLAS.
 */
export function transformBox(
  m: ArrayLike<number>,
  o: number,
  box: Float32Array,
  bo: number,
  out: Float32Array,
  oo: number,
): void {
  for (let i = 0; i < 3; i++) {
    let lo = m[o + 4 * i + 3];
    let hi = lo;
    for (let j = 0; j < 3; j++) {
      const s = m[o + 4 * i + j];
      const p = s * box[bo + j];
      const q = s * box[bo + 3 + j];
      lo += p < q ? p : q;
      hi += p < q ? q : p;
    }
    out[oo + i] = f32Down(lo);
    out[oo + 3 + i] = f32Up(hi);
  }
}

/** Checks the BLAS list and instance BLAS ids; throws an InstanceError naming the first problem. */
function checkInstances(blases: readonly Blas[], blasOf: ArrayLike<number>, transforms: ArrayLike<number>): number {
  const n = blasOf.length;
  if (transforms.length !== TRANSFORM_FLOATS * n) {
    throw new InstanceError(
      -1,
      `instances need 12 transform floats each: ${n} instances, ${transforms.length} transform floats`,
    );
  }
  for (let b = 0; b < blases.length; b++) {
    if (blases[b].bvh.nodeCount === 0) throw new InstanceError(-1, `BLAS ${b} has no triangles`);
  }
  for (let i = 0; i < n; i++) {
    const b = blasOf[i];
    if (!Number.isInteger(b) || b < 0 || b >= blases.length) {
      throw new InstanceError(i, `instance ${i}: BLAS id ${b} is out of range for ${blases.length} BLASes`);
    }
  }
  return n;
}

/**
 * Makes a scene of instances and builds its TLAS. `blasOf[i]` is the BLAS of instance i, `transforms` 12 numbers per
 * instance. Throws an InstanceError naming the first bad instance; nothing is built then.
 */
export function createInstanceScene(
  blases: readonly Blas[],
  blasOf: ArrayLike<number>,
  transforms: ArrayLike<number>,
  tlasOptions: BuildOptions = DEFAULT_TLAS_OPTIONS,
  builder: TlasBuilder = tlasBuilderTS,
): InstanceScene {
  const n = checkInstances(blases, blasOf, transforms);
  resolveOptions(tlasOptions);
  const scene: InstanceScene = {
    blases: blases.slice(),
    count: n,
    blasOf: Uint32Array.from(blasOf),
    transforms: new Float64Array(TRANSFORM_FLOATS * n),
    inverses: new Float64Array(TRANSFORM_FLOATS * n),
    worldBoxes: new Float32Array(6 * n),
    tlas: null as unknown as BVH,
    tlasOptions: { ...tlasOptions, recorder: null, onProgress: undefined },
  };
  setInstanceTransforms(scene, transforms, builder);
  return scene;
}

/**
 * Fills a scene's worldBoxes and tlas from its (checked) transforms: the TS core's tlasBuilderTS, or the WASM core's
 * (src/wasm/instances.ts), which gives the same boxes and the same tree. A builder with `setTransforms` also checks
 * and inverts the new transforms itself (the WASM core, in one pass over its own copy of them), with the contract of
 * setInstanceTransforms: an InstanceError naming the first bad instance leaves the scene as it was; else the scene's
 * transforms, inverses (bit-identical to invertTransform's), world boxes and tlas are the new ones.
 */
export type TlasBuilder = ((scene: InstanceScene) => void) & {
  setTransforms?: (scene: InstanceScene, transforms: ArrayLike<number>) => void;
};

/** The TS core's TLAS (re)build: world boxes of every instance, then buildTlas over them. */
export const tlasBuilderTS: TlasBuilder = (scene) => {
  const boxes = scene.worldBoxes;
  for (let i = 0; i < scene.count; i++) {
    const root = scene.blases[scene.blasOf[i]].bvh.f32;
    transformBox(scene.transforms, TRANSFORM_FLOATS * i, root, 0, boxes, 6 * i);
  }
  scene.tlas = buildTlas(boxes, scene.tlasOptions);
};

/** Throws an InstanceError unless there are 12 transform floats for each of n instances. */
export function checkTransformCount(transforms: ArrayLike<number>, n: number): void {
  if (transforms.length !== TRANSFORM_FLOATS * n) {
    throw new InstanceError(
      -1,
      `expected ${TRANSFORM_FLOATS * n} transform floats for ${n} instances, got ${transforms.length}`,
    );
  }
}

/** The InstanceError of transform i, which a check elsewhere (the WASM core's) refused: invertTransform's words. */
export function transformError(transforms: ArrayLike<number>, i: number): InstanceError {
  const problem = invertTransform(transforms, TRANSFORM_FLOATS * i, new Float64Array(TRANSFORM_FLOATS), 0);
  if (problem === null) {
    // Both checks are the same expressions: a disagreement is a bug in one core, never the user's transform.
    return new InstanceError(i, `instance ${i}: the WASM core refused a transform the TS core accepts (a core bug)`);
  }
  return new InstanceError(i, `instance ${i}: ${problem}`);
}

// Grow-only scratch for the inverses of a frame (checked in full before the scene takes them).
let inverseScratch = new Float64Array(0);

/**
 * Checks n transforms and returns their inverses (in module scratch, valid until the next call); throws an
 * InstanceError naming the first bad instance.
 */
export function inverseTransforms(transforms: ArrayLike<number>, n: number): Float64Array {
  checkTransformCount(transforms, n);
  if (inverseScratch.length < TRANSFORM_FLOATS * n) inverseScratch = new Float64Array(TRANSFORM_FLOATS * n);
  const inv = inverseScratch.subarray(0, TRANSFORM_FLOATS * n);
  for (let i = 0; i < n; i++) {
    const problem = invertTransform(transforms, TRANSFORM_FLOATS * i, inv, TRANSFORM_FLOATS * i);
    if (problem !== null) throw new InstanceError(i, `instance ${i}: ${problem}`);
  }
  return inv;
}

/**
 * New transforms for every instance (the per-frame step of a moving scene): checks them all first (an InstanceError
 * names the first bad one and leaves the scene as it was), then updates the inverses and world boxes and rebuilds
 * the TLAS with `builder` (default: the TS core). The BLASes are untouched.
 */
export function setInstanceTransforms(
  scene: InstanceScene,
  transforms: ArrayLike<number>,
  builder: TlasBuilder = tlasBuilderTS,
): void {
  if (builder.setTransforms) {
    builder.setTransforms(scene, transforms);
    return;
  }
  const inv = inverseTransforms(transforms, scene.count);
  scene.transforms.set(transforms);
  scene.inverses.set(inv);
  builder(scene);
}

/** A dummy mesh for the builders when they are handed their primitive bounds directly (they read only those). */
const NO_MESH: Mesh = { positions: new Float32Array(0), indices: null };

/**
 * Builds a tree over boxes (6 f32 per primitive) with the builder the options name: the TLAS build. The builders
 * permute their work bounds, so they get a copy.
 */
export function buildTlas(boxes: Float32Array, options: BuildOptions = DEFAULT_TLAS_OPTIONS): BVH {
  const opts = resolveOptions({ ...options, recorder: null, onProgress: undefined });
  const pd: PrimData = { n: boxes.length / 6, bounds: boxes.slice() };
  let bvh: BVH;
  switch (opts.strategy) {
    case 'median':
      bvh = buildMedian(NO_MESH, opts, pd);
      break;
    case 'sah-sweep':
      bvh = buildSahSweep(NO_MESH, opts, pd);
      break;
    case 'lbvh':
      bvh = buildLbvh(NO_MESH, opts, pd);
      break;
    default:
      bvh = buildSahBinned(NO_MESH, opts, pd);
  }
  bvh.buildSahCost = sahCost(bvh);
  return bvh;
}

/** Total triangles over all instances (what one flat BVH over the whole scene would hold). */
export function instancedTriangleCount(scene: InstanceScene): number {
  let t = 0;
  for (let i = 0; i < scene.count; i++) t += scene.blases[scene.blasOf[i]].bvh.triangleCount;
  return t;
}

/**
 * The scene flattened into one world-space mesh (every instance's triangles transformed, in instance order then
 * triangle order): what a single-level BVH would be built over. Triangle `prim` of instance i lands at index
 * offset(i) + prim.
 */
export function flattenInstances(scene: InstanceScene): Mesh {
  const total = instancedTriangleCount(scene);
  const out = new Float32Array(9 * total);
  let w = 0;
  const m = scene.transforms;
  for (let i = 0; i < scene.count; i++) {
    const { mesh } = scene.blases[scene.blasOf[i]];
    const p = mesh.positions;
    const ix = mesh.indices;
    const nt = ix ? ix.length / 3 : p.length / 9;
    const o = TRANSFORM_FLOATS * i;
    for (let t = 0; t < nt; t++) {
      for (let c = 0; c < 3; c++) {
        const v = ix ? 3 * ix[3 * t + c] : 9 * t + 3 * c;
        const x = p[v],
          y = p[v + 1],
          z = p[v + 2];
        out[w++] = m[o] * x + m[o + 1] * y + m[o + 2] * z + m[o + 3];
        out[w++] = m[o + 4] * x + m[o + 5] * y + m[o + 6] * z + m[o + 7];
        out[w++] = m[o + 8] * x + m[o + 9] * y + m[o + 10] * z + m[o + 11];
      }
    }
  }
  return { positions: out, indices: null };
}
