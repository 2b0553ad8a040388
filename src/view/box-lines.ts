/**
 * All of a tree's boxes as one batched, indexed LineSegments object (8 corners and 12 edges per box), coloured by
 * depth. What is shown (a depth range, leaves only, only the boxes a ray touched) is chosen by rewriting the index
 * buffer, never the vertices, so thousands of boxes stay one draw call and filtering is cheap.
 */
import * as THREE from 'three';
import type { BoxSet } from '../worker/protocol';
import { DIMMED_BOX_COLOR, depthColor } from './palette';

const CORNERS_PER_BOX = 8;
const INDICES_PER_BOX = 24; // 12 edges x 2 endpoints
/** Corner index pairs of a box's 12 edges; corner c has x = bit 0, y = bit 1, z = bit 2. */
export const BOX_EDGES: readonly number[] = [0, 1, 2, 3, 4, 5, 6, 7, 0, 2, 1, 3, 4, 6, 5, 7, 0, 4, 1, 5, 2, 6, 3, 7];

/** Which boxes are drawn. `only` (indexed by node id) keeps just the flagged nodes when given. */
export interface BoxFilter {
  minDepth: number;
  maxDepth: number;
  leavesOnly: boolean;
  only: Uint8Array | null;
}

/** Writes the 8 corners of box `b` (6 floats at bounds[6b]) into out at float offset `o`. */
export function writeCorners(bounds: ArrayLike<number>, b: number, out: Float32Array, o: number): void {
  const k = b * 6;
  for (let c = 0; c < 8; c++) {
    out[o + 3 * c] = bounds[k + (c & 1 ? 3 : 0)];
    out[o + 3 * c + 1] = bounds[k + (c & 2 ? 4 : 1)];
    out[o + 3 * c + 2] = bounds[k + (c & 4 ? 5 : 2)];
  }
}

export class BoxLines {
  readonly object: THREE.LineSegments;
  private readonly boxes: BoxSet;
  private readonly byDepth: THREE.LineBasicMaterial;
  private readonly dimmed: THREE.LineBasicMaterial;
  private readonly index: THREE.BufferAttribute;
  private shown = 0;
  private filter: BoxFilter;

  constructor(boxes: BoxSet) {
    this.boxes = boxes;
    const count = boxes.nodeIds.length;
    const pos = new Float32Array(count * CORNERS_PER_BOX * 3);
    // Float colours through THREE.Color: vertex colours are linear, the palette is sRGB.
    const col = new Float32Array(count * CORNERS_PER_BOX * 3);
    const color = new THREE.Color();
    let depth = 0;
    for (let b = 0; b < count; b++) {
      while (b >= boxes.depthStart[depth + 1]) depth++;
      color.setHex(depthColor(depth));
      writeCorners(boxes.bounds, b, pos, b * CORNERS_PER_BOX * 3);
      for (let c = 0; c < CORNERS_PER_BOX; c++) {
        const k = (b * CORNERS_PER_BOX + c) * 3;
        col[k] = color.r;
        col[k + 1] = color.g;
        col[k + 2] = color.b;
      }
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    geometry.setAttribute('color', new THREE.BufferAttribute(col, 3));
    this.index = new THREE.BufferAttribute(new Uint32Array(Math.max(1, count) * INDICES_PER_BOX), 1);
    this.index.setUsage(THREE.DynamicDrawUsage);
    geometry.setIndex(this.index);
    this.byDepth = new THREE.LineBasicMaterial({
      vertexColors: true,
      transparent: true,
      opacity: 0.9,
      depthWrite: false,
    });
    this.dimmed = new THREE.LineBasicMaterial({
      color: DIMMED_BOX_COLOR,
      transparent: true,
      opacity: 0.45,
      depthWrite: false,
    });
    this.object = new THREE.LineSegments(geometry, this.byDepth);
    this.object.frustumCulled = false;
    this.object.renderOrder = 1;
    this.filter = { minDepth: 0, maxDepth: this.maxDepth, leavesOnly: false, only: null };
    this.apply();
  }

  /** The deepest level present. */
  get maxDepth(): number {
    return this.boxes.depthStart.length - 2;
  }

  /** Shows only boxes with depth in [min, max] (inclusive), keeping the other filter settings. */
  setDepthRange(min: number, max: number): void {
    this.setFilter({ ...this.filter, minDepth: min, maxDepth: max });
  }

  setFilter(filter: BoxFilter): void {
    this.filter = { ...filter };
    this.apply();
  }

  getFilter(): BoxFilter {
    return { ...this.filter };
  }

  /** Fades every box to one grey so traversal or build highlights stand out (false: colour by depth). */
  setDimmed(dimmed: boolean): void {
    this.object.material = dimmed ? this.dimmed : this.byDepth;
  }

  get isDimmed(): boolean {
    return this.object.material === this.dimmed;
  }

  /** True when box index b passes the filter. */
  private passes(b: number, depth: number): boolean {
    const f = this.filter;
    if (depth < f.minDepth || depth > f.maxDepth) return false;
    if (f.leavesOnly && this.boxes.isLeaf[b] === 0) return false;
    if (f.only !== null && f.only[this.boxes.nodeIds[b]] !== 1) return false;
    return true;
  }

  private apply(): void {
    const { depthStart } = this.boxes;
    const levels = depthStart.length - 1;
    const lo = Math.max(0, Math.min(this.filter.minDepth, levels));
    const hi = Math.max(lo, Math.min(this.filter.maxDepth + 1, levels));
    let n = 0;
    for (let d = lo; d < hi; d++) for (let b = depthStart[d]; b < depthStart[d + 1]; b++) if (this.passes(b, d)) n++;
    const index = this.index.array as Uint32Array;
    let k = 0;
    for (let d = lo; d < hi; d++) {
      for (let b = depthStart[d]; b < depthStart[d + 1]; b++) {
        if (!this.passes(b, d)) continue;
        const base = b * CORNERS_PER_BOX;
        for (let e = 0; e < INDICES_PER_BOX; e++) index[k++] = base + BOX_EDGES[e];
      }
    }
    // One index buffer for the object's lifetime, rewritten in place: only the used prefix is uploaded.
    this.index.clearUpdateRanges();
    this.index.addUpdateRange(0, Math.max(1, k));
    this.index.needsUpdate = true;
    this.object.geometry.setDrawRange(0, n * INDICES_PER_BOX);
    this.shown = n;
  }

  /** Number of boxes currently drawn. */
  visibleCount(): number {
    return this.shown;
  }

  /** True when the box of this node is currently drawn. */
  isShown(boxIndex: number, depth: number): boolean {
    return this.passes(boxIndex, depth);
  }

  dispose(): void {
    this.object.geometry.dispose();
    this.byDepth.dispose();
    this.dimmed.dispose();
  }
}
