/**
 * All of a tree's boxes as instanced line geometry: one unit box (8 corners, 12 edges) drawn once per box, each
 * instance reading its 6 floats (min xyz, max xyz) straight from the BoxSet the worker prepared, so the page does no
 * per-box work when a tree arrives: the bounds are uploaded as they are.
 *
 * The BoxSet is in draw order (src/worker/boxes.ts): by depth, inner nodes before leaves within a depth. Each depth
 * is one draw (its own colour), of the instance range [depthStart[d], depthStart[d + 1]) or, leaves only,
 * [leafStart[d], depthStart[d + 1]). A depth slider or the leaves-only switch therefore only changes which ranges
 * are drawn: no data is rewritten or uploaded. An instance range is addressed by an attribute offset into the one
 * shared GPU buffer (WebGL 2 has no base instance), so every draw of every range shares that one upload.
 *
 * Only the `only` filter (the nodes a recorded build has created so far, or the boxes one ray touched) picks boxes
 * one by one: the chosen boxes are copied into a second, compact buffer, in the same order, and drawn the same way.
 */
import * as THREE from 'three';
import type { BoxSet } from '../worker/protocol';
import { DIMMED_BOX_COLOR, depthColor } from './palette';

/** Corner index pairs of a box's 12 edges; corner c has x = bit 0, y = bit 1, z = bit 2. */
export const BOX_EDGES: readonly number[] = [0, 1, 2, 3, 4, 5, 6, 7, 0, 2, 1, 3, 4, 6, 5, 7, 0, 4, 1, 5, 2, 6, 3, 7];

/** Which boxes are drawn. `only` (indexed by node id) keeps just the flagged nodes when given. */
export interface BoxFilter {
  minDepth: number;
  maxDepth: number;
  leavesOnly: boolean;
  only: Uint8Array | null;
}

/** One draw: `count` instances from box `start` of the full BoxSet ('all') or of the compact subset. */
export interface InstanceRange {
  depth: number;
  buffer: 'all' | 'subset';
  start: number;
  count: number;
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

const VERTEX = /* glsl */ `
attribute vec3 boxMin;
attribute vec3 boxMax;
void main() {
  // position is a unit-box corner (0 or 1 per axis): the instance's box stretches it.
  vec3 p = mix(boxMin, boxMax, position);
  gl_Position = projectionMatrix * modelViewMatrix * vec4(p, 1.0);
}`;

const FRAGMENT = /* glsl */ `
uniform vec3 color;
uniform float opacity;
void main() {
  gl_FragColor = vec4(color, opacity);
  #include <colorspace_fragment>
}`;

function lineMaterial(hex: number, opacity: number): THREE.ShaderMaterial {
  // THREE.Color converts the sRGB palette to the linear working space, as LineBasicMaterial's colour does.
  return new THREE.ShaderMaterial({
    uniforms: { color: { value: new THREE.Color(hex) }, opacity: { value: opacity } },
    vertexShader: VERTEX,
    fragmentShader: FRAGMENT,
    transparent: true,
    depthWrite: false,
  });
}

/** The unit box: 8 corners and the 24 indices of its 12 edges, shared by every level's geometry. */
function unitBox(): { position: THREE.BufferAttribute; index: THREE.BufferAttribute } {
  const corners = new Float32Array(24);
  for (let c = 0; c < 8; c++) {
    corners[3 * c] = c & 1;
    corners[3 * c + 1] = (c >> 1) & 1;
    corners[3 * c + 2] = (c >> 2) & 1;
  }
  return {
    position: new THREE.BufferAttribute(corners, 3),
    index: new THREE.BufferAttribute(new Uint16Array(BOX_EDGES), 1),
  };
}

interface Level {
  object: THREE.LineSegments;
  geometry: THREE.InstancedBufferGeometry;
  material: THREE.ShaderMaterial;
  /** What the level's attributes point at now (attributes are replaced only when this changes). */
  bound: { buffer: THREE.InstancedInterleavedBuffer; start: number } | null;
}

export class BoxLines {
  /** The group of per-depth line objects (added to the scene as one). */
  readonly object: THREE.Group;
  private readonly boxes: BoxSet;
  private readonly all: THREE.InstancedInterleavedBuffer;
  private subset: THREE.InstancedInterleavedBuffer | null = null;
  private readonly levels: Level[] = [];
  private readonly dimmed: THREE.ShaderMaterial;
  private dimmedOn = false;
  private ranges: InstanceRange[] = [];
  private shown = 0;
  private filter: BoxFilter;

  constructor(boxes: BoxSet) {
    this.boxes = boxes;
    this.object = new THREE.Group();
    this.object.renderOrder = 1;
    // A box list of length 0 still needs a buffer to point at; it is never drawn.
    const data = boxes.bounds.length > 0 ? boxes.bounds : new Float32Array(6);
    this.all = new THREE.InstancedInterleavedBuffer(data, 6, 1);
    const unit = unitBox();
    this.dimmed = lineMaterial(DIMMED_BOX_COLOR, 0.45);
    for (let d = 0; d < boxes.depthStart.length - 1; d++) {
      const geometry = new THREE.InstancedBufferGeometry();
      geometry.setAttribute('position', unit.position);
      geometry.setIndex(unit.index);
      geometry.instanceCount = 0;
      const material = lineMaterial(depthColor(d), 0.9);
      const object = new THREE.LineSegments(geometry, material);
      object.frustumCulled = false;
      object.renderOrder = 1;
      object.visible = false;
      this.object.add(object);
      this.levels.push({ object, geometry, material, bound: null });
    }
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
    this.dimmedOn = dimmed;
    for (const l of this.levels) l.object.material = dimmed ? this.dimmed : l.material;
  }

  get isDimmed(): boolean {
    return this.dimmedOn;
  }

  /** True when box index b (at depth `depth`) passes the filter. */
  private passes(b: number, depth: number): boolean {
    const f = this.filter;
    if (depth < f.minDepth || depth > f.maxDepth) return false;
    if (f.leavesOnly && this.boxes.isLeaf[b] === 0) return false;
    if (f.only !== null && f.only[this.boxes.nodeIds[b]] !== 1) return false;
    return true;
  }

  /** The depth range clamped to the levels present: [lo, hi) of levels. */
  private levelSpan(): [number, number] {
    const levels = this.levels.length;
    const lo = Math.max(0, Math.min(Math.floor(this.filter.minDepth), levels));
    const hi = Math.max(lo, Math.min(Math.floor(this.filter.maxDepth) + 1, levels));
    return [lo, hi];
  }

  private apply(): void {
    const { depthStart, leafStart } = this.boxes;
    const [lo, hi] = this.levelSpan();
    const ranges: InstanceRange[] = [];
    if (this.filter.only === null) {
      // The common case: per level one contiguous range of the full buffer. No per-box work at all.
      for (let d = lo; d < hi; d++) {
        const start = this.filter.leavesOnly ? leafStart[d] : depthStart[d];
        ranges.push({ depth: d, buffer: 'all', start, count: depthStart[d + 1] - start });
      }
    } else {
      ranges.push(...this.fillSubset(lo, hi));
    }
    for (const l of this.levels) l.object.visible = false;
    let shown = 0;
    for (const r of ranges) {
      if (r.count === 0) continue;
      const level = this.levels[r.depth];
      this.bind(level, r.buffer === 'all' ? this.all : this.subset!, r.start);
      level.geometry.instanceCount = r.count;
      level.object.visible = true;
      shown += r.count;
    }
    this.ranges = ranges.filter((r) => r.count > 0);
    this.shown = shown;
  }

  /** Copies the boxes passing the filter into the compact subset buffer, by level; returns the levels' ranges. */
  private fillSubset(lo: number, hi: number): InstanceRange[] {
    const { depthStart, bounds } = this.boxes;
    if (!this.subset) {
      const buf = new THREE.InstancedInterleavedBuffer(new Float32Array(Math.max(6, bounds.length)), 6, 1);
      buf.setUsage(THREE.DynamicDrawUsage);
      this.subset = buf;
    }
    const out = this.subset.array as Float32Array;
    const ranges: InstanceRange[] = [];
    let k = 0;
    for (let d = lo; d < hi; d++) {
      const start = k;
      for (let b = depthStart[d]; b < depthStart[d + 1]; b++) {
        if (!this.passes(b, d)) continue;
        out.set(bounds.subarray(6 * b, 6 * b + 6), 6 * k);
        k++;
      }
      ranges.push({ depth: d, buffer: 'subset', start, count: k - start });
    }
    // Only the used prefix is uploaded.
    this.subset.clearUpdateRanges();
    this.subset.addUpdateRange(0, Math.max(6, 6 * k));
    this.subset.needsUpdate = true;
    return ranges;
  }

  /** Points a level's boxMin / boxMax at instance `start` of `buffer` (new attribute objects: a new binding). */
  private bind(level: Level, buffer: THREE.InstancedInterleavedBuffer, start: number): void {
    if (level.bound && level.bound.buffer === buffer && level.bound.start === start) return;
    level.geometry.setAttribute('boxMin', new THREE.InterleavedBufferAttribute(buffer, 3, 6 * start));
    level.geometry.setAttribute('boxMax', new THREE.InterleavedBufferAttribute(buffer, 3, 6 * start + 3));
    level.bound = { buffer, start };
  }

  /** The instance ranges drawn now, one per non-empty level (tests and the test hooks read them). */
  drawnRanges(): InstanceRange[] {
    return this.ranges.map((r) => ({ ...r }));
  }

  /** Node ids drawn now, recovered from the drawn ranges (the subset holds the passing boxes in order). */
  drawnNodeIds(): number[] {
    const out: number[] = [];
    const { nodeIds, depthStart } = this.boxes;
    for (const r of this.ranges) {
      if (r.buffer === 'all') {
        for (let k = 0; k < r.count; k++) out.push(nodeIds[r.start + k]);
      } else {
        for (let b = depthStart[r.depth]; b < depthStart[r.depth + 1]; b++)
          if (this.passes(b, r.depth)) out.push(nodeIds[b]);
      }
    }
    return out;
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
    for (const l of this.levels) {
      l.geometry.dispose();
      l.material.dispose();
    }
    this.dimmed.dispose();
  }
}
