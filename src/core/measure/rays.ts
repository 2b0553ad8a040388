/**
 * The ray sets and mesh helpers of the comparison: camera rays of a pinhole view (the page's current view, as the
 * heatmap describes it), a default view for the CLI, rays aimed just across an edge (they should miss that triangle),
 * a vertex weld (the worker holds a triangle soup; the leak rays need shared vertices) and the seeded deformation
 * of refit vs rebuild.
 */
import type { HeatmapRequest } from '../heatmap';
import { mulberry32 } from '../random';
import type { Mesh } from '../types';

/** Axis-aligned bounds of the mesh's vertices, [minX, minY, minZ, maxX, maxY, maxZ]. */
export function positionBounds(positions: Float32Array): number[] {
  const b = [Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity];
  for (let i = 0; i < positions.length; i += 3)
    for (let k = 0; k < 3; k++) {
      const v = positions[i + k];
      if (v < b[k]) b[k] = v;
      if (v > b[k + 3]) b[k + 3] = v;
    }
  return b;
}

/** Camera rays (6 f64 each), pixel centres blended from the four corner directions exactly as computeHeatmap does. */
export function cameraRays(req: HeatmapRequest): Float64Array {
  const { width: w, height: h } = req;
  const c = req.corners;
  const out = new Float64Array(6 * w * h);
  let k = 0;
  for (let j = 0; j < h; j++) {
    const v = (j + 0.5) / h;
    const lx = c[0] + (c[6] - c[0]) * v;
    const ly = c[1] + (c[7] - c[1]) * v;
    const lz = c[2] + (c[8] - c[2]) * v;
    const rx = c[3] + (c[9] - c[3]) * v;
    const ry = c[4] + (c[10] - c[4]) * v;
    const rz = c[5] + (c[11] - c[5]) * v;
    for (let i = 0; i < w; i++) {
      const u = (i + 0.5) / w;
      out[k++] = req.origin[0];
      out[k++] = req.origin[1];
      out[k++] = req.origin[2];
      out[k++] = lx + (rx - lx) * u;
      out[k++] = ly + (ry - ly) * u;
      out[k++] = lz + (rz - lz) * u;
    }
  }
  return out;
}

/**
 * A view for hosts without a camera (the CLI, the bench): from the front-right-above of the bounding box at 1.6
 * diagonals, looking at its centre, 50 degree vertical field of view, the whole mesh in the picture.
 */
export function defaultCamera(mesh: Mesh, width: number, height: number): HeatmapRequest {
  const b = positionBounds(mesh.positions);
  const c = [(b[0] + b[3]) / 2, (b[1] + b[4]) / 2, (b[2] + b[5]) / 2];
  const diag = Math.max(Math.hypot(b[3] - b[0], b[4] - b[1], b[5] - b[2]), 1e-30);
  const look = normalize([-0.4, -0.35, -1]);
  const origin: [number, number, number] = [
    c[0] - 1.6 * diag * look[0],
    c[1] - 1.6 * diag * look[1],
    c[2] - 1.6 * diag * look[2],
  ];
  const right = normalize(cross(look, [0, 1, 0]));
  const up = cross(right, look);
  const th = Math.tan((25 * Math.PI) / 180);
  const tw = (th * width) / height;
  const corner = (sx: number, sy: number): number[] =>
    [0, 1, 2].map((k) => look[k] + sx * tw * right[k] + sy * th * up[k]);
  return { width, height, origin, corners: [...corner(-1, 1), ...corner(1, 1), ...corner(-1, -1), ...corner(1, -1)] };
}

function cross(a: number[], b: number[]): number[] {
  return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
}
function normalize(a: number[]): number[] {
  const l = Math.hypot(a[0], a[1], a[2]);
  return [a[0] / l, a[1] / l, a[2] / l];
}

/**
 * Merges vertices with bit-identical positions (an open-addressing hash over the three f32 bit patterns), keeping
 * the triangle order, so triangle i of the result is triangle i of the input: what turns the worker's triangle soup
 * back into a mesh with shared edges. An indexed input is welded too (split normals leave duplicate positions).
 */
export function weldMesh(mesh: Mesh): Mesh & { indices: Uint32Array } {
  const p = mesh.positions;
  const corners = mesh.indices ? mesh.indices.length : p.length / 3;
  const bits = new Uint32Array(p.buffer, p.byteOffset, p.length);
  let size = 1;
  while (size < 2 * corners) size <<= 1;
  const table = new Int32Array(size).fill(-1);
  const outPos = new Float32Array(3 * corners);
  const indices = new Uint32Array(corners);
  const outBits = new Uint32Array(outPos.buffer);
  let count = 0;
  for (let i = 0; i < corners; i++) {
    const v = mesh.indices ? mesh.indices[i] : i;
    const x = bits[3 * v],
      y = bits[3 * v + 1],
      z = bits[3 * v + 2];
    let h = (Math.imul(x, 0x9e3779b1) ^ Math.imul(y, 0x85ebca77) ^ Math.imul(z, 0xc2b2ae3d)) >>> 0;
    for (;;) {
      const slot = h & (size - 1);
      const e = table[slot];
      if (e < 0) {
        table[slot] = count;
        outBits[3 * count] = x;
        outBits[3 * count + 1] = y;
        outBits[3 * count + 2] = z;
        indices[i] = count++;
        break;
      }
      if (outBits[3 * e] === x && outBits[3 * e + 1] === y && outBits[3 * e + 2] === z) {
        indices[i] = e;
        break;
      }
      h++;
    }
  }
  return { positions: outPos.slice(0, 3 * count), indices };
}

/**
 * Rays that should MISS one triangle: each is aimed (f64) at a point just across an edge of a triangle f, in f's
 * plane, 1e-4 of the edge's length beyond the edge (on the neighbour's side for a shared edge), from a random origin
 * at `distance` (fraction of the diagonal) away. The ray meets f's plane only there, outside f, so reporting f is a
 * false hit whatever else lies along the ray (the right answer is usually the neighbour across the edge). Rays within
 * about 12 degrees of f's plane are not used. Returns
 * the rays (6 f64 each) and the triangle each must not hit.
 */
export function edgeMissRays(
  mesh: Mesh,
  count: number,
  seed = 5,
  distance = 0.05,
): { flat: Float64Array; triangle: Int32Array } {
  const p = mesh.positions;
  const nt = mesh.indices ? mesh.indices.length / 3 : p.length / 9;
  const vi = (f: number, k: number): number => 3 * (mesh.indices ? mesh.indices[3 * f + k] : 3 * f + k);
  if (nt === 0 || count <= 0) return { flat: new Float64Array(0), triangle: new Int32Array(0) };
  const bb = positionBounds(p);
  const r = distance * Math.hypot(bb[3] - bb[0], bb[4] - bb[1], bb[5] - bb[2]);
  const rng = mulberry32(seed);
  const flat = new Float64Array(6 * count);
  const triangle = new Int32Array(count);
  let n = 0;
  for (let attempt = 0; n < count && attempt < 4 * count; attempt++) {
    const f = Math.floor(rng() * nt),
      k = Math.floor(rng() * 3);
    const a = vi(f, k),
      b = vi(f, (k + 1) % 3),
      c = vi(f, (k + 2) % 3);
    const ex = p[b] - p[a],
      ey = p[b + 1] - p[a + 1],
      ez = p[b + 2] - p[a + 2];
    const el = Math.hypot(ex, ey, ez);
    if (!(el > 0)) continue;
    // Outward in-plane direction: away from the third vertex, perpendicular to the edge.
    let wx = p[a] - p[c],
      wy = p[a + 1] - p[c + 1],
      wz = p[a + 2] - p[c + 2];
    const along = (wx * ex + wy * ey + wz * ez) / (el * el);
    wx -= along * ex;
    wy -= along * ey;
    wz -= along * ez;
    const wl = Math.hypot(wx, wy, wz);
    if (!(wl > 0)) continue;
    const s = 0.05 + 0.9 * rng();
    const off = (1e-4 * el) / wl;
    const tx = p[a] + s * ex + off * wx,
      ty = p[a + 1] + s * ey + off * wy,
      tz = p[a + 2] + s * ez + off * wz;
    const uz = rng() * 2 - 1,
      phi = rng() * 2 * Math.PI,
      q = Math.sqrt(1 - uz * uz);
    const ox = tx + r * q * Math.cos(phi),
      oy = ty + r * q * Math.sin(phi),
      oz = tz + r * uz;
    // Grazing rays are left out: there the f32 rounding of the ray moves its crossing of f's plane by more than the
    // offset, and a hit on f may be the right answer for the ray as traced.
    const dx = tx - ox,
      dy = ty - oy,
      dz = tz - oz;
    const nx = ey * wz - ez * wy,
      ny = ez * wx - ex * wz,
      nz = ex * wy - ey * wx;
    if (Math.abs(dx * nx + dy * ny + dz * nz) < 0.2 * Math.hypot(dx, dy, dz) * Math.hypot(nx, ny, nz)) continue;
    flat.set([ox, oy, oz, dx, dy, dz], 6 * n);
    triangle[n++] = f;
  }
  return { flat: flat.slice(0, 6 * n), triangle: triangle.slice(0, n) };
}

/**
 * The seeded deformation of refit vs rebuild: every vertex moves by a smooth field (three sinusoids per axis with
 * seeded directions and phases, about two waves across the mesh), `amplitude` times the diagonal at most. A smooth
 * field (not per-vertex noise) keeps a welded surface closed, and equal positions move equally, so a soup stays
 * crack-free too. Writes into `out` (may be `positions` itself).
 */
export function deformPositions(
  positions: Float32Array,
  amplitude: number,
  seed: number,
  out: Float32Array = new Float32Array(positions.length),
): Float32Array {
  const b = positionBounds(positions);
  const diag = Math.max(Math.hypot(b[3] - b[0], b[4] - b[1], b[5] - b[2]), 1e-30);
  const rng = mulberry32(seed);
  const waves: number[] = [];
  for (let axis = 0; axis < 3; axis++)
    for (let w = 0; w < 3; w++) {
      const d = normalize([rng() - 0.5, rng() - 0.5, rng() - 0.5]);
      const k = (2 * Math.PI * (1 + 2 * rng())) / diag;
      waves.push(d[0] * k, d[1] * k, d[2] * k, 2 * Math.PI * rng());
    }
  const a = (amplitude * diag) / 3;
  for (let i = 0; i < positions.length; i += 3) {
    const x = positions[i],
      y = positions[i + 1],
      z = positions[i + 2];
    for (let axis = 0; axis < 3; axis++) {
      let s = 0;
      for (let w = 0; w < 3; w++) {
        const o = 4 * (3 * axis + w);
        s += Math.sin(waves[o] * x + waves[o + 1] * y + waves[o + 2] * z + waves[o + 3]);
      }
      out[i + axis] = positions[i + axis] + a * s;
    }
  }
  return out;
}
