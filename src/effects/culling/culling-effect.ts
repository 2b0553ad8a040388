/**
 * The culling effect's page module (src/effects/types.ts, query-view.ts): the second camera's eye (a handle to drag,
 * or typed in the mode's point inputs) and its frustum drawn as lines, and the tree's boxes coloured by verdict:
 * inside (green, accepted with the whole subtree), outside (orange dashed, rejected with it by one plane), straddling
 * (yellow, opened). The mesh shows the verdicts on its triangles: the kept ones (to draw) in sky blue, the culled ones
 * dimmed, the ones not decided yet in the mesh's own colour; stepping the recorded cull marks what it has decided so
 * far, a moving camera what each live frame keeps. The readouts count the triangles to draw against the total and the
 * box tests against the tree's nodes.
 */
import * as THREE from 'three';
import {
  CULL_MARK_INSIDE,
  CULL_MARK_OUTSIDE,
  CULL_MARK_STRADDLING,
  CULL_TRI_CULLED,
  CULL_TRI_KEPT,
  cullReducer,
  type CullLeaves,
  type CullStepState,
} from '../../app/proximity-timeline';
import { describeProximityEvent, planeName } from '../../ui/narrate-proximity';
import type { DrawFrame } from '../../ui/modes/registry';
import { MARK_ACCEPTED, MARK_REJECTED, MARK_SKIPPED, MARK_STRADDLING } from '../../ui/tree-view';
import { CLOSEST_HIT_COLOR, CURRENT_COLOR, MISS_COLOR } from '../../view/palette';
import type { WireBatch } from '../../worker/event-codec';
import type { EffectContext, EffectModule } from '../types';
import {
  fmt,
  handleObject,
  markSubtree,
  num,
  QueryViewBase,
  showReadouts,
  soFar,
  type Vec3,
} from '../query/query-view';

/** Accepted boxes: bluish green (Okabe-Ito), distinct from the orange of rejected ones. */
const INSIDE_COLOR = 0x009e73;
const STRADDLING_COLOR = CLOSEST_HIT_COLOR;
/** The mesh's kept triangles (sky blue, Okabe-Ito) and its culled ones (dimmed toward the background). */
const KEPT_COLOR = 0x56b4e9;
const CULLED_COLOR = 0x3b3f48;

/**
 * A polynomial hash of a u32 sequence (the drawn index buffer of a mark), so a test can compare the marked
 * triangles with its own set without moving them all through the test hook.
 */
export function indexChecksum(a: ArrayLike<number>, n: number): number {
  let h = 0;
  for (let k = 0; k < n; k++) h = (Math.imul(h, 31) + a[k]) >>> 0;
  return h;
}

/**
 * One class of marked triangles (kept or culled): an index subset of the scene's mesh drawn over it (same
 * positions and normals; the scene's mesh is pushed back by its polygon offset, so the mark wins the depth test).
 */
class TriangleMark {
  readonly mesh: THREE.Mesh;
  private readonly index: THREE.BufferAttribute;
  count = 0;

  constructor(position: THREE.BufferAttribute, normal: THREE.BufferAttribute, triangles: number, color: number) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', position);
    g.setAttribute('normal', normal);
    this.index = new THREE.BufferAttribute(new Uint32Array(3 * triangles), 1);
    this.index.setUsage(THREE.DynamicDrawUsage);
    g.setIndex(this.index);
    g.setDrawRange(0, 0);
    g.computeBoundingSphere();
    this.mesh = new THREE.Mesh(
      g,
      new THREE.MeshStandardMaterial({ color, roughness: 0.75, metalness: 0, side: THREE.DoubleSide }),
    );
  }

  /** Marks the triangles t with marks[t] === mark (in ascending order). */
  set(indices: Uint32Array, marks: Uint8Array, mark: number): void {
    const out = this.index.array as Uint32Array;
    let n = 0;
    for (let t = 0; t < marks.length; t++) {
      if (marks[t] !== mark) continue;
      out[n++] = indices[3 * t];
      out[n++] = indices[3 * t + 1];
      out[n++] = indices[3 * t + 2];
    }
    this.count = n / 3;
    this.index.needsUpdate = true;
    this.mesh.geometry.setDrawRange(0, n);
    this.mesh.visible = n > 0;
  }

  /** What is drawn: the triangle count and the checksum of the drawn indices. */
  drawn(): { triangles: number; checksum: number } {
    return { triangles: this.count, checksum: indexChecksum(this.index.array, 3 * this.count) };
  }
}

interface CullFrame {
  planes: Float64Array;
  corners: Float64Array;
  eye: Vec3;
  verdicts: Uint8Array;
  visible: Uint32Array;
  visibleCount: number;
  /** With a recorded frame: the tree's leaf order, so each step's decided triangles can be marked. */
  leaves: CullLeaves | null;
  nodesClassified: number;
  trianglesTested: number;
  trianglesAccepted: number;
  triangles: number;
  ms: number;
  events: WireBatch[];
}

/** Corner pairs of the frustum's 12 edges (corners: near 0-3, far 4-7). */
const EDGES = [0, 1, 1, 2, 2, 3, 3, 0, 4, 5, 5, 6, 6, 7, 7, 4, 0, 4, 1, 5, 2, 6, 3, 7];

class CullingView extends QueryViewBase<CullFrame, CullStepState> {
  readonly pointName = "Second camera's eye";
  readonly handle: THREE.Mesh;
  private readonly frustum: THREE.LineSegments;
  private readonly kept: TriangleMark;
  private readonly culled: TriangleMark;
  /** Per input-order triangle, the marks drawn now (CULL_TRI_*), and what they were made from. */
  private readonly marks: Uint8Array;
  private marked: { frame: CullFrame; step: number } | null = null;

  constructor(ctx: EffectContext) {
    super(ctx, 'culling-effect', 'Frustum culling');
    this.handle = handleObject(ctx.view.radius, 0xffffff, 'cull-eye');
    this.frustum = new THREE.LineSegments(
      new THREE.BufferGeometry().setAttribute('position', new THREE.BufferAttribute(new Float32Array(72), 3)),
      new THREE.LineBasicMaterial({ color: 0xffffff, transparent: true, opacity: 0.8 }),
    );
    this.frustum.frustumCulled = false;
    const triangles = ctx.indices.length / 3;
    const shape = new THREE.BufferGeometry();
    shape.setAttribute('position', new THREE.BufferAttribute(ctx.positions, 3));
    shape.setIndex(new THREE.BufferAttribute(ctx.indices, 1));
    shape.computeVertexNormals();
    const position = shape.getAttribute('position') as THREE.BufferAttribute;
    const normal = shape.getAttribute('normal') as THREE.BufferAttribute;
    this.kept = new TriangleMark(position, normal, triangles, KEPT_COLOR);
    this.culled = new TriangleMark(position, normal, triangles, CULLED_COLOR);
    this.kept.mesh.name = 'cull-kept';
    this.culled.mesh.name = 'cull-culled';
    this.marks = new Uint8Array(triangles);
    this.addObjects(this.frustum, this.handle, this.kept.mesh, this.culled.mesh);
  }

  /**
   * Marks the mesh's triangles: at a recorded step, those decided so far (the state's); else the live frame's
   * verdict (its visible set kept, the rest culled). Redone only when the frame or the step changes.
   */
  private markTriangles(d: CullFrame, s: CullStepState | null): void {
    const step = s ? s.step : -2;
    if (this.marked && this.marked.frame === d && this.marked.step === step) return;
    this.marked = { frame: d, step };
    if (s && s.tri.length === this.marks.length) this.marks.set(s.tri);
    else if (s) this.marks.fill(0);
    else {
      this.marks.fill(CULL_TRI_CULLED);
      for (let k = 0; k < d.visibleCount; k++) this.marks[d.visible[k]] = CULL_TRI_KEPT;
    }
    this.kept.set(this.ctx.indices, this.marks, CULL_TRI_KEPT);
    this.culled.set(this.ctx.indices, this.marks, CULL_TRI_CULLED);
  }

  protected pointOf(d: CullFrame): Vec3 {
    return d.eye;
  }

  protected reducerOf(d: CullFrame) {
    return cullReducer(d.verdicts.length, d.leaves ?? undefined);
  }

  protected place(d: CullFrame): void {
    const a = this.frustum.geometry.getAttribute('position') as THREE.BufferAttribute;
    for (let k = 0; k < EDGES.length; k++) {
      const c = 3 * EDGES[k];
      a.setXYZ(k, d.corners[c], d.corners[c + 1], d.corners[c + 2]);
    }
    a.needsUpdate = true;
    this.frustum.geometry.computeBoundingSphere();
    this.frustum.visible = true;
  }

  /** Boxes and tree marks of a verdict array (the recorded state's, or the live frame's). */
  private drawVerdicts(f: DrawFrame, verdicts: Uint8Array): void {
    for (let node = 0; node < verdicts.length; node++) {
      const v = verdicts[node];
      if (v === CULL_MARK_INSIDE) {
        markSubtree(f, node, MARK_ACCEPTED, MARK_ACCEPTED);
        const o = f.boxOverlay(node, INSIDE_COLOR, 0.8, false);
        if (o) f.overlay.push(o);
      } else if (v === CULL_MARK_OUTSIDE) {
        markSubtree(f, node, MARK_REJECTED, MARK_SKIPPED);
        const o = f.boxOverlay(node, MISS_COLOR, 0.45, true);
        if (o) f.overlay.push(o);
      }
    }
    for (let node = 0; node < verdicts.length; node++) {
      if (verdicts[node] !== CULL_MARK_STRADDLING) continue;
      f.marks[node] = MARK_STRADDLING;
      // Only the straddling leaves: the inner ones are the ancestors of everything else and would bury it.
      if (f.tree.topo.left[node] < 0) {
        const o = f.boxOverlay(node, STRADDLING_COLOR, 0.6, false);
        if (o) f.overlay.push(o);
      }
    }
  }

  draw(f: DrawFrame): number {
    const d = this.live;
    if (!d) {
      f.narration = 'Placing the second camera…';
      return -1;
    }
    const tl = this.tl;
    const s = this.state();
    const pct = (n: number) => `${((100 * n) / Math.max(1, d.triangles)).toFixed(1)}%`;
    this.markTriangles(d, s);
    if (!tl || !s) {
      this.drawVerdicts(f, d.verdicts);
      this.rows(d, null);
      f.narration = tl
        ? `The second camera at (${d.eye.map(num).join(', ')}): the cull is recorded in ${fmt.format(tl.length)} steps. Press Play in the player, or → to step through it.`
        : `Frame ${this.frameNo}: ${fmt.format(d.visibleCount)} of ${fmt.format(d.triangles)} triangles (${pct(d.visibleCount)}) to draw, after ${fmt.format(d.nodesClassified)} box tests.`;
      return -1;
    }
    this.drawVerdicts(f, s.verdict);
    const ev = tl.proximityEvent(tl.cursor);
    let current = -1;
    if (ev.kind === 'node-classified') {
      current = ev.node;
      const o = f.boxOverlay(ev.node, CURRENT_COLOR, 1, ev.verdict === 'outside');
      if (o) f.overlay.push(o);
      f.labels.push({
        position: f.labelPoint(ev.node),
        text:
          ev.verdict === 'inside'
            ? `inside: ${fmt.format(ev.triangles)} triangles accepted`
            : ev.verdict === 'outside'
              ? `outside the ${planeName(ev.plane)} plane: ${fmt.format(ev.triangles)} rejected`
              : 'straddling: open it',
        kind: ev.verdict === 'inside' ? 'hit' : ev.verdict === 'outside' ? 'miss' : 'info',
      });
    } else if (ev.kind === 'cull-triangle-tested') current = ev.node;
    this.rows(d, s);
    let text = describeProximityEvent(ev);
    if (s.done) text += ` That is ${pct(s.counters.visible)} of the ${fmt.format(d.triangles)} triangles.`;
    f.narration = text;
    return current;
  }

  private rows(d: CullFrame, s: CullStepState | null): void {
    let inside = 0;
    let outside = 0;
    let straddling = 0;
    for (const v of d.verdicts) {
      if (v === CULL_MARK_INSIDE) inside++;
      else if (v === CULL_MARK_OUTSIDE) outside++;
      else if (v === CULL_MARK_STRADDLING) straddling++;
    }
    const c = s?.counters;
    const so = (now: number | undefined, total: number) => soFar(s, now, total);
    showReadouts(this.readouts, [
      ['Eye', d.eye.map(num).join(', ')],
      ['Triangles to draw', `${so(c?.visible, d.visibleCount)} of ${fmt.format(d.triangles)} in the mesh`],
      ['Box tests', `${so(c?.nodesClassified, d.nodesClassified)} (${fmt.format(d.verdicts.length)} nodes)`],
      ['Accepted (inside)', so(c?.inside, inside)],
      ['Rejected (outside)', so(c?.outside, outside)],
      ['Straddling (opened)', so(c?.straddling, straddling)],
      ['Triangle-box tests', so(c?.trianglesTested, d.trianglesTested)],
      ['On the mesh', 'blue: kept (to draw) · dark: culled · pale: not decided yet'],
      ['Query time (fast path)', `${d.ms.toFixed(3)} ms`],
    ]);
  }

  snapshot(): Record<string, unknown> {
    const d = this.live;
    const s = this.state();
    return {
      eye: d?.eye ?? null,
      visible: d?.visibleCount ?? null,
      nodesClassified: d?.nodesClassified ?? null,
      trianglesTested: d?.trianglesTested ?? null,
      triangles: d?.triangles ?? null,
      planes: d ? Array.from(d.planes) : null,
      steps: this.tl?.length ?? 0,
      atStep: s ? { ...s.counters, done: s.done } : null,
      readouts: this.readouts.textContent,
      marked: { kept: this.kept.drawn(), culled: this.culled.drawn() },
    };
  }
}

export const cullingEffect: EffectModule = {
  id: 'culling',
  simulation: 'culling',
  records: true,
  createView: (ctx) => new CullingView(ctx),
};
