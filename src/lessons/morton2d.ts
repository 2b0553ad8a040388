/**
 * The LBVH lesson's picture in 2D (the flat scene seen from above, x right and z down): each triangle's centroid
 * quantized to a 1024 x 1024 grid over the centroids' bounds, its 20-bit Morton (Z-order) code with the bits of x
 * and z interleaved (x in the higher bit of each pair, as the core's 3D codes put x above y above z), the stable
 * sort by code, and the recursive split of the sorted list at the highest bit where a range's first and last codes
 * differ. On a flat scene (every y equal) the core's 3D codes order the triangles exactly as these 2D codes do, so
 * this is the same tree the core's LBVH builder makes (tests/unit/lessons-structures.test.ts checks it).
 * Pure functions; no DOM.
 */

/** Cells per axis of the quantization grid (10 bits), as in the core (src/core/build/lbvh.ts). */
export const MORTON_CELLS = 1024;
export const MORTON_BITS = 20;

/** Spreads the low 10 bits of v so bit k lands at bit 2k. */
export function spreadBits2(v: number): number {
  v &= 0x3ff;
  v = (v | (v << 8)) & 0x00ff00ff;
  v = (v | (v << 4)) & 0x0f0f0f0f;
  v = (v | (v << 2)) & 0x33333333;
  v = (v | (v << 1)) & 0x55555555;
  return v >>> 0;
}

/** The 2D Morton code of a cell: bit 2k+1 is bit k of qx, bit 2k is bit k of qz. */
export function morton2(qx: number, qz: number): number {
  return ((spreadBits2(qx) << 1) | spreadBits2(qz)) >>> 0;
}

/** Axis of a code bit: 0 (x) for odd bits, 2 (z) for even ones; and the bit of that axis' cell number. */
export function bitAxis(bit: number): { axis: 0 | 2; level: number } {
  return { axis: bit % 2 === 1 ? 0 : 2, level: bit >> 1 };
}

/** One split of the sorted list: the range [first, first + count) splits into nLeft and the rest. */
export interface MortonSplit {
  depth: number;
  first: number;
  count: number;
  nLeft: number;
  /** The highest differing bit, or -1 when all codes of the range are equal (split in the middle). */
  bit: number;
  /** Axis of the bit (0 x, 2 z) and the world coordinate of the cut (the cell boundary the bit stands for). */
  axis: 0 | 2;
  cut: number;
  /** The region the range lies in (world x/z), cut by this split: [minX, minZ, maxX, maxZ]. */
  region: [number, number, number, number];
}

export interface Morton2D {
  /** Centroids, 2 per triangle (x, z), in triangle order. */
  centroids: Float64Array;
  /** Cell of each triangle (qx, qz), in triangle order. */
  cells: Uint32Array;
  /** Code of each triangle, in triangle order. */
  codes: Uint32Array;
  /** Triangle indices sorted by code (stable: equal codes keep triangle order). */
  order: Uint32Array;
  /** Every split down to the leaves, parents before children (depth-first, left first). */
  splits: MortonSplit[];
  /** The grid's origin and cell size per axis (x, z) in world units. */
  origin: [number, number];
  cell: [number, number];
}

/**
 * Morton codes and the LBVH split tree of triangles given by their bounds (6 floats each: min xyz, max xyz, the
 * core's primitive data), leaves of up to `maxLeaf` triangles.
 */
export function morton2D(bounds: ArrayLike<number>, maxLeaf: number): Morton2D {
  const n = Math.floor(bounds.length / 6);
  const centroids = new Float64Array(2 * n);
  let x0 = Infinity,
    x1 = -Infinity,
    z0 = Infinity,
    z1 = -Infinity;
  for (let t = 0; t < n; t++) {
    const cx = 0.5 * (bounds[6 * t] + bounds[6 * t + 3]);
    const cz = 0.5 * (bounds[6 * t + 2] + bounds[6 * t + 5]);
    centroids[2 * t] = cx;
    centroids[2 * t + 1] = cz;
    x0 = Math.min(x0, cx);
    x1 = Math.max(x1, cx);
    z0 = Math.min(z0, cz);
    z1 = Math.max(z1, cz);
  }
  // Same quantization as the core: scale the centroid bounds to 1024 cells, clamp the top edge into the last cell.
  const sx = x1 > x0 ? MORTON_CELLS / (x1 - x0) : 0;
  const sz = z1 > z0 ? MORTON_CELLS / (z1 - z0) : 0;
  const cells = new Uint32Array(2 * n);
  const codes = new Uint32Array(n);
  for (let t = 0; t < n; t++) {
    const qx = Math.min(MORTON_CELLS - 1, ((centroids[2 * t] - x0) * sx) | 0);
    const qz = Math.min(MORTON_CELLS - 1, ((centroids[2 * t + 1] - z0) * sz) | 0);
    cells[2 * t] = qx;
    cells[2 * t + 1] = qz;
    codes[t] = morton2(qx, qz);
  }
  const order = Uint32Array.from({ length: n }, (_, i) => i).sort((a, b) => codes[a] - codes[b] || a - b);
  const cell: [number, number] = [sx > 0 ? 1 / sx : 0, sz > 0 ? 1 / sz : 0];
  const origin: [number, number] = [x0, z0];
  const splits: MortonSplit[] = [];
  const sorted = Uint32Array.from(order, (t) => codes[t]);
  const region: [number, number, number, number] = [x0, z0, x0 + MORTON_CELLS * cell[0], z0 + MORTON_CELLS * cell[1]];
  const split = (first: number, count: number, depth: number, reg: [number, number, number, number]) => {
    if (count <= maxLeaf) return;
    const last = first + count - 1;
    const diff = (sorted[first] ^ sorted[last]) >>> 0;
    let nLeft = count >> 1;
    let bit = -1;
    let axis: 0 | 2 = 0;
    let cut = NaN;
    const left: [number, number, number, number] = [...reg];
    const right: [number, number, number, number] = [...reg];
    if (diff !== 0) {
      bit = 31 - Math.clz32(diff);
      let k = first;
      while (((sorted[k] >>> bit) & 1) === 0) k++;
      nLeft = k - first;
      const b = bitAxis(bit);
      axis = b.axis;
      // The codes share every bit above `bit`: their cell number on this axis shares the bits above `level`, and
      // the cut is where bit `level` turns on.
      const q = axis === 0 ? cells[2 * order[k]] : cells[2 * order[k] + 1];
      const boundary = ((q >>> (b.level + 1)) << (b.level + 1)) | (1 << b.level);
      cut = axis === 0 ? x0 + boundary * cell[0] : z0 + boundary * cell[1];
      if (axis === 0) {
        left[2] = cut;
        right[0] = cut;
      } else {
        left[3] = cut;
        right[1] = cut;
      }
    }
    splits.push({ depth, first, count, nLeft, bit, axis, cut, region: reg });
    split(first, nLeft, depth + 1, left);
    split(first + nLeft, count - nLeft, depth + 1, right);
  };
  split(0, n, 0, region);
  return { centroids, cells, codes, order, splits, origin, cell };
}

/** A code as its bits from the highest down, in x/z pairs ("10 01 11 ..."). */
export function codeBits(code: number, bits = MORTON_BITS): string {
  const s = code.toString(2).padStart(bits, '0');
  return s.replace(/(..)(?=.)/g, '$1 ');
}
