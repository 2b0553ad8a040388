/**
 * All of a tree's boxes as one batched LineSegments object (12 edges per box), coloured by depth.
 * Boxes arrive ordered by depth, so any depth range is one contiguous draw range: changing the
 * range never rebuilds geometry.
 */
import * as THREE from 'three';
import type { BoxSet } from '../worker/protocol';
import { depthColor } from './palette';

const VERTS_PER_BOX = 24; // 12 edges x 2 endpoints
// Corner index pairs of a box's 12 edges; corner c has x = bit 0, y = bit 1, z = bit 2.
const EDGES = [0, 1, 2, 3, 4, 5, 6, 7, 0, 2, 1, 3, 4, 6, 5, 7, 0, 4, 1, 5, 2, 6, 3, 7];

export class BoxLines {
  readonly object: THREE.LineSegments;
  private readonly depthStart: Uint32Array;

  constructor(boxes: BoxSet) {
    const count = boxes.nodeIds.length;
    const pos = new Float32Array(count * VERTS_PER_BOX * 3);
    const col = new Float32Array(count * VERTS_PER_BOX * 3);
    const c = new THREE.Color();
    let depth = 0;
    for (let b = 0; b < count; b++) {
      while (b >= boxes.depthStart[depth + 1]) depth++;
      c.setHex(depthColor(depth));
      const o = b * 6;
      for (let e = 0; e < VERTS_PER_BOX; e++) {
        const corner = EDGES[e];
        const k = (b * VERTS_PER_BOX + e) * 3;
        pos[k] = boxes.bounds[o + (corner & 1 ? 3 : 0)];
        pos[k + 1] = boxes.bounds[o + (corner & 2 ? 4 : 1)];
        pos[k + 2] = boxes.bounds[o + (corner & 4 ? 5 : 2)];
        col[k] = c.r;
        col[k + 1] = c.g;
        col[k + 2] = c.b;
      }
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    geometry.setAttribute('color', new THREE.BufferAttribute(col, 3));
    const material = new THREE.LineBasicMaterial({
      vertexColors: true,
      transparent: true,
      opacity: 0.9,
      depthWrite: false,
    });
    this.object = new THREE.LineSegments(geometry, material);
    this.object.frustumCulled = false;
    this.object.renderOrder = 1;
    this.depthStart = boxes.depthStart;
  }

  /** The deepest level present. */
  get maxDepth(): number {
    return this.depthStart.length - 2;
  }

  /** Shows only boxes with depth in [min, max] (inclusive). */
  setDepthRange(min: number, max: number): void {
    const levels = this.depthStart.length - 1;
    const lo = Math.max(0, Math.min(min, levels));
    const hi = Math.max(lo, Math.min(max + 1, levels));
    const first = this.depthStart[lo];
    const last = this.depthStart[hi];
    this.object.geometry.setDrawRange(first * VERTS_PER_BOX, (last - first) * VERTS_PER_BOX);
  }

  /** Number of boxes currently drawn. */
  visibleCount(): number {
    return this.object.geometry.drawRange.count === Infinity
      ? this.depthStart[this.depthStart.length - 1]
      : this.object.geometry.drawRange.count / VERTS_PER_BOX;
  }

  dispose(): void {
    this.object.geometry.dispose();
    (this.object.material as THREE.Material).dispose();
  }
}
