/**
 * The culling effect's page module (src/effects/types.ts, query-view.ts): the second camera's eye (a handle to drag,
 * or typed in the mode's point inputs) and its frustum drawn as lines, and the tree's boxes coloured by verdict:
 * inside (green, accepted with the whole subtree), outside (orange dashed, rejected with it by one plane), straddling
 * (yellow, opened). Stepping the recorded cull shows each verdict as it is made; the readouts count the triangles to
 * draw against the total and the box tests against the tree's nodes.
 */
import * as THREE from 'three';
import {
  CULL_MARK_INSIDE,
  CULL_MARK_OUTSIDE,
  CULL_MARK_STRADDLING,
  cullReducer,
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

interface CullFrame {
  planes: Float64Array;
  corners: Float64Array;
  eye: Vec3;
  verdicts: Uint8Array;
  visible: Uint32Array;
  visibleCount: number;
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

  constructor(ctx: EffectContext) {
    super(ctx, 'culling-effect', 'Frustum culling');
    this.handle = handleObject(ctx.view.radius, 0xffffff, 'cull-eye');
    this.frustum = new THREE.LineSegments(
      new THREE.BufferGeometry().setAttribute('position', new THREE.BufferAttribute(new Float32Array(72), 3)),
      new THREE.LineBasicMaterial({ color: 0xffffff, transparent: true, opacity: 0.8 }),
    );
    this.frustum.frustumCulled = false;
    this.addObjects(this.frustum, this.handle);
  }

  protected pointOf(d: CullFrame): Vec3 {
    return d.eye;
  }

  protected reducerOf(d: CullFrame) {
    return cullReducer(d.verdicts.length);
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
    };
  }
}

export const cullingEffect: EffectModule = {
  id: 'culling',
  simulation: 'culling',
  records: true,
  createView: (ctx) => new CullingView(ctx),
};
