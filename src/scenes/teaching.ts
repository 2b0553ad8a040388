/**
 * Procedural teaching scenes: a few dozen primitives each, small enough that every box of the tree can be
 * read on screen, and each shaped to show one idea (the slab test in 2D, scattered objects, a cluster with an
 * outlier that drags a median split, triangles sharing one centroid, long slivers, edges shared exactly on box
 * edges, staggered bars that make a median split's children overlap). All are seeded and
 * deterministic, and each fits inside its documented box TEACHING_BOUNDS (y = 0 exactly for the flat scene).
 * Pure TypeScript: no three.js, no DOM.
 */
import type { Mesh } from '../core/types';
import { between, seededRandom, type Random } from './random';

export type TeachingKind =
  'flat' | 'scattered' | 'cluster-outlier' | 'centroid-fan' | 'slivers' | 'shared-edges' | 'staggered-bars';

/** Every teaching scene lies inside this box: [minX, minY, minZ, maxX, maxY, maxZ]. */
export const TEACHING_BOUNDS: readonly number[] = [-1, -1, -1, 1, 1, 1];

/** Triangle count of each teaching scene (documented here, checked by tests/unit/scenes-generators.test.ts). */
export const TEACHING_TRIANGLES: Readonly<Record<TeachingKind, number>> = {
  flat: 24,
  scattered: 80,
  'cluster-outlier': 128,
  'centroid-fan': 32,
  slivers: 32,
  'shared-edges': 64,
  'staggered-bars': 16,
};

/** Accumulates vertices and triangles into growable plain arrays, then packs them into a Mesh. */
class MeshWriter {
  private readonly p: number[] = [];
  private readonly idx: number[] = [];

  vertex(x: number, y: number, z: number): number {
    this.p.push(x, y, z);
    return this.p.length / 3 - 1;
  }

  triangle(a: number, b: number, c: number): void {
    this.idx.push(a, b, c);
  }

  toMesh(): Mesh {
    return { positions: new Float32Array(this.p), indices: new Uint32Array(this.idx) };
  }
}

/** A small triangle around (cx, cz) in the plane y = 0, counter-clockwise seen from +y. */
function flatTriangle(w: MeshWriter, rand: Random, cx: number, cz: number, radius: number): void {
  const start = between(rand, 0, 2 * Math.PI);
  const ids: number[] = [];
  for (let k = 0; k < 3; k++) {
    // Uneven angles so the triangles are not all equilateral (more interesting boxes).
    const a = start - k * ((2 * Math.PI) / 3) + between(rand, -0.35, 0.35);
    const r = radius * between(rand, 0.6, 1);
    ids.push(w.vertex(cx + r * Math.cos(a), 0, cz + r * Math.sin(a)));
  }
  w.triangle(ids[0], ids[1], ids[2]);
}

/** Triangles in one plane (y = 0), on a jittered 6 x 4 grid: the tree is a 2D picture, seen from above. */
function flat(rand: Random): Mesh {
  const w = new MeshWriter();
  const cols = 6;
  const rows = 4;
  for (let j = 0; j < rows; j++) {
    for (let i = 0; i < cols; i++) {
      const cx = -0.8 + (1.6 * (i + 0.5)) / cols + between(rand, -0.06, 0.06);
      const cz = -0.75 + (1.5 * (j + 0.5)) / rows + between(rand, -0.05, 0.05);
      flatTriangle(w, rand, cx, cz, between(rand, 0.06, 0.12));
    }
  }
  return w.toMesh();
}

/** A closed tetrahedron (4 triangles) of size ~`size` around (cx, cy, cz). */
function tetrahedron(w: MeshWriter, rand: Random, cx: number, cy: number, cz: number, size: number): void {
  const corners = [
    [1, 1, 1],
    [1, -1, -1],
    [-1, 1, -1],
    [-1, -1, 1],
  ];
  const ids = corners.map(([x, y, z]) =>
    w.vertex(
      cx + size * (x * 0.577 + between(rand, -0.15, 0.15)),
      cy + size * (y * 0.577 + between(rand, -0.15, 0.15)),
      cz + size * (z * 0.577 + between(rand, -0.15, 0.15)),
    ),
  );
  w.triangle(ids[0], ids[1], ids[2]);
  w.triangle(ids[0], ids[3], ids[1]);
  w.triangle(ids[0], ids[2], ids[3]);
  w.triangle(ids[1], ids[3], ids[2]);
}

/** 20 small tetrahedra scattered through the cube. */
function scattered(rand: Random): Mesh {
  const w = new MeshWriter();
  for (let i = 0; i < 20; i++) {
    const s = between(rand, 0.06, 0.14);
    // Centres kept 0.2 from the faces: a tetrahedron reaches at most size * (0.577 + 0.15) < 0.11 from its centre.
    tetrahedron(w, rand, between(rand, -0.8, 0.8), between(rand, -0.8, 0.8), between(rand, -0.8, 0.8), s);
  }
  return w.toMesh();
}

/** 31 tetrahedra packed near one corner plus one far outlier at the opposite corner. */
function clusterOutlier(rand: Random): Mesh {
  const w = new MeshWriter();
  for (let i = 0; i < 31; i++) {
    // Uniform in a ball of radius 0.22 around (-0.65, -0.65, -0.65) (rejection sampling, seeded, so deterministic).
    let x: number, y: number, z: number;
    do {
      x = between(rand, -1, 1);
      y = between(rand, -1, 1);
      z = between(rand, -1, 1);
    } while (x * x + y * y + z * z > 1);
    tetrahedron(w, rand, -0.65 + 0.22 * x, -0.65 + 0.22 * y, -0.65 + 0.22 * z, 0.05);
  }
  tetrahedron(w, rand, 0.85, 0.85, 0.85, 0.08);
  return w.toMesh();
}

/**
 * 32 triangles whose vertex mean AND bounding-box centre are both exactly the origin: per axis the three
 * vertices take the values {s, -s, 0} (negation is exact in floating point). Every centroid-based split
 * (median, SAH bins, Morton codes) sees one point and must fall back.
 */
function centroidFan(rand: Random): Mesh {
  const w = new MeshWriter();
  for (let i = 0; i < 32; i++) {
    const mag = [between(rand, 0.25, 1), between(rand, 0.25, 1), between(rand, 0.25, 1)];
    const sign = [rand() < 0.5 ? -1 : 1, rand() < 0.5 ? -1 : 1, rand() < 0.5 ? -1 : 1];
    // Vertex k gets +s on axis k, -s on axis k+1, 0 on axis k+2 (a cyclic pattern, then the axes are shuffled).
    const perm = [0, 1, 2];
    for (let k = 2; k > 0; k--) {
      const j = Math.floor(rand() * (k + 1));
      [perm[k], perm[j]] = [perm[j], perm[k]];
    }
    const ids: number[] = [];
    for (let k = 0; k < 3; k++) {
      const v = [0, 0, 0];
      const plus = (k + 0) % 3;
      const minus = (k + 1) % 3;
      v[perm[plus]] = sign[plus] * mag[plus];
      v[perm[minus]] = -sign[minus] * mag[minus];
      // Round through float32 first so the stored values are exactly +s and -s.
      ids.push(w.vertex(Math.fround(v[0]), Math.fround(v[1]), Math.fround(v[2])));
    }
    w.triangle(ids[0], ids[1], ids[2]);
  }
  return w.toMesh();
}

/** 32 long, thin triangles (length >= 1.2, width 0.03..0.05: thin, yet still visible) crossing the cube. */
function slivers(rand: Random): Mesh {
  const w = new MeshWriter();
  for (let i = 0; i < 32; i++) {
    let p: number[], q: number[], len: number;
    do {
      p = [between(rand, -0.94, 0.94), between(rand, -0.94, 0.94), between(rand, -0.94, 0.94)];
      q = [between(rand, -0.94, 0.94), between(rand, -0.94, 0.94), between(rand, -0.94, 0.94)];
      len = Math.hypot(q[0] - p[0], q[1] - p[1], q[2] - p[2]);
    } while (len < 1.2);
    // The third vertex sits 0.03..0.05 away from p along a random direction (at most 0.05 per axis: stays inside).
    const off = [between(rand, -1, 1), between(rand, -1, 1), between(rand, -1, 1)];
    const offLen = Math.hypot(off[0], off[1], off[2]) || 1;
    const width = between(rand, 0.03, 0.05);
    const a = w.vertex(p[0], p[1], p[2]);
    const b = w.vertex(q[0], q[1], q[2]);
    const c = w.vertex(
      p[0] + (off[0] / offLen) * width,
      p[1] + (off[1] / offLen) * width,
      p[2] + (off[2] / offLen) * width,
    );
    w.triangle(a, b, c);
  }
  return w.toMesh();
}

/**
 * A corrugated sheet: 8 x 4 quads, two triangles each (64), over a seeded irregular grid in x and z; the vertex
 * columns alternate between y = 0 (valleys) and a seeded ridge height. Every ridge and valley is a straight edge
 * along z shared by two triangles of neighbouring columns, and it lies exactly on an edge of each of their boxes
 * (their max x or min x, and their max or min y): with leaves of one triangle, a ray aimed at a ridge meets each box
 * exactly at its edge, where the slab test's rounding decides. The quads' diagonals are shared edges too (inside
 * the box), where a triangle test that is not watertight can let a ray through.
 */
function sharedEdges(rand: Random): Mesh {
  const w = new MeshWriter();
  const cols = 8;
  const rows = 4;
  const xs: number[] = [];
  for (let i = 0; i <= cols; i++)
    xs.push(Math.fround(-0.9 + (1.8 * i) / cols + (i > 0 && i < cols ? between(rand, -0.05, 0.05) : 0)));
  const zs: number[] = [];
  for (let j = 0; j <= rows; j++)
    zs.push(Math.fround(-0.6 + (1.2 * j) / rows + (j > 0 && j < rows ? between(rand, -0.05, 0.05) : 0)));
  const ys = xs.map((_, i) => (i % 2 === 1 ? Math.fround(between(rand, 0.25, 0.35)) : 0));
  const id: number[][] = [];
  for (let i = 0; i <= cols; i++) {
    id.push([]);
    for (let j = 0; j <= rows; j++) id[i].push(w.vertex(xs[i], ys[i], zs[j]));
  }
  for (let i = 0; i < cols; i++)
    for (let j = 0; j < rows; j++) {
      // Alternate the diagonal so the shared diagonals run both ways.
      if ((i + j) % 2 === 0) {
        w.triangle(id[i][j], id[i][j + 1], id[i + 1][j + 1]);
        w.triangle(id[i][j], id[i + 1][j + 1], id[i + 1][j]);
      } else {
        w.triangle(id[i][j], id[i][j + 1], id[i + 1][j]);
        w.triangle(id[i + 1][j], id[i][j + 1], id[i + 1][j + 1]);
      }
    }
  return w.toMesh();
}

/**
 * 16 long thin bars lying along x in the plane y = 0, stacked in z (rows 0.03 apart) and staggered in x: their
 * centres spread wider in x (about 0.9) than in z (0.45), so a median split picks x and cuts through the bars,
 * giving two children that each span almost the whole scene (overlapping siblings); a split in z separates them
 * cleanly, and the SAH finds it.
 */
function staggeredBars(rand: Random): Mesh {
  const w = new MeshWriter();
  const rows = 16;
  for (let j = 0; j < rows; j++) {
    const z = -0.225 + (0.45 * j) / (rows - 1);
    const cx = between(rand, -0.45, 0.45);
    const half = between(rand, 0.4, 0.5);
    const width = between(rand, 0.012, 0.018);
    const a = w.vertex(cx - half, 0, z - width / 2);
    const b = w.vertex(cx + half, 0, z);
    const c = w.vertex(cx - half, 0, z + width / 2);
    w.triangle(a, c, b);
  }
  return w.toMesh();
}

const GENERATORS: Record<TeachingKind, (rand: Random) => Mesh> = {
  flat,
  scattered,
  'cluster-outlier': clusterOutlier,
  'centroid-fan': centroidFan,
  slivers,
  'shared-edges': sharedEdges,
  'staggered-bars': staggeredBars,
};

/** Generates a teaching scene; the same kind and seed always give the same mesh. */
export function teachingMesh(kind: TeachingKind, seed: number): Mesh {
  return GENERATORS[kind](seededRandom(seed));
}
