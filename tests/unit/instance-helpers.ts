/**
 * Shared pieces of the two-level BVH tests: random rigid-plus-scale transforms (rotations, non-uniform scales,
 * mirrors, translations), small well-shaped random meshes, and the independent oracle: a brute-force intersection of
 * the world ray with every instance's triangles carried into world space in f64 (no BVH, no inverse transform, no
 * shared code with the core), which also says when an answer is too close to call (a hit near a triangle edge, two
 * hits at nearly the same distance), so robust cases are compared exactly and ambiguous ones only loosely.
 */
import fc from 'fast-check';
import { buildBVH, NODE_WORDS, type BVH, type Mesh, type Ray } from '../../src/core/index';
import { createInstanceScene, type Blas, type InstanceScene, type TlasBuilder } from '../../src/core/instances';
import { mulberry32 } from '../../src/core/random';

/** Row-major 3x4 object-to-world transform: rotation (unit quaternion) * diag(scale) + translation. */
export function makeTransform(q: number[], scale: number[], t: number[]): number[] {
  const n = Math.hypot(q[0], q[1], q[2], q[3]) || 1;
  const [w, x, y, z] = [q[0] / n, q[1] / n, q[2] / n, q[3] / n];
  const r = [
    [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
  ];
  const m: number[] = [];
  for (let i = 0; i < 3; i++) {
    for (let j = 0; j < 3; j++) m.push(r[i][j] * scale[j]);
    m.push(t[i]);
  }
  return m;
}

const scaleArb = fc
  .tuple(fc.double({ min: 0.25, max: 3, noNaN: true }), fc.boolean())
  .map(([s, neg]) => (neg ? -s : s));

/** A transform: random rotation, non-uniform scale (each axis possibly mirrored), translation in [-6, 6]. */
export const transformArb: fc.Arbitrary<number[]> = fc
  .tuple(
    fc.array(fc.double({ min: -1, max: 1, noNaN: true }), { minLength: 4, maxLength: 4 }),
    fc.tuple(scaleArb, scaleArb, scaleArb),
    fc.array(fc.double({ min: -6, max: 6, noNaN: true }), { minLength: 3, maxLength: 3 }),
  )
  .map(([q, s, t]) => makeTransform(q[0] === 0 && q[1] === 0 && q[2] === 0 && q[3] === 0 ? [1, 0, 0, 0] : q, s, t));

/** n well-shaped random triangles (edges 0.3..1.5 long, not slivers) around the origin, from a seed. */
export function shapedSoup(n: number, seed: number, extent = 1.5): Mesh {
  const r = mulberry32(seed);
  const p: number[] = [];
  while (p.length < 9 * n) {
    const c = [(r() - 0.5) * 2 * extent, (r() - 0.5) * 2 * extent, (r() - 0.5) * 2 * extent];
    const e1 = [r() - 0.5, r() - 0.5, r() - 0.5].map((x) => x * 2);
    const e2 = [r() - 0.5, r() - 0.5, r() - 0.5].map((x) => x * 2);
    const cx = e1[1] * e2[2] - e1[2] * e2[1];
    const cy = e1[2] * e2[0] - e1[0] * e2[2];
    const cz = e1[0] * e2[1] - e1[1] * e2[0];
    if (Math.hypot(cx, cy, cz) < 0.3 * Math.hypot(...e1) * Math.hypot(...e2)) continue;
    p.push(...c, c[0] + e1[0], c[1] + e1[1], c[2] + e1[2], c[0] + e2[0], c[1] + e2[1], c[2] + e2[2]);
  }
  return { positions: new Float32Array(p), indices: null };
}

export interface OracleHit {
  t: number;
  instance: number;
  prim: number;
  /** True when another answer is possible within rounding (a hit near an edge, a near tie, a near-parallel plane). */
  ambiguous: boolean;
}

const EDGE_MARGIN = 1e-7;
const TIE_MARGIN = 1e-7;

/** The world vertex of (instance, triangle, corner) in f64. */
function worldVertex(scene: InstanceScene, i: number, mesh: Mesh, tri: number, c: number, out: number[]): void {
  const v = mesh.indices ? 3 * mesh.indices[3 * tri + c] : 9 * tri + 3 * c;
  const p = mesh.positions;
  const m = scene.transforms;
  const o = 12 * i;
  for (let r = 0; r < 3; r++) {
    out[r] = m[o + 4 * r] * p[v] + m[o + 4 * r + 1] * p[v + 1] + m[o + 4 * r + 2] * p[v + 2] + m[o + 4 * r + 3];
  }
}

/**
 * Closest hit of the world ray over all transformed triangles (Moller-Trumbore on f64 world vertices, barycentrics
 * normalised so the edge margin is scale-free).
 */
export function oracleClosest(scene: InstanceScene, ray: Ray): OracleHit {
  const a = [0, 0, 0],
    b = [0, 0, 0],
    c = [0, 0, 0];
  const cands: { t: number; instance: number; prim: number; robust: boolean }[] = [];
  let ambiguous = false;
  const dl = Math.hypot(ray.dx, ray.dy, ray.dz);
  for (let i = 0; i < scene.count; i++) {
    const mesh = scene.blases[scene.blasOf[i]].mesh;
    const nt = mesh.indices ? mesh.indices.length / 3 : mesh.positions.length / 9;
    for (let tri = 0; tri < nt; tri++) {
      worldVertex(scene, i, mesh, tri, 0, a);
      worldVertex(scene, i, mesh, tri, 1, b);
      worldVertex(scene, i, mesh, tri, 2, c);
      const e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
      const e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
      const px = ray.dy * e2[2] - ray.dz * e2[1];
      const py = ray.dz * e2[0] - ray.dx * e2[2];
      const pz = ray.dx * e2[1] - ray.dy * e2[0];
      const det = e1[0] * px + e1[1] * py + e1[2] * pz;
      const nx = e1[1] * e2[2] - e1[2] * e2[1];
      const ny = e1[2] * e2[0] - e1[0] * e2[2];
      const nz = e1[0] * e2[1] - e1[1] * e2[0];
      const area2 = Math.hypot(nx, ny, nz);
      // Ray nearly in the triangle's plane: the answer is too close to call.
      if (Math.abs(det) <= 1e-9 * area2 * dl) {
        const off = Math.abs(nx * (ray.ox - a[0]) + ny * (ray.oy - a[1]) + nz * (ray.oz - a[2])) / area2;
        if (off < 1e-6) ambiguous = true;
        continue;
      }
      const tx = ray.ox - a[0],
        ty = ray.oy - a[1],
        tz = ray.oz - a[2];
      const u = (tx * px + ty * py + tz * pz) / det;
      const qx = ty * e1[2] - tz * e1[1];
      const qy = tz * e1[0] - tx * e1[2];
      const qz = tx * e1[1] - ty * e1[0];
      const v = (ray.dx * qx + ray.dy * qy + ray.dz * qz) / det;
      const t = (e2[0] * qx + e2[1] * qy + e2[2] * qz) / det;
      const margin = Math.min(u, v, 1 - u - v);
      const eps = TIE_MARGIN * Math.max(1, Math.abs(t));
      if (margin <= -EDGE_MARGIN || !(t >= ray.tMin - eps && t <= ray.tMax + eps)) continue;
      const robust = margin >= EDGE_MARGIN && t >= ray.tMin + eps && t <= ray.tMax - eps;
      cands.push({ t, instance: i, prim: tri, robust });
    }
  }
  cands.sort((x, y) => x.t - y.t);
  if (cands.length === 0) return { t: Infinity, instance: -1, prim: -1, ambiguous };
  const first = cands[0];
  const tie = cands.length > 1 && cands[1].t - first.t <= TIE_MARGIN * Math.max(1, Math.abs(first.t));
  return { t: first.t, instance: first.instance, prim: first.prim, ambiguous: ambiguous || !first.robust || tie };
}

/** A ray aimed at an interior point of a random instance's random triangle (world space), from a random origin. */
export function aimedRay(scene: InstanceScene, seed: number): Ray {
  const r = mulberry32(seed);
  const i = Math.floor(r() * scene.count);
  const mesh = scene.blases[scene.blasOf[i]].mesh;
  const nt = mesh.indices ? mesh.indices.length / 3 : mesh.positions.length / 9;
  const tri = Math.floor(r() * nt);
  const a = [0, 0, 0],
    b = [0, 0, 0],
    c = [0, 0, 0];
  worldVertex(scene, i, mesh, tri, 0, a);
  worldVertex(scene, i, mesh, tri, 1, b);
  worldVertex(scene, i, mesh, tri, 2, c);
  let u = 0.05 + 0.9 * r();
  let v = 0.05 + 0.9 * r();
  if (u + v > 0.95) {
    u = 0.95 - u;
    v = 0.95 - v;
    if (u < 0.02) u = 0.02;
    if (v < 0.02) v = 0.02;
  }
  const p = [0, 1, 2].map((k) => a[k] + u * (b[k] - a[k]) + v * (c[k] - a[k]));
  const o = [(r() - 0.5) * 30, (r() - 0.5) * 30, (r() - 0.5) * 30];
  return { ox: o[0], oy: o[1], oz: o[2], dx: p[0] - o[0], dy: p[1] - o[1], dz: p[2] - o[2], tMin: 0, tMax: Infinity };
}

/** A free ray: random origin and direction. */
export function freeRay(seed: number): Ray {
  const r = mulberry32(seed);
  return {
    ox: (r() - 0.5) * 24,
    oy: (r() - 0.5) * 24,
    oz: (r() - 0.5) * 24,
    dx: r() - 0.5,
    dy: r() - 0.5,
    dz: r() - 0.5,
    tMin: 0,
    tMax: Infinity,
  };
}

export function blasOf(mesh: Mesh): Blas {
  return { bvh: buildBVH(mesh, { maxLeafSize: 2 }), mesh };
}

const STRATEGIES = ['median', 'sah-sweep', 'sah-binned', 'lbvh'] as const;

/** Random scenes: 1-3 BLASes of shaped soups, 1-24 instances each with a random transform. */
export function sceneArbWith(builder?: TlasBuilder): fc.Arbitrary<InstanceScene> {
  return fc
    .record({
      meshSeeds: fc.array(fc.integer({ min: 1, max: 1e6 }), { minLength: 1, maxLength: 3 }),
      instances: fc.array(fc.tuple(fc.nat(2), transformArb), { minLength: 1, maxLength: 24 }),
      strategy: fc.constantFrom(...STRATEGIES),
      leaf: fc.integer({ min: 1, max: 3 }),
    })
    .map(({ meshSeeds, instances, strategy, leaf }) => {
      const blases = meshSeeds.map((s, k) => blasOf(shapedSoup(3 + (s % 9) + k, s)));
      return createInstanceScene(
        blases,
        instances.map(([b]) => b % blases.length),
        instances.flatMap(([, m]) => m),
        { strategy, maxLeafSize: leaf },
        builder,
      );
    });
}
export const sceneArb = sceneArbWith();

/**
 * The oracle for refit: each node's box computed afresh from the triangles under it (the leaf ranges of its
 * subtree, found by walking the subtree), nothing shared with refitBounds' bottom-up sweep.
 */
export function freshBoxes(bvh: BVH, mesh: Mesh): Float32Array {
  const out = new Float32Array(bvh.nodeCount * 6);
  const p = mesh.positions;
  const ix = mesh.indices;
  for (let n = 0; n < bvh.nodeCount; n++) {
    const box = [Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity];
    const stack = [n];
    while (stack.length > 0) {
      const m = stack.pop() as number;
      const meta = bvh.u32[m * NODE_WORDS + 7];
      if (meta < 4) {
        stack.push(m + 1, bvh.u32[m * NODE_WORDS + 6]);
        continue;
      }
      const first = bvh.u32[m * NODE_WORDS + 6];
      for (let k = first; k < first + (meta >>> 2); k++) {
        const t = bvh.primIndices[k];
        for (let c = 0; c < 3; c++) {
          const v = ix ? 3 * ix[3 * t + c] : 9 * t + 3 * c;
          for (let r = 0; r < 3; r++) {
            box[r] = Math.min(box[r], p[v + r]);
            box[3 + r] = Math.max(box[3 + r], p[v + r]);
          }
        }
      }
    }
    out.set(box, 6 * n);
  }
  return out;
}

export function nodeBoxes(bvh: BVH): Float32Array {
  const out = new Float32Array(bvh.nodeCount * 6);
  for (let n = 0; n < bvh.nodeCount; n++) out.set(bvh.f32.subarray(n * NODE_WORDS, n * NODE_WORDS + 6), 6 * n);
  return out;
}
