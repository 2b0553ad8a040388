/**
 * Mesh attributes the page would otherwise derive on its main thread (three.js computeVertexNormals and
 * computeBoundingSphere: about 250 ms for the 871k dragon), computed here in the worker and transferred, so the page
 * only uploads them. Same definitions as three.js, so the picture does not change:
 *   normals: per vertex, the sum of the unnormalised face normals (cross products, so larger faces weigh more) of
 *            the triangles using it, normalised; a vertex no triangle uses gets (0, 0, 0).
 *   sphere:  centre = centre of the bounding box of the vertices, radius = the largest distance from it to a vertex.
 *   aim:     what the app's default ray aims at (the centroid nearest the centre), a loop over every triangle.
 */
import type { MeshAttributes } from './protocol';

/** `indices` has 3 entries per triangle (the worker indexes triangle soups before calling this). */
export function meshAttributesOf(positions: Float32Array, indices: Uint32Array): MeshAttributes {
  const normals = new Float32Array(positions.length);
  for (let t = 0; t < indices.length; t += 3) {
    const a = 3 * indices[t];
    const b = 3 * indices[t + 1];
    const c = 3 * indices[t + 2];
    // (c - b) x (a - b), the order three.js uses, so the normals face the same way.
    const ax = positions[a] - positions[b];
    const ay = positions[a + 1] - positions[b + 1];
    const az = positions[a + 2] - positions[b + 2];
    const cx = positions[c] - positions[b];
    const cy = positions[c + 1] - positions[b + 1];
    const cz = positions[c + 2] - positions[b + 2];
    const nx = cy * az - cz * ay;
    const ny = cz * ax - cx * az;
    const nz = cx * ay - cy * ax;
    normals[a] += nx;
    normals[a + 1] += ny;
    normals[a + 2] += nz;
    normals[b] += nx;
    normals[b + 1] += ny;
    normals[b + 2] += nz;
    normals[c] += nx;
    normals[c + 1] += ny;
    normals[c + 2] += nz;
  }
  for (let v = 0; v < normals.length; v += 3) {
    const len = Math.hypot(normals[v], normals[v + 1], normals[v + 2]);
    if (len > 0) {
      normals[v] /= len;
      normals[v + 1] /= len;
      normals[v + 2] /= len;
    }
  }
  const sphere = boundingSphereOf(positions);
  return { normals, sphere, aim: nearestCentroid(positions, indices, sphere.center) };
}

/** Centroid of the triangle whose centroid is nearest to `c` (c itself for a mesh without triangles). */
export function nearestCentroid(
  positions: Float32Array,
  indices: Uint32Array,
  c: [number, number, number],
): [number, number, number] {
  let best: [number, number, number] = [c[0], c[1], c[2]];
  let bestD = Infinity;
  for (let t = 0; t < indices.length; t += 3) {
    const a = 3 * indices[t];
    const b = 3 * indices[t + 1];
    const d = 3 * indices[t + 2];
    const x = (positions[a] + positions[b] + positions[d]) / 3;
    const y = (positions[a + 1] + positions[b + 1] + positions[d + 1]) / 3;
    const z = (positions[a + 2] + positions[b + 2] + positions[d + 2]) / 3;
    const dist = (x - c[0]) ** 2 + (y - c[1]) ** 2 + (z - c[2]) ** 2;
    if (dist < bestD) {
      bestD = dist;
      best = [x, y, z];
    }
  }
  return best;
}

export function boundingSphereOf(positions: Float32Array): MeshAttributes['sphere'] {
  if (positions.length === 0) return { center: [0, 0, 0], radius: 0 };
  let x0 = Infinity;
  let y0 = Infinity;
  let z0 = Infinity;
  let x1 = -Infinity;
  let y1 = -Infinity;
  let z1 = -Infinity;
  for (let i = 0; i < positions.length; i += 3) {
    const x = positions[i];
    const y = positions[i + 1];
    const z = positions[i + 2];
    if (x < x0) x0 = x;
    if (x > x1) x1 = x;
    if (y < y0) y0 = y;
    if (y > y1) y1 = y;
    if (z < z0) z0 = z;
    if (z > z1) z1 = z;
  }
  const cx = (x0 + x1) / 2;
  const cy = (y0 + y1) / 2;
  const cz = (z0 + z1) / 2;
  let r2 = 0;
  for (let i = 0; i < positions.length; i += 3) {
    const dx = positions[i] - cx;
    const dy = positions[i + 1] - cy;
    const dz = positions[i + 2] - cz;
    const d2 = dx * dx + dy * dy + dz * dz;
    if (d2 > r2) r2 = d2;
  }
  return { center: [cx, cy, cz], radius: Math.sqrt(r2) };
}

/** The smallest sphere holding two spheres. */
export function unionSphere(a: MeshAttributes['sphere'], b: MeshAttributes['sphere']): MeshAttributes['sphere'] {
  const d = Math.hypot(b.center[0] - a.center[0], b.center[1] - a.center[1], b.center[2] - a.center[2]);
  if (d + b.radius <= a.radius) return a;
  if (d + a.radius <= b.radius) return b;
  const radius = (d + a.radius + b.radius) / 2;
  const k = (radius - a.radius) / d;
  const center = [0, 1, 2].map((i) => a.center[i] + (b.center[i] - a.center[i]) * k) as [number, number, number];
  return { center, radius };
}
