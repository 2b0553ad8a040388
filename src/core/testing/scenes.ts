/**
 * Generated scenes for the numerics suite, the accuracy benchmark and (later) the app's teaching
 * scenes: closed meshes (tessellated cube, icosphere, torus), the shared-centroid fan, slivers,
 * degenerate mixes and random soups, plus the rays aimed exactly at their edges and vertices.
 * Pure TypeScript, deterministic (seeded PRNG), no DOM and no three.js.
 */

import { mulberry32 } from '../random';
import type { Mesh } from '../types';
import type { RefRay } from './reference';

/** Small seeded PRNG (mulberry32): deterministic scenes across runs and machines. */
export const makeRng = mulberry32;

export function meshFrom(positions: ArrayLike<number>, indices: ArrayLike<number> | null): Mesh {
  return { positions: Float32Array.from(positions), indices: indices ? Uint32Array.from(indices) : null };
}

/** A copy of `mesh` with every coordinate scaled by `s` then offset by (tx, ty, tz), rounded to f32. */
export function transformMesh(mesh: Mesh, s: number, tx = 0, ty = 0, tz = 0): Mesh {
  const p = mesh.positions;
  const out = new Float32Array(p.length);
  for (let i = 0; i < p.length; i += 3) {
    out[i] = p[i] * s + tx;
    out[i + 1] = p[i + 1] * s + ty;
    out[i + 2] = p[i + 2] * s + tz;
  }
  return { positions: out, indices: mesh.indices ? mesh.indices.slice() : null };
}

/** Concatenate meshes into one indexed mesh (non-indexed inputs are indexed 0..n-1). */
export function mergeMeshes(meshes: Mesh[]): Mesh {
  let vCount = 0,
    iCount = 0;
  for (const m of meshes) {
    vCount += m.positions.length;
    iCount += m.indices ? m.indices.length : m.positions.length / 3;
  }
  const positions = new Float32Array(vCount);
  const indices = new Uint32Array(iCount);
  let vo = 0,
    io = 0;
  for (const m of meshes) {
    positions.set(m.positions, vo);
    const base = vo / 3;
    const n = m.indices ? m.indices.length : m.positions.length / 3;
    for (let k = 0; k < n; k++) indices[io + k] = base + (m.indices ? m.indices[k] : k);
    vo += m.positions.length;
    io += n;
  }
  return { positions, indices };
}

/**
 * A closed cube [-h, h]^3 made of n x n quads per face (2 triangles each, outward winding), with
 * vertices shared across faces, so every edge belongs to exactly two triangles.
 * Grid points are exact in f32 when h is a power of two times a small integer and n a power of two.
 */
export function tessellatedCube(n: number, h = 1): Mesh {
  const key = new Map<string, number>();
  const pos: number[] = [];
  const idx: number[] = [];
  const vert = (x: number, y: number, z: number): number => {
    const k = `${x},${y},${z}`;
    let v = key.get(k);
    if (v === undefined) {
      v = pos.length / 3;
      pos.push(((2 * x) / n - 1) * h, ((2 * y) / n - 1) * h, ((2 * z) / n - 1) * h);
      key.set(k, v);
    }
    return v;
  };
  // Each face: a fixed axis at 0 or n, and two free axes (u, v) ordered for outward normals.
  const faces: [number, number, number, number][] = [
    [0, 0, 2, 1], // x = 0, normal -x: u=z, v=y
    [0, n, 1, 2], // x = n, normal +x: u=y, v=z
    [1, 0, 0, 2], // y = 0, normal -y
    [1, n, 2, 0], // y = n, normal +y
    [2, 0, 1, 0], // z = 0, normal -z
    [2, n, 0, 1], // z = n, normal +z
  ];
  const c = [0, 0, 0];
  for (const [axis, value, ua, va] of faces) {
    for (let i = 0; i < n; i++)
      for (let j = 0; j < n; j++) {
        const corner = (du: number, dv: number): number => {
          c[axis] = value;
          c[ua] = i + du;
          c[va] = j + dv;
          return vert(c[0], c[1], c[2]);
        };
        const a = corner(0, 0),
          b = corner(1, 0),
          d = corner(1, 1),
          e = corner(0, 1);
        idx.push(a, b, d, a, d, e);
      }
  }
  return meshFrom(pos, idx);
}

/** A closed icosphere of radius r (subdivided icosahedron, vertices shared through a midpoint cache). */
export function icosphere(subdivisions: number, r = 1): Mesh {
  const t = (1 + Math.sqrt(5)) / 2;
  const pos: number[] = [];
  const addVertex = (x: number, y: number, z: number): number => {
    const l = Math.hypot(x, y, z);
    pos.push((x / l) * r, (y / l) * r, (z / l) * r);
    return pos.length / 3 - 1;
  };
  for (const [x, y, z] of [
    [-1, t, 0],
    [1, t, 0],
    [-1, -t, 0],
    [1, -t, 0],
    [0, -1, t],
    [0, 1, t],
    [0, -1, -t],
    [0, 1, -t],
    [t, 0, -1],
    [t, 0, 1],
    [-t, 0, -1],
    [-t, 0, 1],
  ])
    addVertex(x, y, z);
  // prettier-ignore
  let faces = [0,11,5, 0,5,1, 0,1,7, 0,7,10, 0,10,11, 1,5,9, 5,11,4, 11,10,2, 10,7,6, 7,1,8,
    3,9,4, 3,4,2, 3,2,6, 3,6,8, 3,8,9, 4,9,5, 2,4,11, 6,2,10, 8,6,7, 9,8,1];
  for (let s = 0; s < subdivisions; s++) {
    const cache = new Map<number, number>();
    const mid = (a: number, b: number): number => {
      const k = a < b ? a * 1e6 + b : b * 1e6 + a;
      let m = cache.get(k);
      if (m === undefined) {
        m = addVertex(pos[3 * a] + pos[3 * b], pos[3 * a + 1] + pos[3 * b + 1], pos[3 * a + 2] + pos[3 * b + 2]);
        cache.set(k, m);
      }
      return m;
    };
    const next: number[] = [];
    for (let f = 0; f < faces.length; f += 3) {
      const a = faces[f],
        b = faces[f + 1],
        c = faces[f + 2];
      const ab = mid(a, b),
        bc = mid(b, c),
        ca = mid(c, a);
      next.push(a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca);
    }
    faces = next;
  }
  return meshFrom(pos, faces);
}

/** A closed torus around the z axis (major radius R, tube radius r), nu x nv quads. */
export function torus(nu: number, nv: number, R = 1, r = 0.375): Mesh {
  const pos: number[] = [];
  const idx: number[] = [];
  for (let i = 0; i < nu; i++) {
    const a = (2 * Math.PI * i) / nu;
    for (let j = 0; j < nv; j++) {
      const b = (2 * Math.PI * j) / nv;
      pos.push((R + r * Math.cos(b)) * Math.cos(a), (R + r * Math.cos(b)) * Math.sin(a), r * Math.sin(b));
    }
  }
  const at = (i: number, j: number): number => (i % nu) * nv + (j % nv);
  for (let i = 0; i < nu; i++)
    for (let j = 0; j < nv; j++)
      idx.push(at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j), at(i + 1, j + 1), at(i, j + 1));
  return meshFrom(pos, idx);
}

/** Unique undirected edges of an indexed mesh, as vertex pairs [a0, b0, a1, b1, ...]. */
export function uniqueEdges(mesh: Mesh): Uint32Array {
  if (!mesh.indices) throw new Error('uniqueEdges needs an indexed mesh');
  const seen = new Set<number>();
  const out: number[] = [];
  const ix = mesh.indices;
  const nv = mesh.positions.length / 3;
  for (let f = 0; f < ix.length; f += 3)
    for (let k = 0; k < 3; k++) {
      const a = ix[f + k],
        b = ix[f + ((k + 1) % 3)];
      const lo = Math.min(a, b),
        hi = Math.max(a, b);
      const key = lo * nv + hi;
      if (!seen.has(key)) {
        seen.add(key);
        out.push(lo, hi);
      }
    }
  return Uint32Array.from(out);
}

/** A ray aimed at a target point, with the target at t = 1 (direction = target - origin, float64). */
export interface AimedRay extends RefRay {
  kind: 'edge' | 'vertex';
  /** Vertex index, or first vertex of the edge. */
  a: number;
  /** Second vertex of the edge, or -1. */
  b: number;
}

/**
 * Rays from `origin` aimed exactly (float64) at every vertex and at the points of every edge at the
 * given fractions (0.5 = midpoint; 1/3 is in general not a representable point, so it tests the
 * "between two floats" case). The target sits at t = 1; tMax is Infinity.
 */
export function edgeAndVertexRays(
  mesh: Mesh,
  origin: readonly [number, number, number],
  fractions: readonly number[] = [0.5, 0.25, 1 / 3],
): AimedRay[] {
  const p = mesh.positions;
  const [ox, oy, oz] = origin;
  const rays: AimedRay[] = [];
  const nv = p.length / 3;
  for (let v = 0; v < nv; v++)
    rays.push({
      ox,
      oy,
      oz,
      dx: p[3 * v] - ox,
      dy: p[3 * v + 1] - oy,
      dz: p[3 * v + 2] - oz,
      tMin: 0,
      tMax: Infinity,
      kind: 'vertex',
      a: v,
      b: -1,
    });
  const edges = uniqueEdges(mesh);
  for (let e = 0; e < edges.length; e += 2) {
    const a = edges[e],
      b = edges[e + 1];
    for (const f of fractions) {
      const tx = p[3 * a] + f * (p[3 * b] - p[3 * a]);
      const ty = p[3 * a + 1] + f * (p[3 * b + 1] - p[3 * a + 1]);
      const tz = p[3 * a + 2] + f * (p[3 * b + 2] - p[3 * a + 2]);
      rays.push({ ox, oy, oz, dx: tx - ox, dy: ty - oy, dz: tz - oz, tMin: 0, tMax: Infinity, kind: 'edge', a, b });
    }
  }
  return rays;
}

/**
 * The fan case: n triangles that all share one centroid c, both as the vertex mean and as the centre of
 * their bounding box (builders split on either), so every centroid-based split finds nothing to split.
 * Per axis, one vertex sits at c and the other two at c +- x (random x and vertex order). Non-indexed.
 */
export function sharedCentroidFan(
  n: number,
  seed = 1,
  c: readonly [number, number, number] = [0.5, 0.25, -0.75],
): Mesh {
  const rng = makeRng(seed);
  const p = new Float32Array(n * 9);
  const perms = [
    [0, 1, 2],
    [0, 2, 1],
    [1, 0, 2],
    [1, 2, 0],
    [2, 0, 1],
    [2, 1, 0],
  ];
  for (let i = 0; i < n; i++)
    for (let axis = 0; axis < 3; axis++) {
      // x in [0.25, 1) on a 2^-20 grid, so c + x and c - x are exact in f32 and the box centre is exactly c
      // (for the default c; keep a custom c on a coarse binary grid too).
      const x = (2 ** 18 + Math.floor(rng() * 3 * 2 ** 18)) * 2 ** -20;
      const perm = perms[Math.floor(rng() * 6)];
      const offsets = [0, x, -x];
      for (let k = 0; k < 3; k++) p[i * 9 + 3 * k + axis] = c[axis] + offsets[perm[k]];
    }
  return { positions: p, indices: null };
}

/**
 * Long thin slivers: n parallel triangles in planes z = k (k = 0..n-1), each of length L along x and
 * width L / aspect along y, staggered in y. Non-indexed.
 */
export function slivers(n: number, aspect = 1e4, L = 1): Mesh {
  const w = L / aspect;
  const p = new Float32Array(n * 9);
  for (let k = 0; k < n; k++) {
    const y = k * w * 0.5;
    p.set([0, y, k, L, y + w * 0.5, k, 0, y + w, k], k * 9);
  }
  return { positions: p, indices: null };
}

/** A triangle soup with random triangles of varying size, non-indexed. */
export function randomSoup(n: number, seed = 1, extent = 1, size = 0.1): Mesh {
  const rng = makeRng(seed);
  const p = new Float32Array(n * 9);
  for (let i = 0; i < n; i++) {
    const cx = (rng() * 2 - 1) * extent,
      cy = (rng() * 2 - 1) * extent,
      cz = (rng() * 2 - 1) * extent;
    const s = size * (0.1 + rng());
    for (let k = 0; k < 3; k++) {
      p[i * 9 + 3 * k] = cx + (rng() * 2 - 1) * s;
      p[i * 9 + 3 * k + 1] = cy + (rng() * 2 - 1) * s;
      p[i * 9 + 3 * k + 2] = cz + (rng() * 2 - 1) * s;
    }
  }
  return { positions: p, indices: null };
}

/** Axis-aligned bounds of a mesh's vertices: [minX, minY, minZ, maxX, maxY, maxZ]. */
export function meshBounds(mesh: Mesh): number[] {
  const b = [Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity];
  const p = mesh.positions;
  for (let i = 0; i < p.length; i += 3)
    for (let k = 0; k < 3; k++) {
      b[k] = Math.min(b[k], p[i + k]);
      b[k + 3] = Math.max(b[k + 3], p[i + k]);
    }
  return b;
}

/**
 * Random rays for a mesh: each aims from a random point on a sphere around the mesh at a random point
 * inside triangle `prim` (so most of them hit something), or, for a fraction `missFraction`, at a random
 * point of the bounding box's surroundings. Returned as a flat Float64Array of (ox, oy, oz, dx, dy, dz)
 * per ray (the batch API's format) and as RefRays with the same values.
 */
export function randomRays(
  mesh: Mesh,
  count: number,
  seed = 7,
  missFraction = 0.2,
): { flat: Float64Array; rays: RefRay[] } {
  const rng = makeRng(seed);
  const b = meshBounds(mesh);
  const cx = (b[0] + b[3]) / 2,
    cy = (b[1] + b[4]) / 2,
    cz = (b[2] + b[5]) / 2;
  const radius = Math.max(Math.hypot(b[3] - b[0], b[4] - b[1], b[5] - b[2]), 1e-30);
  const p = mesh.positions;
  const nTri = mesh.indices ? mesh.indices.length / 3 : p.length / 9;
  const flat = new Float64Array(count * 6);
  const rays: RefRay[] = [];
  for (let r = 0; r < count; r++) {
    // Origin on a sphere of one scene diagonal around the centre.
    const u = rng() * 2 - 1,
      phi = rng() * 2 * Math.PI,
      s = Math.sqrt(1 - u * u);
    const ox = cx + radius * s * Math.cos(phi),
      oy = cy + radius * s * Math.sin(phi),
      oz = cz + radius * u;
    let tx: number, ty: number, tz: number;
    if (rng() < missFraction || nTri === 0) {
      tx = cx + (rng() - 0.5) * radius * 1.5;
      ty = cy + (rng() - 0.5) * radius * 1.5;
      tz = cz + (rng() - 0.5) * radius * 1.5;
    } else {
      const prim = Math.floor(rng() * nTri);
      let w0 = rng(),
        w1 = rng();
      if (w0 + w1 > 1) {
        w0 = 1 - w0;
        w1 = 1 - w1;
      }
      const w2 = 1 - w0 - w1;
      const v = (k: number): number => 3 * (mesh.indices ? mesh.indices[prim * 3 + k] : prim * 3 + k);
      const i0 = v(0),
        i1 = v(1),
        i2 = v(2);
      tx = w0 * p[i0] + w1 * p[i1] + w2 * p[i2];
      ty = w0 * p[i0 + 1] + w1 * p[i1 + 1] + w2 * p[i2 + 1];
      tz = w0 * p[i0 + 2] + w1 * p[i1 + 2] + w2 * p[i2 + 2];
    }
    flat.set([ox, oy, oz, tx - ox, ty - oy, tz - oz], r * 6);
    rays.push({
      ox: flat[r * 6],
      oy: flat[r * 6 + 1],
      oz: flat[r * 6 + 2],
      dx: flat[r * 6 + 3],
      dy: flat[r * 6 + 4],
      dz: flat[r * 6 + 5],
      tMin: 0,
      tMax: Infinity,
    });
  }
  return { flat, rays };
}

/**
 * True when every undirected edge of the indexed mesh is used by exactly two triangles, once in each
 * direction (closed, consistently oriented 2-manifold). Used to check the closed-mesh generators.
 */
export function isClosedOriented(mesh: Mesh): boolean {
  if (!mesh.indices) return false;
  const ix = mesh.indices;
  const nv = mesh.positions.length / 3;
  const directed = new Map<number, number>();
  for (let f = 0; f < ix.length; f += 3)
    for (let k = 0; k < 3; k++) {
      const key = ix[f + k] * nv + ix[f + ((k + 1) % 3)];
      directed.set(key, (directed.get(key) ?? 0) + 1);
    }
  for (const [key, count] of directed) {
    if (count !== 1) return false;
    const a = Math.floor(key / nv),
      b = key % nv;
    if (directed.get(b * nv + a) !== 1) return false;
  }
  return true;
}

/**
 * True when an aimed ray really crosses the surface at its target: every triangle around the target
 * (the two sharing the edge, or the whole star of the vertex) faces the ray the same way (d . N has one
 * strict sign). Otherwise the ray only touches the surface there (a reflex edge seen from inside a
 * non-convex mesh, a silhouette), and going on past the target is the right answer, not a leak.
 */
export function crossesAtTarget(mesh: Mesh, r: AimedRay): boolean {
  if (!mesh.indices) return false;
  const ix = mesh.indices,
    p = mesh.positions;
  let sign = 0;
  for (let f = 0; f < ix.length; f += 3) {
    const has = (v: number): boolean => ix[f] === v || ix[f + 1] === v || ix[f + 2] === v;
    if (!has(r.a) || (r.b >= 0 && !has(r.b))) continue;
    const i0 = 3 * ix[f],
      i1 = 3 * ix[f + 1],
      i2 = 3 * ix[f + 2];
    const e1x = p[i1] - p[i0],
      e1y = p[i1 + 1] - p[i0 + 1],
      e1z = p[i1 + 2] - p[i0 + 2];
    const e2x = p[i2] - p[i0],
      e2y = p[i2 + 1] - p[i0 + 1],
      e2z = p[i2 + 2] - p[i0 + 2];
    const dn = r.dx * (e1y * e2z - e1z * e2y) + r.dy * (e1z * e2x - e1x * e2z) + r.dz * (e1x * e2y - e1y * e2x);
    const s = Math.sign(dn);
    if (s === 0 || (sign !== 0 && s !== sign)) return false;
    sign = s;
  }
  return sign !== 0;
}

/**
 * Rays aimed exactly (float64) at interior edges and interior vertices of any indexed mesh, from random
 * origins at `distance` from their target (target at t = 1), kept only when they really cross the surface
 * there (every triangle around the target faces the ray the same way, see crossesAtTarget). A correct
 * watertight test never lets one through: a miss or a hit beyond t = 1 is a leak. Interior edge = used by
 * exactly two triangles; interior vertex = every edge around it is interior. `vertexFraction` of the rays
 * aim at vertices, the rest at random points of edges. O(triangles) setup, for benchmark-sized meshes.
 */
export function surfaceAimedRays(
  mesh: Mesh,
  count: number,
  seed = 3,
  distance = 0.05,
  vertexFraction = 0.25,
): AimedRay[] {
  if (!mesh.indices) throw new Error('surfaceAimedRays needs an indexed mesh');
  const ix = mesh.indices,
    p = mesh.positions;
  const nv = p.length / 3,
    nt = ix.length / 3;
  // Edges (min vertex, max vertex) in first-use order, with their first two triangles and use count: an
  // open-addressing hash over the vertex pair in typed arrays (Maps of 3 x triangles entries took a second on 200k
  // triangles, most of a comparison's setup).
  const ne = ix.length;
  let size = 1;
  while (size < 2 * ne) size <<= 1;
  const slot = new Int32Array(size).fill(-1);
  const edgeA = new Uint32Array(ne),
    edgeB = new Uint32Array(ne),
    edgeTri = new Int32Array(ne),
    edgeOther = new Int32Array(ne),
    edgeUse = new Uint32Array(ne);
  let edges = 0;
  for (let f = 0; f < nt; f++)
    for (let k = 0; k < 3; k++) {
      const u = ix[3 * f + k],
        w = ix[3 * f + ((k + 1) % 3)];
      const lo = u < w ? u : w,
        hi = u < w ? w : u;
      let h = (Math.imul(lo, 0x9e3779b1) ^ Math.imul(hi, 0x85ebca77)) >>> 0;
      let e: number;
      for (;;) {
        e = slot[h & (size - 1)];
        if (e < 0) {
          e = edges++;
          slot[h & (size - 1)] = e;
          edgeA[e] = lo;
          edgeB[e] = hi;
          break;
        }
        if (edgeA[e] === lo && edgeB[e] === hi) break;
        h++;
      }
      const used = edgeUse[e]++;
      if (used === 0) edgeTri[e] = f;
      else if (used === 1) edgeOther[e] = f;
    }
  const interiorEdges: number[] = [];
  const boundaryVertex = new Uint8Array(nv);
  for (let e = 0; e < edges; e++) {
    if (edgeUse[e] === 2) interiorEdges.push(e);
    else {
      boundaryVertex[edgeA[e]] = 1;
      boundaryVertex[edgeB[e]] = 1;
    }
  }
  // Vertex star in CSR form.
  const starStart = new Uint32Array(nv + 1);
  for (let i = 0; i < ix.length; i++) starStart[ix[i] + 1]++;
  for (let v = 0; v < nv; v++) starStart[v + 1] += starStart[v];
  const star = new Uint32Array(ix.length);
  const fill = starStart.slice(0, nv);
  for (let i = 0; i < ix.length; i++) star[fill[ix[i]]++] = (i / 3) | 0;
  const interiorVertices: number[] = [];
  for (let v = 0; v < nv; v++) if (!boundaryVertex[v] && starStart[v + 1] > starStart[v]) interiorVertices.push(v);

  const b = meshBounds(mesh);
  const r = distance * Math.hypot(b[3] - b[0], b[4] - b[1], b[5] - b[2]);
  const rng = makeRng(seed);
  const faceSign = (f: number, dx: number, dy: number, dz: number): number => {
    const i0 = 3 * ix[3 * f],
      i1 = 3 * ix[3 * f + 1],
      i2 = 3 * ix[3 * f + 2];
    const e1x = p[i1] - p[i0],
      e1y = p[i1 + 1] - p[i0 + 1],
      e1z = p[i1 + 2] - p[i0 + 2];
    const e2x = p[i2] - p[i0],
      e2y = p[i2 + 1] - p[i0 + 1],
      e2z = p[i2 + 2] - p[i0 + 2];
    return Math.sign(dx * (e1y * e2z - e1z * e2y) + dy * (e1z * e2x - e1x * e2z) + dz * (e1x * e2y - e1y * e2x));
  };
  const rays: AimedRay[] = [];
  const canVertex = interiorVertices.length > 0,
    canEdge = interiorEdges.length > 0;
  if (!canVertex && !canEdge) return rays;
  for (let attempt = 0; rays.length < count && attempt < count * 20; attempt++) {
    const vertexRay = canVertex && (!canEdge || rng() < vertexFraction);
    let tx: number, ty: number, tz: number, a: number, bb: number;
    let edge = -1;
    if (vertexRay) {
      a = interiorVertices[Math.floor(rng() * interiorVertices.length)];
      bb = -1;
      tx = p[3 * a];
      ty = p[3 * a + 1];
      tz = p[3 * a + 2];
    } else {
      edge = interiorEdges[Math.floor(rng() * interiorEdges.length)];
      a = edgeA[edge];
      bb = edgeB[edge];
      const f = rng() < 0.5 ? 0.5 : rng();
      tx = p[3 * a] + f * (p[3 * bb] - p[3 * a]);
      ty = p[3 * a + 1] + f * (p[3 * bb + 1] - p[3 * a + 1]);
      tz = p[3 * a + 2] + f * (p[3 * bb + 2] - p[3 * a + 2]);
    }
    const uz = rng() * 2 - 1,
      phi = rng() * 2 * Math.PI,
      s = Math.sqrt(1 - uz * uz);
    const ox = tx + r * s * Math.cos(phi),
      oy = ty + r * s * Math.sin(phi),
      oz = tz + r * uz;
    const dx = tx - ox,
      dy = ty - oy,
      dz = tz - oz;
    let sign = 0,
      crossing = true;
    const check = (f: number): void => {
      const sg = faceSign(f, dx, dy, dz);
      if (sg === 0 || (sign !== 0 && sg !== sign)) crossing = false;
      sign = sg;
    };
    if (vertexRay) for (let k = starStart[a]; k < starStart[a + 1] && crossing; k++) check(star[k]);
    else {
      check(edgeTri[edge]);
      if (crossing) check(edgeOther[edge]);
    }
    if (!crossing) continue;
    rays.push({ ox, oy, oz, dx, dy, dz, tMin: 0, tMax: Infinity, kind: vertexRay ? 'vertex' : 'edge', a, b: bb });
  }
  return rays;
}

/**
 * Close the holes of an oriented indexed mesh: every boundary loop (directed edges without a reverse twin)
 * gets a new vertex at the loop's mean and a fan of triangles over it, wound so the result is closed and
 * consistently oriented (for the npm bunny: 5 holes in its base). Throws when a boundary vertex starts two
 * boundary edges (a non-manifold boundary this simple patcher does not handle).
 */
export function closeHoles(mesh: Mesh): Mesh {
  if (!mesh.indices) throw new Error('closeHoles needs an indexed mesh');
  const ix = mesh.indices;
  const nv = mesh.positions.length / 3;
  const directed = new Set<number>();
  for (let f = 0; f < ix.length; f += 3)
    for (let k = 0; k < 3; k++) directed.add(ix[f + k] * nv + ix[f + ((k + 1) % 3)]);
  const next = new Map<number, number>();
  for (const key of directed) {
    const a = Math.floor(key / nv),
      b = key % nv;
    if (directed.has(b * nv + a)) continue;
    if (next.has(a)) throw new Error(`closeHoles: vertex ${a} starts two boundary edges`);
    next.set(a, b);
  }
  const pos = Array.from(mesh.positions);
  const idx = Array.from(ix);
  const done = new Set<number>();
  for (const start of next.keys()) {
    if (done.has(start)) continue;
    const loop: number[] = [];
    for (let v = start; !done.has(v); v = next.get(v)!) {
      if (!next.has(v)) throw new Error(`closeHoles: boundary loop through vertex ${v} is open`);
      done.add(v);
      loop.push(v);
    }
    let cx = 0,
      cy = 0,
      cz = 0;
    for (const v of loop) {
      cx += pos[3 * v];
      cy += pos[3 * v + 1];
      cz += pos[3 * v + 2];
    }
    const c = pos.length / 3;
    pos.push(cx / loop.length, cy / loop.length, cz / loop.length);
    // The boundary edge a -> b has no twin; the patch triangle (b, a, c) supplies b -> a.
    for (const a of loop) idx.push(next.get(a)!, a, c);
  }
  return meshFrom(pos, idx);
}
