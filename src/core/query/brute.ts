/** Brute-force reference queries (every triangle, input order) used by the tests to check the BVH queries. */
import type { Mesh, TriangleTest } from '../types';
import { intersectRayTriangleMoller, intersectRayTriangleWatertight } from './primitives';
import { PreparedRay, prepareRay } from './ray';
import type { Hit, Ray } from './traverse';

const pr = new PreparedRay();

/** Closest hit by testing every triangle; ties at equal t go to the lowest triangle index. */
export function bruteForceClosestHit(mesh: Mesh, ray: Ray, hit: Hit, triangle: TriangleTest = 'watertight'): boolean {
  hit.t = Infinity;
  hit.prim = -1;
  hit.u = 0;
  hit.v = 0;
  if (!prepareRay(pr, ray.ox, ray.oy, ray.oz, ray.dx, ray.dy, ray.dz, ray.tMin, ray.tMax)) return false;
  const p = mesh.positions;
  const ix = mesh.indices;
  const n = ix ? ix.length / 3 : p.length / 9;
  const moller = triangle === 'moller';
  let best = ray.tMax;
  for (let t = 0; t < n; t++) {
    const a = ix ? 3 * ix[3 * t] : 9 * t;
    const b = ix ? 3 * ix[3 * t + 1] : 9 * t + 3;
    const c = ix ? 3 * ix[3 * t + 2] : 9 * t + 6;
    const ok = moller
      ? intersectRayTriangleMoller(pr, best, p, a, b, c)
      : intersectRayTriangleWatertight(pr, best, p, a, b, c);
    if (ok && (pr.t < best || hit.prim < 0)) {
      best = pr.t;
      hit.t = pr.t;
      hit.prim = t;
      hit.u = pr.u;
      hit.v = pr.v;
    }
  }
  return hit.prim >= 0;
}

/** Any hit by testing every triangle. */
export function bruteForceAnyHit(mesh: Mesh, ray: Ray, triangle: TriangleTest = 'watertight'): boolean {
  const h: Hit = { t: 0, prim: -1, u: 0, v: 0 };
  return bruteForceClosestHit(mesh, ray, h, triangle);
}
