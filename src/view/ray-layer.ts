/**
 * The ray and what happens along it: the ray itself (bright up to the closest hit so far, dim beyond), a draggable
 * origin handle, entry (filled disc) and exit (ring) marks where the ray crosses each tested box, the closest hit,
 * and the triangles tested so far. Also the build animation's split plane. Everything here is a handful of small
 * objects rewritten per step; nothing per box of the tree.
 */
import * as THREE from 'three';
import { CLOSEST_HIT_COLOR, HIT_COLOR, MISS_COLOR, RAY_COLOR, SPLIT_PLANE_COLOR } from './palette';

export type Vec3 = [number, number, number];

export interface TriangleMark {
  prim: number;
  hit: boolean;
  /** The closest hit so far: drawn brightest. */
  best: boolean;
}

/**
 * The entry (filled disc) and exit (ring) marks' sprite: white, its alpha the disc's or ring's coverage of each
 * pixel (a one-pixel soft edge). Computed, not drawn on a canvas: it is a DataTexture, so the renderer in the worker
 * receives it with the ray layer (object-mirror.ts).
 */
function discTexture(ring: boolean): THREE.Texture {
  const size = 64;
  const data = new Uint8Array(size * size * 4);
  const c = size / 2;
  // The disc: radius 26. The ring: 12 wide, centred on radius 26.
  const [inner, outer] = ring ? [20, 32] : [0, 26];
  for (let y = 0; y < size; y++) {
    for (let x = 0; x < size; x++) {
      const r = Math.hypot(x + 0.5 - c, y + 0.5 - c);
      const cover = Math.max(0, Math.min(1, outer - r + 0.5, inner === 0 ? 1 : r - inner + 0.5));
      const k = 4 * (y * size + x);
      data[k] = data[k + 1] = data[k + 2] = 255;
      data[k + 3] = Math.round(cover * 255);
    }
  }
  const t = new THREE.DataTexture(data, size, size, THREE.RGBAFormat);
  t.colorSpace = THREE.SRGBColorSpace;
  t.magFilter = THREE.LinearFilter;
  t.minFilter = THREE.LinearMipmapLinearFilter;
  t.generateMipmaps = true;
  t.needsUpdate = true;
  return t;
}

/** What the ray layer draws now: counts of its marks (0: not drawn). */
export interface RayLayerDrawn {
  ray: boolean;
  entries: number;
  exits: number;
  trianglesHit: number;
  trianglesMissed: number;
  hit: boolean;
  splitPlane: boolean;
}

export class RayLayer {
  readonly group = new THREE.Group();
  private readonly rayGroup = new THREE.Group();
  private trianglesHit = 0;
  private trianglesMissed = 0;
  /** The origin handle: the 3D view drags it. */
  readonly handle: THREE.Mesh;
  private readonly near: THREE.Line;
  private readonly far: THREE.Line;
  private readonly entries: THREE.Points;
  private readonly exits: THREE.Points;
  private readonly hit: THREE.Mesh;
  private readonly triangles: THREE.Mesh;
  private readonly plane: THREE.Mesh;
  private readonly planeEdge: THREE.LineLoop;
  private positions: Float32Array = new Float32Array(0);
  private indices: Uint32Array = new Uint32Array(0);
  private origin: Vec3 = [0, 0, 0];
  private dir: Vec3 = [0, 0, 1];

  constructor() {
    const lineGeometry = () => {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(6), 3));
      return g;
    };
    this.near = new THREE.Line(
      lineGeometry(),
      new THREE.LineBasicMaterial({ color: RAY_COLOR, depthTest: false, transparent: true }),
    );
    this.far = new THREE.Line(
      lineGeometry(),
      new THREE.LineDashedMaterial({
        color: RAY_COLOR,
        depthTest: false,
        transparent: true,
        opacity: 0.45,
        dashSize: 0.02,
        gapSize: 0.02,
      }),
    );
    this.handle = new THREE.Mesh(
      new THREE.SphereGeometry(1, 20, 12),
      new THREE.MeshBasicMaterial({ color: RAY_COLOR, depthTest: false, transparent: true, opacity: 0.9 }),
    );
    this.handle.name = 'ray-origin-handle';
    const pointsMaterial = (ring: boolean, color: number) =>
      new THREE.PointsMaterial({
        color,
        size: ring ? 11 : 8,
        sizeAttenuation: false,
        map: discTexture(ring),
        transparent: true,
        alphaTest: 0.5,
        depthTest: false,
      });
    this.entries = new THREE.Points(new THREE.BufferGeometry(), pointsMaterial(false, HIT_COLOR));
    this.exits = new THREE.Points(new THREE.BufferGeometry(), pointsMaterial(true, HIT_COLOR));
    this.hit = new THREE.Mesh(
      new THREE.OctahedronGeometry(1, 0),
      new THREE.MeshBasicMaterial({ color: CLOSEST_HIT_COLOR, depthTest: false, transparent: true }),
    );
    this.triangles = new THREE.Mesh(
      new THREE.BufferGeometry(),
      new THREE.MeshBasicMaterial({
        vertexColors: true,
        side: THREE.DoubleSide,
        transparent: true,
        opacity: 0.85,
        depthTest: false,
      }),
    );
    this.plane = new THREE.Mesh(
      new THREE.PlaneGeometry(1, 1),
      new THREE.MeshBasicMaterial({
        color: SPLIT_PLANE_COLOR,
        side: THREE.DoubleSide,
        transparent: true,
        opacity: 0.28,
        depthWrite: false,
      }),
    );
    const edge = new THREE.BufferGeometry();
    edge.setAttribute(
      'position',
      new THREE.BufferAttribute(new Float32Array([-0.5, -0.5, 0, 0.5, -0.5, 0, 0.5, 0.5, 0, -0.5, 0.5, 0]), 3),
    );
    this.planeEdge = new THREE.LineLoop(edge, new THREE.LineBasicMaterial({ color: SPLIT_PLANE_COLOR }));
    this.plane.add(this.planeEdge);
    for (const o of [this.far, this.near, this.entries, this.exits, this.hit, this.triangles, this.handle]) {
      o.renderOrder = 5;
      o.frustumCulled = false;
    }
    this.triangles.renderOrder = 4;
    // The closest hit is drawn last, over the entry and exit marks that cluster around it.
    this.hit.renderOrder = 6;
    this.handle.renderOrder = 6;
    this.rayGroup.add(this.triangles, this.far, this.near, this.entries, this.exits, this.hit, this.handle);
    this.group.add(this.rayGroup, this.plane);
    this.rayGroup.visible = false;
    this.plane.visible = false;
  }

  /** The mesh whose triangles are marked, and the scene radius that sizes the markers. */
  setMesh(positions: Float32Array, indices: Uint32Array, radius: number): void {
    this.positions = positions;
    this.indices = indices;
    this.handle.scale.setScalar(radius * 0.025);
    this.hit.scale.setScalar(radius * 0.04);
    const m = this.far.material as THREE.LineDashedMaterial;
    m.dashSize = radius * 0.03;
    m.gapSize = radius * 0.025;
  }

  /** Shows or hides the ray and its marks (the split plane has its own switch, setSplitPlane). */
  setRayVisible(visible: boolean): void {
    this.rayGroup.visible = visible;
  }

  get rayVisible(): boolean {
    return this.rayGroup.visible;
  }

  /** Places the ray; it is drawn bright from the origin to tNear and dashed from tNear to tFar. */
  setRay(origin: Vec3, dir: Vec3, tNear: number, tFar: number): void {
    this.origin = origin;
    this.dir = dir;
    this.handle.position.set(...origin);
    this.setSegment(this.near, 0, tNear);
    this.setSegment(this.far, tNear, tFar);
    this.far.computeLineDistances();
  }

  pointAt(t: number): THREE.Vector3 {
    const [ox, oy, oz] = this.origin;
    const [dx, dy, dz] = this.dir;
    return new THREE.Vector3(ox + dx * t, oy + dy * t, oz + dz * t);
  }

  private setSegment(line: THREE.Line, t0: number, t1: number): void {
    const a = line.geometry.getAttribute('position') as THREE.BufferAttribute;
    const p = this.pointAt(t0);
    const q = this.pointAt(t1);
    a.setXYZ(0, p.x, p.y, p.z);
    a.setXYZ(1, q.x, q.y, q.z);
    a.needsUpdate = true;
    line.geometry.computeBoundingSphere();
    line.visible = t1 > t0;
  }

  /** Entry and exit marks at these ray parameters (one pair per box the ray entered). */
  setMarks(tEnter: readonly number[], tExit: readonly number[]): void {
    const put = (points: THREE.Points, ts: readonly number[]) => {
      const a = new Float32Array(ts.length * 3);
      for (let i = 0; i < ts.length; i++) {
        const p = this.pointAt(ts[i]);
        a[3 * i] = p.x;
        a[3 * i + 1] = p.y;
        a[3 * i + 2] = p.z;
      }
      points.geometry.setAttribute('position', new THREE.BufferAttribute(a, 3));
      points.visible = ts.length > 0;
    };
    put(this.entries, tEnter);
    put(this.exits, tExit);
  }

  /** The closest hit so far (null: none yet). */
  setHit(t: number | null): void {
    this.hit.visible = t !== null && Number.isFinite(t);
    if (this.hit.visible) this.hit.position.copy(this.pointAt(t!));
  }

  /** Lights up the tested triangles: hit in the hit colour, missed in the miss colour, the closest hit brightest. */
  setTriangles(marks: readonly TriangleMark[]): void {
    const n = marks.length;
    const pos = new Float32Array(n * 9);
    const col = new Float32Array(n * 9);
    const c = new THREE.Color();
    for (let i = 0; i < n; i++) {
      const m = marks[i];
      c.setHex(m.best ? CLOSEST_HIT_COLOR : m.hit ? HIT_COLOR : MISS_COLOR);
      for (let v = 0; v < 3; v++) {
        const vi = this.indices.length ? this.indices[3 * m.prim + v] : 3 * m.prim + v;
        for (let k = 0; k < 3; k++) {
          pos[9 * i + 3 * v + k] = this.positions[3 * vi + k];
          col[9 * i + 3 * v + k] = k === 0 ? c.r : k === 1 ? c.g : c.b;
        }
      }
    }
    const g = this.triangles.geometry;
    g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    g.setAttribute('color', new THREE.BufferAttribute(col, 3));
    this.triangles.visible = n > 0;
    this.trianglesHit = marks.filter((m) => m.hit).length;
    this.trianglesMissed = n - this.trianglesHit;
  }

  /** What the layer draws now (the key to the view lists exactly these: src/ui/legend.ts). */
  drawn(): RayLayerDrawn {
    const on = this.rayGroup.visible;
    const count = (p: THREE.Points) => (on && p.visible ? (p.geometry.getAttribute('position')?.count ?? 0) : 0);
    return {
      ray: on,
      entries: count(this.entries),
      exits: count(this.exits),
      trianglesHit: on && this.triangles.visible ? this.trianglesHit : 0,
      trianglesMissed: on && this.triangles.visible ? this.trianglesMissed : 0,
      hit: on && this.hit.visible,
      splitPlane: this.plane.visible,
    };
  }

  /** Centre of triangle `prim` (for its label). */
  triangleCentre(prim: number): Vec3 {
    const c: Vec3 = [0, 0, 0];
    for (let v = 0; v < 3; v++) {
      const vi = this.indices.length ? this.indices[3 * prim + v] : 3 * prim + v;
      for (let k = 0; k < 3; k++) c[k] += this.positions[3 * vi + k] / 3;
    }
    return c;
  }

  /** Build animation: the plane splitting `bounds` (min xyz, max xyz) at `position` on `axis`; null hides it. */
  setSplitPlane(split: { bounds: ArrayLike<number>; axis: number; position: number } | null): void {
    this.plane.visible = split !== null;
    if (!split) return;
    const b = split.bounds;
    const size = [b[3] - b[0], b[4] - b[1], b[5] - b[2]];
    const centre = [(b[0] + b[3]) / 2, (b[1] + b[4]) / 2, (b[2] + b[5]) / 2];
    centre[split.axis] = split.position;
    this.plane.position.set(centre[0], centre[1], centre[2]);
    this.plane.rotation.set(0, 0, 0);
    // PlaneGeometry lies in XY (normal +z): turn its normal onto the split axis.
    if (split.axis === 0) this.plane.rotation.y = Math.PI / 2;
    else if (split.axis === 1) this.plane.rotation.x = Math.PI / 2;
    const [u, v] = split.axis === 0 ? [size[2], size[1]] : split.axis === 1 ? [size[0], size[2]] : [size[0], size[1]];
    this.plane.scale.set(Math.max(u, 1e-6), Math.max(v, 1e-6), 1);
  }

  dispose(): void {
    this.group.traverse((o) => {
      const m = o as THREE.Mesh;
      if (m.geometry) m.geometry.dispose();
      const mat = m.material as THREE.Material | undefined;
      if (mat) {
        (mat as THREE.PointsMaterial).map?.dispose();
        mat.dispose();
      }
    });
  }
}
