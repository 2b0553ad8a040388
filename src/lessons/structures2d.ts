/**
 * Small 2D space-partitioning structures for the "BVH vs other structures" lesson, over the flat scene seen from
 * above (x right, z down; triangles as 6 numbers: x0 z0 x1 z1 x2 z2): a kd-tree (axis planes at the median centroid
 * of the cell's triangles, on the cell's longer side), a uniform grid (about one cell per triangle) and a quadtree
 * (the 2D octree: each cell cut into four equal quarters). A triangle is referenced by every cell its interior
 * overlaps, so a triangle that straddles a plane lands in every cell it crosses, unlike a BVH, where each triangle
 * lives in exactly one leaf. Teaching-sized builders, not production ones (no SAH, no spatial splits); the BVH
 * side of the comparison (sibling boxes that overlap) reads the core's tree. Pure functions; no DOM.
 */

/** [minX, minZ, maxX, maxZ] */
export type Rect = [number, number, number, number];

export interface Cell {
  rect: Rect;
  /** Triangles whose interior overlaps the cell. */
  tris: number[];
  depth: number;
}

export interface Partition {
  kind: 'kd' | 'grid' | 'quad';
  /** The leaf cells (for the grid: every cell, empty ones too). */
  cells: Cell[];
  /** Split lines drawn for the picture: [x0, z0, x1, z1] each. */
  lines: Rect[];
}

export interface PartitionCounts {
  /** Cells (leaves) of the structure. */
  cells: number;
  emptyCells: number;
  /** Triangle references summed over the cells. */
  refs: number;
  /** Triangles referenced by more than one cell. */
  straddlers: number;
  /** The most cells one triangle is in. */
  maxCellsPerTri: number;
  /** How many cells each triangle is in. */
  perTri: number[];
}

const triCount = (tris: ArrayLike<number>) => Math.floor(tris.length / 6);

/**
 * Whether a triangle's interior overlaps a rectangle's interior: the clipped polygon (Sutherland-Hodgman against
 * the rectangle's four edges) keeps a positive area. Touching along an edge or at a corner does not count.
 */
export function triOverlapsRect(tris: ArrayLike<number>, t: number, r: Rect): boolean {
  let poly: number[] = [];
  for (let k = 0; k < 3; k++) poly.push(tris[6 * t + 2 * k], tris[6 * t + 2 * k + 1]);
  // Each clip keeps the part with coord * sign <= bound * sign.
  const clips: [number, number, number][] = [
    [0, -1, -r[0]], // x >= minX
    [0, 1, r[2]], // x <= maxX
    [1, -1, -r[1]], // z >= minZ
    [1, 1, r[3]], // z <= maxZ
  ];
  for (const [axis, sign, bound] of clips) {
    const out: number[] = [];
    const m = poly.length / 2;
    for (let i = 0; i < m; i++) {
      const ax = poly[2 * i];
      const az = poly[2 * i + 1];
      const j = (i + 1) % m;
      const bx = poly[2 * j];
      const bz = poly[2 * j + 1];
      const da = sign * (axis === 0 ? ax : az) - bound;
      const db = sign * (axis === 0 ? bx : bz) - bound;
      if (da <= 0) out.push(ax, az);
      if ((da < 0 && db > 0) || (da > 0 && db < 0)) {
        const s = da / (da - db);
        out.push(ax + s * (bx - ax), az + s * (bz - az));
      }
    }
    poly = out;
    if (poly.length < 6) return false;
  }
  let area = 0;
  const m = poly.length / 2;
  for (let i = 0; i < m; i++) {
    const j = (i + 1) % m;
    area += poly[2 * i] * poly[2 * j + 1] - poly[2 * j] * poly[2 * i + 1];
  }
  // Scale-aware: rounding along a shared edge leaves a sliver of area ~1e-16 x extent, not counted; any real overlap
  // (even a corner cut 1e-5 deep) is far above this.
  let ext = 0;
  for (let k = 1; k < 3; k++)
    ext = Math.max(
      ext,
      Math.abs(tris[6 * t + 2 * k] - tris[6 * t]),
      Math.abs(tris[6 * t + 2 * k + 1] - tris[6 * t + 1]),
    );
  return Math.abs(area) > 1e-14 * ext * ext;
}

/** The bounding rectangle of triangles (all of them when `list` is omitted). */
export function boundsOf(tris: ArrayLike<number>, list?: number[]): Rect {
  const r: Rect = [Infinity, Infinity, -Infinity, -Infinity];
  const ids = list ?? Array.from({ length: triCount(tris) }, (_, i) => i);
  for (const t of ids) {
    for (let k = 0; k < 3; k++) {
      const x = tris[6 * t + 2 * k];
      const z = tris[6 * t + 2 * k + 1];
      r[0] = Math.min(r[0], x);
      r[1] = Math.min(r[1], z);
      r[2] = Math.max(r[2], x);
      r[3] = Math.max(r[3], z);
    }
  }
  return r;
}

const centroid = (tris: ArrayLike<number>, t: number, axis: 0 | 1) =>
  (tris[6 * t + axis] + tris[6 * t + 2 + axis] + tris[6 * t + 4 + axis]) / 3;

/**
 * A kd-tree: a cell with more than `leafSize` triangles is cut on its longer side at the median centroid of its
 * triangles (clamped inside the cell); each triangle goes to every side its interior overlaps. A cut that leaves
 * every triangle on both sides does not help and makes a leaf; so does `maxDepth`.
 */
export function buildKdTree2D(tris: ArrayLike<number>, leafSize = 1, maxDepth = 10): Partition {
  const cells: Cell[] = [];
  const lines: Rect[] = [];
  const all = Array.from({ length: triCount(tris) }, (_, i) => i);
  const root = boundsOf(tris);
  const rec = (rect: Rect, list: number[], depth: number) => {
    if (list.length <= leafSize || depth >= maxDepth) {
      cells.push({ rect, tris: list, depth });
      return;
    }
    const axis: 0 | 1 = rect[2] - rect[0] >= rect[3] - rect[1] ? 0 : 1;
    const cs = list.map((t) => centroid(tris, t, axis)).sort((a, b) => a - b);
    const m = cs.length >> 1;
    let cut = 0.5 * (cs[m - 1] + cs[m]);
    const lo = rect[axis];
    const hi = rect[axis + 2];
    if (!(cut > lo && cut < hi)) cut = 0.5 * (lo + hi);
    const left: Rect = [...rect];
    const right: Rect = [...rect];
    left[axis + 2] = cut;
    right[axis] = cut;
    const l = list.filter((t) => triOverlapsRect(tris, t, left));
    const r = list.filter((t) => triOverlapsRect(tris, t, right));
    if (l.length === list.length && r.length === list.length) {
      cells.push({ rect, tris: list, depth });
      return;
    }
    lines.push(axis === 0 ? [cut, rect[1], cut, rect[3]] : [rect[0], cut, rect[2], cut]);
    rec(left, l, depth + 1);
    rec(right, r, depth + 1);
  };
  rec(root, all, 0);
  return { kind: 'kd', cells, lines };
}

/** A uniform grid over the triangles' bounds: about one cell per triangle, square-ish cells. */
export function buildGrid2D(tris: ArrayLike<number>, cellsPerTri = 1): Partition {
  const n = triCount(tris);
  const root = boundsOf(tris);
  const w = root[2] - root[0];
  const h = root[3] - root[1];
  const target = Math.max(1, Math.round(n * cellsPerTri));
  const nx = Math.max(1, Math.round(Math.sqrt((target * w) / Math.max(h, 1e-12))));
  const nz = Math.max(1, Math.round(target / nx));
  const cells: Cell[] = [];
  const lines: Rect[] = [];
  for (let j = 0; j < nz; j++)
    for (let i = 0; i < nx; i++) {
      const rect: Rect = [
        root[0] + (w * i) / nx,
        root[1] + (h * j) / nz,
        i === nx - 1 ? root[2] : root[0] + (w * (i + 1)) / nx,
        j === nz - 1 ? root[3] : root[1] + (h * (j + 1)) / nz,
      ];
      const list: number[] = [];
      for (let t = 0; t < n; t++) if (triOverlapsRect(tris, t, rect)) list.push(t);
      cells.push({ rect, tris: list, depth: 0 });
    }
  for (let i = 1; i < nx; i++) lines.push([cells[i].rect[0], root[1], cells[i].rect[0], root[3]]);
  for (let j = 1; j < nz; j++) lines.push([root[0], cells[j * nx].rect[1], root[2], cells[j * nx].rect[1]]);
  return { kind: 'grid', cells, lines };
}

/** A quadtree (the 2D octree): a cell with more than `leafSize` triangles is cut into four equal quarters. */
export function buildQuadtree2D(tris: ArrayLike<number>, leafSize = 1, maxDepth = 6): Partition {
  const cells: Cell[] = [];
  const lines: Rect[] = [];
  const b = boundsOf(tris);
  const side = Math.max(b[2] - b[0], b[3] - b[1]);
  const root: Rect = [b[0], b[1], b[0] + side, b[1] + side];
  const all = Array.from({ length: triCount(tris) }, (_, i) => i);
  const rec = (rect: Rect, list: number[], depth: number) => {
    if (list.length <= leafSize || depth >= maxDepth) {
      cells.push({ rect, tris: list, depth });
      return;
    }
    const mx = 0.5 * (rect[0] + rect[2]);
    const mz = 0.5 * (rect[1] + rect[3]);
    lines.push([mx, rect[1], mx, rect[3]], [rect[0], mz, rect[2], mz]);
    const quarters: Rect[] = [
      [rect[0], rect[1], mx, mz],
      [mx, rect[1], rect[2], mz],
      [rect[0], mz, mx, rect[3]],
      [mx, mz, rect[2], rect[3]],
    ];
    for (const q of quarters)
      rec(
        q,
        list.filter((t) => triOverlapsRect(tris, t, q)),
        depth + 1,
      );
  };
  rec(root, all, 0);
  return { kind: 'quad', cells, lines };
}

/** References, straddlers and empty cells of a partition. */
export function partitionCounts(p: Partition, triangles: number): PartitionCounts {
  const perTri = new Array<number>(triangles).fill(0);
  let refs = 0;
  let empty = 0;
  for (const c of p.cells) {
    refs += c.tris.length;
    if (c.tris.length === 0) empty++;
    for (const t of c.tris) perTri[t]++;
  }
  return {
    cells: p.cells.length,
    emptyCells: empty,
    refs,
    straddlers: perTri.filter((k) => k > 1).length,
    maxCellsPerTri: Math.max(0, ...perTri),
    perTri,
  };
}

/** Overlap area of two rectangles (0 when they only touch or are apart). */
export function overlapArea(a: Rect, b: Rect): number {
  const w = Math.min(a[2], b[2]) - Math.max(a[0], b[0]);
  const h = Math.min(a[3], b[3]) - Math.max(a[1], b[1]);
  return w > 0 && h > 0 ? w * h : 0;
}

export interface BvhOverlap {
  /** Inner nodes (sibling pairs). */
  pairs: number;
  /** Sibling pairs whose x/z boxes overlap with positive area. */
  overlapping: number;
  /** The overlap rectangles (for the picture) and their depths. */
  rects: { rect: Rect; depth: number }[];
  /** Triangle references in the leaves (each triangle once). */
  refs: number;
  /** Sum of the sibling overlap areas / area of the root box, in percent. */
  overlapPct: number;
}

/**
 * Sibling overlap of a binary tree given per node as x/z boxes (6 floats: min xyz, max xyz), children (-1 for a
 * leaf) and leaf sizes (the facts' tree arrays).
 */
export function bvhOverlap2D(
  bounds: ArrayLike<number>,
  left: ArrayLike<number>,
  right: ArrayLike<number>,
  depth: ArrayLike<number>,
  leafCount: ArrayLike<number>,
): BvhOverlap {
  const rectOf = (i: number): Rect => [bounds[6 * i], bounds[6 * i + 2], bounds[6 * i + 3], bounds[6 * i + 5]];
  let pairs = 0;
  let overlapping = 0;
  let refs = 0;
  let area = 0;
  const rects: { rect: Rect; depth: number }[] = [];
  for (let i = 0; i < left.length; i++) {
    if (left[i] < 0) {
      refs += leafCount[i];
      continue;
    }
    pairs++;
    const a = rectOf(left[i]);
    const b = rectOf(right[i]);
    const o = overlapArea(a, b);
    if (o > 0) {
      overlapping++;
      area += o;
      rects.push({
        rect: [Math.max(a[0], b[0]), Math.max(a[1], b[1]), Math.min(a[2], b[2]), Math.min(a[3], b[3])],
        depth: depth[i],
      });
    }
  }
  const root = left.length > 0 ? rectOf(0) : ([0, 0, 0, 0] as Rect);
  const rootArea = (root[2] - root[0]) * (root[3] - root[1]);
  return { pairs, overlapping, rects, refs, overlapPct: rootArea > 0 ? (100 * area) / rootArea : 0 };
}
