/** Shared arbitraries and invariant checks for the core's property-based tests (tests/unit/core-*.test.ts). */
import { mulberry32 } from '../../src/core/random';
import fc from 'fast-check';
import { expect } from 'vitest';
import { NODE_WORDS, type BVH, type Hit, type Mesh, type Ray, type Strategy } from '../../src/core/index';

export const STRATEGIES: Strategy[] = ['median', 'sah-sweep', 'sah-binned', 'lbvh'];

/** A coordinate: small integers (ties, shared edges, axis-aligned faces) or arbitrary doubles rounded to f32. */
export const coord = fc.oneof(
  fc.integer({ min: -4, max: 4 }),
  fc.double({ min: -5, max: 5, noNaN: true, noDefaultInfinity: true }).map((x) => Math.fround(x)),
);

/** An indexed mesh: a pool of vertices and triangles indexing it (repeated indices give zero-area triangles). */
export const meshArb: fc.Arbitrary<Mesh> = fc
  .integer({ min: 3, max: 24 })
  .chain((nv) =>
    fc.record({
      verts: fc.array(fc.tuple(coord, coord, coord), { minLength: nv, maxLength: nv }),
      tris: fc.array(fc.tuple(fc.nat(nv - 1), fc.nat(nv - 1), fc.nat(nv - 1)), { minLength: 1, maxLength: 48 }),
    }),
  )
  .map(({ verts, tris }) => ({ positions: new Float32Array(verts.flat()), indices: new Uint32Array(tris.flat()) }));

/** A direction component: often exactly 0 or -0 (axis-parallel rays), else a double. */
const dirComp = fc.oneof(
  fc.constantFrom(0, -0, 1, -1),
  fc.double({ min: -1, max: 1, noNaN: true, noDefaultInfinity: true }),
);

/**
 * Rays: random origin, and either a random direction or one aimed at a vertex / edge point of the mesh (the hard
 * cases: shared edges, vertices, ties).
 */
export function rayArb(mesh: Mesh): fc.Arbitrary<Ray> {
  const nTri = mesh.indices ? mesh.indices.length / 3 : mesh.positions.length / 9;
  const origin = fc.tuple(coord, coord, coord).map(([x, y, z]) => [x * 1.7, y * 1.7, z * 1.7]);
  const free = fc.tuple(origin, dirComp, dirComp, dirComp).map(([o, dx, dy, dz]) => ray(o, [dx, dy, dz]));
  const aimed = fc
    .tuple(origin, fc.nat(Math.max(0, nTri - 1)), fc.nat(2), fc.constantFrom(0, 0.5, 0.25, 1 / 3))
    .map(([o, t, k, w]) => {
      const p = vertexOf(mesh, t, k);
      const q = vertexOf(mesh, t, (k + 1) % 3);
      const target = [p[0] + w * (q[0] - p[0]), p[1] + w * (q[1] - p[1]), p[2] + w * (q[2] - p[2])];
      return ray(o, [target[0] - o[0], target[1] - o[1], target[2] - o[2]]);
    });
  return fc.oneof(free, aimed);
}

function ray(o: number[], d: number[]): Ray {
  return { ox: o[0], oy: o[1], oz: o[2], dx: d[0], dy: d[1], dz: d[2], tMin: 0, tMax: Infinity };
}

export function vertexOf(mesh: Mesh, tri: number, k: number): number[] {
  const v = mesh.indices ? mesh.indices[3 * tri + k] : 3 * tri + k;
  return [mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2]];
}

export function triangleCount(mesh: Mesh): number {
  return mesh.indices ? mesh.indices.length / 3 : mesh.positions.length / 9;
}

/**
 * Structural invariants of a tree: every triangle in exactly one leaf, each leaf box contains its triangles, each
 * child box lies inside its parent, links in range, depth-first layout (left = i + 1, right > i).
 */
export function checkInvariants(bvh: BVH, mesh: Mesh): void {
  // Plain checks that throw with a message: expect() per element is too slow for big trees.
  const fail = (msg: string): never => {
    throw new Error(`BVH invariant broken: ${msg}`);
  };
  const n = triangleCount(mesh);
  if (bvh.triangleCount !== n) fail(`triangleCount ${bvh.triangleCount} != ${n}`);
  if (bvh.primIndices.length !== n) fail(`primIndices length ${bvh.primIndices.length} != ${n}`);
  if (n === 0) {
    if (bvh.nodeCount !== 0) fail('empty mesh with nodes');
    return;
  }
  const { f32, u32 } = bvh;
  if (f32.length !== bvh.nodeCount * NODE_WORDS) fail('buffer size is not nodeCount * 32 bytes');
  const seen = new Uint8Array(n);
  const covered = new Uint8Array(n);
  const reached = new Uint8Array(bvh.nodeCount);
  reached[0] = 1;
  for (let i = 0; i < bvh.nodeCount; i++) {
    if (reached[i] !== 1) fail(`node ${i} reached ${reached[i]} times`);
    const o = i * NODE_WORDS;
    const count = u32[o + 7] >>> 2;
    for (let k = 0; k < 3; k++) if (!(f32[o + k] <= f32[o + 3 + k])) fail(`node ${i} has an inverted box`);
    if (count > 0) {
      if ((u32[o + 7] & 3) !== 3) fail(`leaf ${i} axis bits != 3`);
      const first = u32[o + 6];
      if (first + count > n) fail(`leaf ${i} range out of primIndices`);
      for (let s = first; s < first + count; s++) {
        if (covered[s]++) fail(`primIndices slot ${s} in two leaves`);
        const t = bvh.primIndices[s];
        if (t >= n || seen[t]++) fail(`triangle ${t} in two leaves or out of range`);
        if (s > first && bvh.primIndices[s - 1] >= t) fail(`leaf ${i} not sorted by triangle index`);
        for (let v = 0; v < 3; v++) {
          const p = vertexOf(mesh, t, v);
          for (let k = 0; k < 3; k++) {
            if (!(p[k] >= f32[o + k] && p[k] <= f32[o + 3 + k])) fail(`leaf ${i} box excludes triangle ${t}`);
          }
        }
      }
    } else {
      if ((u32[o + 7] & 3) === 3) fail(`inner node ${i} has axis 3`);
      const r = u32[o + 6];
      if (!(r > i + 1 && r < bvh.nodeCount)) fail(`inner node ${i} right child ${r} out of order`);
      for (const c of [i + 1, r]) {
        reached[c]++;
        const co = c * NODE_WORDS;
        for (let k = 0; k < 3; k++) {
          if (!(f32[co + k] >= f32[o + k] && f32[co + 3 + k] <= f32[o + 3 + k])) fail(`child ${c} outside parent ${i}`);
        }
      }
    }
  }
  for (let t = 0; t < n; t++) if (seen[t] !== 1) fail(`triangle ${t} in no leaf`);
}

/** Depth of the deepest leaf. */
export function treeDepth(bvh: BVH): number {
  if (bvh.nodeCount === 0) return 0;
  const depth = new Int32Array(bvh.nodeCount);
  let max = 0;
  for (let i = 0; i < bvh.nodeCount; i++) {
    const o = i * NODE_WORDS;
    if (bvh.u32[o + 7] >>> 2 === 0) {
      depth[i + 1] = depth[i] + 1;
      depth[bvh.u32[o + 6]] = depth[i] + 1;
    } else max = Math.max(max, depth[i]);
  }
  return max;
}

/** Deterministic PRNG (mulberry32) for non-fast-check randomness in tests. */
export const rng = mulberry32;

export const newHit = (): Hit => ({ t: 0, prim: 0, u: 0, v: 0 });

/**
 * The BVH and brute force run the very same f64 triangle test on the same f32 vertices and the same ray, so the
 * hit they keep must be the same to the bit (t, u, v), not merely close.
 */
export function expectSameClosest(a: Hit, b: Hit): void {
  expect(a.prim).toBe(b.prim);
  if (b.prim >= 0) {
    expect(a.t).toBe(b.t);
    expect(a.u).toBe(b.u);
    expect(a.v).toBe(b.v);
  } else expect(a.t).toBe(Infinity);
}
