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
 * Each level is cut into chunks of at most CHUNK_BOXES boxes, each its own GPU buffer, uploaded the first time it is
 * drawn and at most `budget` bytes of new chunks per frame (pump): a slider move to the deepest levels of the 871k
 * dragon (14 MB of boxes) fills in over a few frames instead of blocking one task. Levels never shown never upload.
 *
 * Which ranges are drawn is worked out by BoxSelection (box-selection.ts), which the page shares.
 *
 * Only the `only` filter (the nodes a recorded build has created so far, or the boxes one ray touched) picks boxes
 * one by one: the chosen boxes are copied into a second, compact buffer, in the same order, and drawn the same way.
 */
import * as THREE from 'three';
import { BoxSelection, type BoxFilter, type DrawnBoxSet, type InstanceRange } from './box-selection';
import { DIMMED_BOX_COLOR, depthColor } from './palette';

export type { BoxFilter, InstanceRange } from './box-selection';

/** Corner index pairs of a box's 12 edges; corner c has x = bit 0, y = bit 1, z = bit 2. */
export const BOX_EDGES: readonly number[] = [0, 1, 2, 3, 4, 5, 6, 7, 0, 2, 1, 3, 4, 6, 5, 7, 0, 4, 1, 5, 2, 6, 3, 7];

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

/** Boxes per chunk: 24 B each, so 768 KB per GPU buffer. */
export const CHUNK_BOXES = 32768;

interface Drawn {
  object: THREE.LineSegments;
  geometry: THREE.InstancedBufferGeometry;
  /** What the attributes point at now (attributes are replaced only when this changes). */
  bound: { buffer: THREE.InstancedInterleavedBuffer; start: number } | null;
}

/** Part of one level of the full box list, in its own GPU buffer. */
interface Chunk extends Drawn {
  depth: number;
  /** Box indices [start, end) of the full list. */
  start: number;
  end: number;
  buffer: THREE.InstancedInterleavedBuffer;
  /** Drawn in some frame already, so its buffer is on the GPU. */
  uploaded: boolean;
  /** Instances wanted now: [first, first + count) of the chunk (count 0: not drawn). */
  first: number;
  count: number;
}

function drawnObject(unit: ReturnType<typeof unitBox>, material: THREE.Material): Drawn {
  const geometry = new THREE.InstancedBufferGeometry();
  geometry.setAttribute('position', unit.position);
  geometry.setIndex(unit.index);
  geometry.instanceCount = 0;
  const object = new THREE.LineSegments(geometry, material);
  object.frustumCulled = false;
  object.renderOrder = 1;
  object.visible = false;
  return { object, geometry, bound: null };
}

/** Points an object's boxMin / boxMax at instance `start` of `buffer` (new attribute objects: a new binding). */
function bind(d: Drawn, buffer: THREE.InstancedInterleavedBuffer, start: number): void {
  if (d.bound && d.bound.buffer === buffer && d.bound.start === start) return;
  d.geometry.setAttribute('boxMin', new THREE.InterleavedBufferAttribute(buffer, 3, 6 * start));
  d.geometry.setAttribute('boxMax', new THREE.InterleavedBufferAttribute(buffer, 3, 6 * start + 3));
  d.bound = { buffer, start };
}

export class BoxLines {
  /** The group of line objects (added to the scene as one). */
  readonly object: THREE.Group;
  private readonly boxes: DrawnBoxSet;
  private readonly selection: BoxSelection;
  private readonly chunks: Chunk[] = [];
  /** Per level: one object drawing that level's part of the compact subset buffer. */
  private readonly subsetLevels: Drawn[] = [];
  private subset: THREE.InstancedInterleavedBuffer | null = null;
  private readonly materials: THREE.ShaderMaterial[] = [];
  private readonly dimmed: THREE.ShaderMaterial;
  private dimmedOn = false;
  private ranges: InstanceRange[] = [];
  private shown = 0;

  /** `chunkBoxes`: boxes per GPU buffer (tests use small ones to see chunks split levels). */
  constructor(boxes: DrawnBoxSet, chunkBoxes = CHUNK_BOXES) {
    this.boxes = boxes;
    this.selection = new BoxSelection(boxes);
    // No renderOrder on the group: three.js sorts by a group's order before its members', and the overlay's group
    // (order 0) must still draw over the boxes (members at order 1, as one line object had before).
    this.object = new THREE.Group();
    const unit = unitBox();
    this.dimmed = lineMaterial(DIMMED_BOX_COLOR, 0.45);
    const { depthStart, bounds } = boxes;
    for (let d = 0; d < depthStart.length - 1; d++) {
      const material = lineMaterial(depthColor(d), 0.9);
      this.materials.push(material);
      for (let start = depthStart[d]; start < depthStart[d + 1]; start += chunkBoxes) {
        const end = Math.min(depthStart[d + 1], start + chunkBoxes);
        // A view of the transferred list, not a copy: each chunk uploads its own part.
        const buffer = new THREE.InstancedInterleavedBuffer(bounds.subarray(6 * start, 6 * end), 6, 1);
        const chunk: Chunk = {
          ...drawnObject(unit, material),
          depth: d,
          start,
          end,
          buffer,
          uploaded: false,
          first: 0,
          count: 0,
        };
        this.chunks.push(chunk);
        this.object.add(chunk.object);
      }
      const sub = drawnObject(unit, material);
      this.subsetLevels.push(sub);
      this.object.add(sub.object);
    }
    this.apply();
  }

  /**
   * New bounds for the same boxes (a refit keeps the tree's shape), 6 floats per box in this list's order: copied
   * into the list the chunk buffers view, and each uploaded chunk is marked for re-upload (one bufferSubData each).
   * Returns false when the count differs.
   */
  setBounds(bounds: Float32Array): boolean {
    if (bounds.length !== this.boxes.bounds.length) return false;
    this.boxes.bounds.set(bounds);
    for (const c of this.chunks) if (c.uploaded) c.buffer.needsUpdate = true;
    // The compact subset holds copies: refilled from the new bounds.
    if (this.selection.getFilter().only !== null) this.apply();
    return true;
  }

  /** The deepest level present. */
  get maxDepth(): number {
    return this.selection.maxDepth;
  }

  /** Shows only boxes with depth in [min, max] (inclusive), keeping the other filter settings. */
  setDepthRange(min: number, max: number): void {
    this.setFilter({ ...this.selection.getFilter(), minDepth: min, maxDepth: max });
  }

  setFilter(filter: BoxFilter): void {
    this.selection.setFilter(filter);
    this.apply();
  }

  getFilter(): BoxFilter {
    return this.selection.getFilter();
  }

  /** Fades every box to one grey so traversal or build highlights stand out (false: colour by depth). */
  setDimmed(dimmed: boolean): void {
    this.dimmedOn = dimmed;
    for (const c of this.chunks) c.object.material = dimmed ? this.dimmed : this.materials[c.depth];
    this.subsetLevels.forEach((l, d) => (l.object.material = dimmed ? this.dimmed : this.materials[d]));
  }

  get isDimmed(): boolean {
    return this.dimmedOn;
  }

  /** The depth range clamped to the levels present: [lo, hi) of levels. */
  levelSpan(): [number, number] {
    return this.selection.levelSpan();
  }

  private apply(): void {
    const [lo, hi] = this.levelSpan();
    let ranges: InstanceRange[];
    for (const c of this.chunks) c.count = 0;
    for (const l of this.subsetLevels) l.object.visible = false;
    if (this.selection.getFilter().only === null) {
      ranges = this.selection.ranges();
      // The common case: per level one contiguous range of the full list. No per-box work at all.
      for (const c of this.chunks) {
        if (c.depth < lo || c.depth >= hi) continue;
        const r = ranges[c.depth - lo];
        const a = Math.max(r.start, c.start);
        const b = Math.min(r.start + r.count, c.end);
        if (b > a) {
          c.first = a - c.start;
          c.count = b - a;
        }
      }
    } else {
      ranges = this.fillSubset(lo, hi);
      for (const r of ranges) {
        if (r.count === 0) continue;
        const level = this.subsetLevels[r.depth];
        bind(level, this.subset!, r.start);
        level.geometry.instanceCount = r.count;
        level.object.visible = true;
      }
    }
    this.ranges = ranges.filter((r) => r.count > 0);
    this.shown = this.ranges.reduce((s, r) => s + r.count, 0);
    this.pump(Infinity, false);
  }

  /**
   * Shows the wanted chunks: those already on the GPU, and new ones while `budget` bytes allow (they upload in the
   * next frame drawn). Returns true while some wanted chunk waits for a later frame. The first new chunk is always
   * allowed, so every call makes progress. `upload` false: only chunks already uploaded (no new ones).
   */
  pump(budget: number, upload = true): boolean {
    let left = budget;
    let waiting = false;
    let first = true;
    for (const c of this.chunks) {
      if (c.count === 0) {
        c.object.visible = false;
        continue;
      }
      if (!c.uploaded) {
        const bytes = (c.end - c.start) * 24;
        if (!upload || (!first && bytes > left)) {
          c.object.visible = false;
          waiting = true;
          continue;
        }
        first = false;
        left -= bytes;
        c.uploaded = true;
      }
      bind(c, c.buffer, c.first);
      c.geometry.instanceCount = c.count;
      c.object.visible = true;
    }
    return waiting;
  }

  /** Copies the boxes passing the filter into the compact subset buffer, by level; returns the levels' ranges. */
  private fillSubset(lo: number, hi: number): InstanceRange[] {
    const { depthStart, bounds } = this.boxes;
    let need = 0;
    for (let d = lo; d < hi; d++)
      for (let b = depthStart[d]; b < depthStart[d + 1]; b++) if (this.selection.passes(b, d)) need++;
    if (!this.subset || this.subset.count < need) {
      // Grown by doubling: a new buffer uploads in full, so it is sized to what is drawn, not to the whole tree.
      const boxes = Math.max(64, need, 2 * (this.subset?.count ?? 0));
      const buf = new THREE.InstancedInterleavedBuffer(
        new Float32Array(6 * Math.min(boxes, bounds.length / 6 || 1)),
        6,
        1,
      );
      buf.setUsage(THREE.DynamicDrawUsage);
      this.subset = buf;
      for (const l of this.subsetLevels) l.bound = null;
    }
    const out = this.subset.array as Float32Array;
    const ranges: InstanceRange[] = [];
    let k = 0;
    for (let d = lo; d < hi; d++) {
      const start = k;
      for (let b = depthStart[d]; b < depthStart[d + 1]; b++) {
        if (!this.selection.passes(b, d)) continue;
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

  /** The instance ranges drawn now, one per non-empty level (tests and the test hooks read them). */
  drawnRanges(): InstanceRange[] {
    return this.ranges.map((r) => ({ ...r }));
  }

  /** Node ids drawn now, recovered from the drawn ranges (the subset holds the passing boxes in order). */
  drawnNodeIds(): number[] {
    return this.selection.nodeIdsOf(this.ranges);
  }

  /** Number of boxes drawn (once every wanted chunk is uploaded, which takes a few frames at most). */
  visibleCount(): number {
    return this.shown;
  }

  /** True when the box of this node is currently drawn. */
  isShown(boxIndex: number, depth: number): boolean {
    return this.selection.passes(boxIndex, depth);
  }

  dispose(): void {
    for (const c of this.chunks) c.geometry.dispose();
    for (const l of this.subsetLevels) l.geometry.dispose();
    for (const m of this.materials) m.dispose();
    this.dimmed.dispose();
  }
}
