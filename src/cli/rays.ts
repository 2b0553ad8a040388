/**
 * Ray sets for the CLI: reading and checking RAYS.json, and the two benchmark sets (a pinhole
 * camera framing the mesh, and seeded incoherent rays from a surrounding sphere into the box).
 * Rays are 6 doubles (origin, direction) per ray in one Float64Array, the layout the engines take: a ray far from
 * the origin keeps its low bits (an f32 origin at 1.5e5 would be rounded to a multiple of 0.0156).
 */
import { mulberry32 } from '../core/random';
import type { Mesh } from '../core/types';
import { CliError } from './errors';

/** Checks parsed RAYS.json (`[[ox,oy,oz,dx,dy,dz], ...]`) and packs it; errors name the bad ray. */
export function packRaysJson(fileName: string, doc: unknown): Float64Array {
  if (!Array.isArray(doc)) throw new CliError(`${fileName}: expected a JSON array of rays [[ox,oy,oz,dx,dy,dz], ...]`);
  const rays = new Float64Array(doc.length * 6);
  for (let i = 0; i < doc.length; i++) {
    const r: unknown = doc[i];
    if (!Array.isArray(r) || r.length !== 6) {
      throw new CliError(`${fileName}: ray ${i} must be an array of 6 numbers [ox,oy,oz,dx,dy,dz]`);
    }
    for (let k = 0; k < 6; k++) {
      const x: unknown = r[k];
      // Any finite double is a ray component, also one beyond the f32 range (the cores compute in f64).
      if (typeof x !== 'number' || !Number.isFinite(x)) {
        throw new CliError(`${fileName}: ray ${i} component ${k} is not a finite number: ${JSON.stringify(x)}`);
      }
      rays[6 * i + k] = x;
    }
    if (rays[6 * i + 3] === 0 && rays[6 * i + 4] === 0 && rays[6 * i + 5] === 0) {
      throw new CliError(`${fileName}: ray ${i} has a zero direction`);
    }
  }
  return rays;
}

/** mulberry32: a small, fast, seeded 32-bit PRNG (uniform in [0, 1)). */
export const seededRandom = mulberry32;

export interface Box {
  min: [number, number, number];
  max: [number, number, number];
}

export function meshBounds(mesh: Mesh): Box {
  const p = mesh.positions;
  const min: [number, number, number] = [Infinity, Infinity, Infinity];
  const max: [number, number, number] = [-Infinity, -Infinity, -Infinity];
  // Only referenced vertices count (indexed meshes may carry unused ones).
  const n = mesh.indices ? mesh.indices.length : p.length / 3;
  for (let k = 0; k < n; k++) {
    const v = mesh.indices ? mesh.indices[k] : k;
    for (let a = 0; a < 3; a++) {
      const c = p[3 * v + a];
      if (c < min[a]) min[a] = c;
      if (c > max[a]) max[a] = c;
    }
  }
  return { min, max };
}

function centerAndDiagonal(box: Box): { c: number[]; diag: number } {
  const c = [0, 1, 2].map((a) => (box.min[a] + box.max[a]) / 2);
  const diag = Math.hypot(box.max[0] - box.min[0], box.max[1] - box.min[1], box.max[2] - box.min[2]);
  return { c, diag };
}

function normalizeInto(out: Float64Array, at: number, dx: number, dy: number, dz: number): void {
  const len = Math.hypot(dx, dy, dz) || 1;
  out[at] = dx / len;
  out[at + 1] = dy / len;
  out[at + 2] = dz / len;
}

/**
 * `count` primary rays of a pinhole camera (60° vertical field of view, square image) placed on an
 * oblique axis so the bounding sphere of `box` fills the view. Directions are unit length.
 */
export function cameraRays(box: Box, count: number): Float64Array {
  const { c, diag } = centerAndDiagonal(box);
  const radius = Math.max(diag / 2, 1e-6);
  const fov = Math.PI / 3;
  const dist = radius / Math.sin(fov / 2);
  // Viewing direction (from the eye to the centre) and an orthonormal image basis.
  const fw = [-0.48, -0.36, -0.8];
  const fl = Math.hypot(fw[0], fw[1], fw[2]);
  const f = fw.map((x) => x / fl);
  const up = [0, 1, 0];
  const r = [f[1] * up[2] - f[2] * up[1], f[2] * up[0] - f[0] * up[2], f[0] * up[1] - f[1] * up[0]];
  const rl = Math.hypot(r[0], r[1], r[2]);
  for (let a = 0; a < 3; a++) r[a] /= rl;
  const u = [r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]];
  const eye = [c[0] - f[0] * dist, c[1] - f[1] * dist, c[2] - f[2] * dist];
  const w = Math.max(1, Math.ceil(Math.sqrt(count)));
  const h = Math.max(1, Math.ceil(count / w));
  const half = Math.tan(fov / 2);
  const rays = new Float64Array(count * 6);
  for (let i = 0; i < count; i++) {
    const px = i % w;
    const py = (i / w) | 0;
    const sx = ((px + 0.5) / w) * 2 - 1;
    const sy = 1 - ((py + 0.5) / h) * 2;
    const o = 6 * i;
    rays[o] = eye[0];
    rays[o + 1] = eye[1];
    rays[o + 2] = eye[2];
    normalizeInto(
      rays,
      o + 3,
      f[0] + half * (sx * r[0] + sy * u[0]),
      f[1] + half * (sx * r[1] + sy * u[1]),
      f[2] + half * (sx * r[2] + sy * u[2]),
    );
  }
  return rays;
}

/**
 * `count` incoherent rays: origins uniform on a sphere of radius = box diagonal around the box
 * centre, each aimed at a uniform random point inside the box. Seeded; directions are unit length.
 */
export function incoherentRays(box: Box, count: number, seed: number): Float64Array {
  const { c, diag } = centerAndDiagonal(box);
  const radius = Math.max(diag, 1e-6);
  const rand = seededRandom(seed);
  const rays = new Float64Array(count * 6);
  for (let i = 0; i < count; i++) {
    // Uniform direction on the sphere: z uniform in [-1, 1], azimuth uniform (Archimedes).
    const z = 2 * rand() - 1;
    const phi = 2 * Math.PI * rand();
    const s = Math.sqrt(1 - z * z);
    const ox = c[0] + radius * s * Math.cos(phi);
    const oy = c[1] + radius * s * Math.sin(phi);
    const oz = c[2] + radius * z;
    const tx = box.min[0] + rand() * (box.max[0] - box.min[0]);
    const ty = box.min[1] + rand() * (box.max[1] - box.min[1]);
    const tz = box.min[2] + rand() * (box.max[2] - box.min[2]);
    const o = 6 * i;
    rays[o] = ox;
    rays[o + 1] = oy;
    rays[o + 2] = oz;
    normalizeInto(rays, o + 3, tx - ox, ty - oy, tz - oz);
  }
  return rays;
}
