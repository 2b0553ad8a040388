/**
 * Shared machinery of the hard-case suite: the builder x triangle-test matrix every case runs on, and
 * helpers (cached trees per mesh and strategy, ray constructors and printing).
 */
import { buildBVH, type Hit } from '../../src/core/index';
import type { RefRay } from '../../src/core/testing';
import type { BuildOptions, BVH, Mesh, Strategy, TriangleTest } from '../../src/core/types';

export const STRATEGIES: Strategy[] = ['median', 'sah-sweep', 'sah-binned', 'lbvh'];
export const TRIANGLE_TESTS: TriangleTest[] = ['watertight', 'moller'];

export interface Config {
  strategy: Strategy;
  triangle: TriangleTest;
  /** "strategy/triangle", the tail of every case name. */
  name: string;
}

export const CONFIGS: Config[] = STRATEGIES.flatMap((strategy) =>
  TRIANGLE_TESTS.map((triangle) => ({ strategy, triangle, name: `${strategy}/${triangle}` })),
);

/** One tree per (mesh, strategy, leaf size), built once and shared by the triangle tests. */
const treeCache = new WeakMap<Mesh, Map<string, BVH>>();
export function treeFor(mesh: Mesh, strategy: Strategy, extra: BuildOptions = {}): BVH {
  let m = treeCache.get(mesh);
  if (!m) treeCache.set(mesh, (m = new Map()));
  const key = `${strategy}:${JSON.stringify(extra)}`;
  let bvh = m.get(key);
  if (!bvh) m.set(key, (bvh = buildBVH(mesh, { strategy, ...extra })));
  return bvh;
}

export const newHit = (): Hit => ({ t: Infinity, prim: -1, u: 0, v: 0 });

export function fmtRay(r: RefRay): string {
  return `o=(${r.ox}, ${r.oy}, ${r.oz}) d=(${r.dx}, ${r.dy}, ${r.dz}) t=[${r.tMin}, ${r.tMax}]`;
}

export const ray = (
  ox: number,
  oy: number,
  oz: number,
  dx: number,
  dy: number,
  dz: number,
  tMin = 0,
  tMax = Infinity,
): RefRay => ({ ox, oy, oz, dx, dy, dz, tMin, tMax });
