/**
 * Brute-force references for collision, culling and nearest point (every triangle or every pair, input order), for
 * the tests and the counts the page compares against. They use the same per-triangle functions as the tree queries
 * (trianglesIntersect, transformPoint, classifyBox on triangleBox, closestPointOnTriangle), so a tree query must
 * return exactly these answers; the per-triangle functions themselves are checked against independent oracles.
 */
import { triangleCountOf } from '../validate';
import type { Mesh } from '../types';
import { transformPoint, type Transform3x4 } from './collide';
import { classifyBox, triangleBox } from './cull';
import { closestPointOnTriangle, type NearestHit } from './nearest';
import { trianglesIntersect } from './tri-tri';

/** Triangle t's vertices (9 numbers) into out, optionally transformed. */
function triangleOf(mesh: Mesh, t: number, transform: Transform3x4 | null, out: Float64Array): void {
  const p = mesh.positions;
  const ix = mesh.indices;
  for (let k = 0; k < 3; k++) {
    const v = ix ? ix[3 * t + k] : 3 * t + k;
    if (transform === null) {
      out[3 * k] = p[3 * v];
      out[3 * k + 1] = p[3 * v + 1];
      out[3 * k + 2] = p[3 * v + 2];
    } else transformPoint(transform, p[3 * v], p[3 * v + 1], p[3 * v + 2], out, 3 * k);
  }
}

/** Every intersecting pair [i, j] (i in A, j in B placed by transform), sorted, as a flat array. O(n m). */
export function bruteForceCollide(meshA: Mesh, meshB: Mesh, transform: Transform3x4 | null): Uint32Array {
  const na = triangleCountOf(meshA);
  const nb = triangleCountOf(meshB);
  const ta = new Float64Array(9 * na);
  const tb = new Float64Array(9 * nb);
  const tmp = new Float64Array(9);
  for (let i = 0; i < na; i++) {
    triangleOf(meshA, i, null, tmp);
    ta.set(tmp, 9 * i);
  }
  for (let j = 0; j < nb; j++) {
    triangleOf(meshB, j, transform, tmp);
    tb.set(tmp, 9 * j);
  }
  const out: number[] = [];
  for (let i = 0; i < na; i++)
    for (let j = 0; j < nb; j++) if (trianglesIntersect(ta, 9 * i, tb, 9 * j)) out.push(i, j);
  return new Uint32Array(out);
}

/** Triangles whose own box is not wholly outside any plane, ascending. */
export function bruteForceCull(mesh: Mesh, planes: ArrayLike<number>): Uint32Array {
  const n = triangleCountOf(mesh);
  const tri = new Float64Array(9);
  const box = new Float64Array(6);
  const out: number[] = [];
  for (let t = 0; t < n; t++) {
    triangleOf(mesh, t, null, tri);
    triangleBox(tri, 0, box);
    if (classifyBox(planes, box, 0) < 0) out.push(t);
  }
  return new Uint32Array(out);
}

/** Nearest triangle by testing all (ties: lowest index); same contract as nearestPoint. */
export function bruteForceNearest(
  mesh: Mesh,
  px: number,
  py: number,
  pz: number,
  hit: NearestHit,
  maxDistance = Infinity,
): boolean {
  const n = triangleCountOf(mesh);
  const tri = new Float64Array(9);
  const pt = new Float64Array(3);
  let best2 = maxDistance * maxDistance;
  hit.prim = -1;
  hit.distance = Infinity;
  hit.x = hit.y = hit.z = NaN;
  for (let t = 0; t < n; t++) {
    triangleOf(mesh, t, null, tri);
    const d2 = closestPointOnTriangle(tri, 0, px, py, pz, pt);
    if (d2 < best2 || (d2 === best2 && hit.prim < 0)) {
      best2 = d2;
      hit.prim = t;
      hit.distance = Math.sqrt(d2);
      hit.x = pt[0];
      hit.y = pt[1];
      hit.z = pt[2];
    }
  }
  return hit.prim >= 0;
}

/** Every triangle with squared distance <= radius^2, ascending. */
export function bruteForceWithin(mesh: Mesh, px: number, py: number, pz: number, radius: number): Uint32Array {
  const n = triangleCountOf(mesh);
  const tri = new Float64Array(9);
  const pt = new Float64Array(3);
  const r2 = radius * radius;
  const out: number[] = [];
  for (let t = 0; t < n; t++) {
    triangleOf(mesh, t, null, tri);
    if (closestPointOnTriangle(tri, 0, px, py, pz, pt) <= r2) out.push(t);
  }
  return new Uint32Array(out);
}
