/**
 * A small, often-rewritten set of highlighted boxes (the traversal's tested, visited and pruned boxes, the hovered or
 * selected node, the build's current node), drawn on top of the tree's boxes. Two objects: solid lines and dashed
 * lines, so "hit" and "miss" differ in shape as well as colour. Each box has its own colour and opacity.
 */
import * as THREE from 'three';
import { BOX_EDGES, writeCorners } from './box-lines';

export interface OverlayBox {
  bounds: ArrayLike<number>;
  /** Offset of the 6 floats in `bounds` (box index * 6 for a BoxSet). */
  offset: number;
  color: number;
  opacity: number;
  dashed: boolean;
}

const corner = new Float32Array(24);

class LineSet {
  readonly object: THREE.LineSegments;
  private capacity = 0;

  constructor(
    private readonly material: THREE.LineBasicMaterial | THREE.LineDashedMaterial,
    renderOrder: number,
  ) {
    this.object = new THREE.LineSegments(new THREE.BufferGeometry(), material);
    this.object.frustumCulled = false;
    this.object.renderOrder = renderOrder;
  }

  set(boxes: readonly OverlayBox[]): void {
    const n = boxes.length;
    const g = this.object.geometry;
    if (n === 0) {
      g.setDrawRange(0, 0);
      this.object.visible = false;
      return;
    }
    if (n > this.capacity) {
      this.capacity = Math.max(64, n * 2);
      g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(this.capacity * 72), 3));
      g.setAttribute('color', new THREE.BufferAttribute(new Float32Array(this.capacity * 96), 4));
    }
    const pos = g.getAttribute('position') as THREE.BufferAttribute;
    const col = g.getAttribute('color') as THREE.BufferAttribute;
    const c = new THREE.Color();
    const P = pos.array as Float32Array;
    const C = col.array as Float32Array;
    for (let i = 0; i < n; i++) {
      const box = boxes[i];
      writeCorners(box.bounds, box.offset / 6, corner, 0);
      c.setHex(box.color);
      for (let e = 0; e < 24; e++) {
        const k = BOX_EDGES[e] * 3;
        const v = i * 24 + e;
        P[v * 3] = corner[k];
        P[v * 3 + 1] = corner[k + 1];
        P[v * 3 + 2] = corner[k + 2];
        C[v * 4] = c.r;
        C[v * 4 + 1] = c.g;
        C[v * 4 + 2] = c.b;
        C[v * 4 + 3] = box.opacity;
      }
    }
    pos.needsUpdate = true;
    col.needsUpdate = true;
    g.setDrawRange(0, n * 24);
    this.object.visible = true;
    if (this.material instanceof THREE.LineDashedMaterial) this.computeDistances(n);
  }

  /** Dash phase per edge, restarting at each edge's start so every edge shows the same dash pattern. */
  private computeDistances(n: number): void {
    const g = this.object.geometry;
    const pos = g.getAttribute('position').array as Float32Array;
    let dist = g.getAttribute('lineDistance') as THREE.BufferAttribute | undefined;
    if (!dist || dist.count < this.capacity * 24) {
      dist = new THREE.BufferAttribute(new Float32Array(this.capacity * 24), 1);
      g.setAttribute('lineDistance', dist);
    }
    const d = dist.array as Float32Array;
    for (let v = 0; v < n * 24; v += 2) {
      const dx = pos[3 * v + 3] - pos[3 * v];
      const dy = pos[3 * v + 4] - pos[3 * v + 1];
      const dz = pos[3 * v + 5] - pos[3 * v + 2];
      d[v] = 0;
      d[v + 1] = Math.hypot(dx, dy, dz);
    }
    dist.needsUpdate = true;
  }

  dispose(): void {
    this.object.geometry.dispose();
    this.material.dispose();
  }
}

export class OverlayBoxes {
  readonly group = new THREE.Group();
  private readonly solid: LineSet;
  private readonly dashed: LineSet;
  private readonly dashedMaterial: THREE.LineDashedMaterial;

  constructor() {
    this.solid = new LineSet(
      new THREE.LineBasicMaterial({ vertexColors: true, transparent: true, depthTest: false, depthWrite: false }),
      3,
    );
    this.dashedMaterial = new THREE.LineDashedMaterial({
      vertexColors: true,
      transparent: true,
      depthTest: false,
      depthWrite: false,
      dashSize: 1,
      gapSize: 1,
    });
    this.dashed = new LineSet(this.dashedMaterial, 2);
    this.group.add(this.dashed.object, this.solid.object);
  }

  /** Dash length in world units (a fraction of the scene size, so dashes read the same on every mesh). */
  setDashScale(size: number): void {
    this.dashedMaterial.dashSize = size;
    this.dashedMaterial.gapSize = size * 0.8;
  }

  set(boxes: readonly OverlayBox[]): void {
    this.solid.set(boxes.filter((b) => !b.dashed));
    this.dashed.set(boxes.filter((b) => b.dashed));
  }

  dispose(): void {
    this.solid.dispose();
    this.dashed.dispose();
  }
}
