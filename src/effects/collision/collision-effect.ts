/**
 * The collision effect's page module (src/effects/types.ts, query-view.ts): mesh B (a copy of the scene's mesh, in
 * purple) drawn where the frame's transform puts it, its centre a handle to drag (or typed in the mode's point
 * inputs), and the contact triangles (both triangles of each intersecting pair) in vermillion. Stepping the recorded
 * query lights up the overlapping box pairs level by level: at each step, the boxes of A (blue) and of B (purple) at
 * the current pair's depths that have overlapped so far, and the pair under test, solid when its boxes overlap and
 * dashed when they are apart (pruned). The readouts count box-pair and triangle-pair tests against brute force's n x m.
 */
import * as THREE from 'three';
import { collideReducer, PAIR_APART, PAIR_OVERLAP, type CollideStepState } from '../../app/proximity-timeline';
import { describeProximityEvent } from '../../ui/narrate-proximity';
import type { DrawFrame } from '../../ui/modes/registry';
import { MARK_APART, MARK_VISITED } from '../../ui/tree-view';
import type { OverlayBox } from '../../view/overlay-boxes';
import { BEYOND_COLOR, HIT_COLOR, MISS_COLOR } from '../../view/palette';
import type { WireBatch } from '../../worker/event-codec';
import type { EffectContext, EffectModule } from '../types';
import { fmt, handleObject, num, QueryViewBase, showReadouts, soFar, type Vec3 } from '../query/query-view';

const B_COLOR = BEYOND_COLOR;
const CONTACT_COLOR = 0xd55e00;

interface CollideFrame {
  transform: Float64Array;
  boxesB: Float32Array;
  pairs: Uint32Array;
  pairCount: number;
  boxPairTests: number;
  trianglePairTests: number;
  trianglesA: number;
  trianglesB: number;
  centerB: Vec3;
  ms: number;
  events: WireBatch[];
}

class CollisionView extends QueryViewBase<CollideFrame, CollideStepState> {
  readonly pointName = 'Centre of mesh B';
  readonly handle: THREE.Mesh;
  private readonly meshB: THREE.Mesh;
  private readonly contacts: THREE.Mesh;
  /** Contact pairs drawn now (by reference and count, to rebuild the geometry only when they change). */
  private drawnContacts: { of: unknown; n: number } = { of: null, n: -1 };

  constructor(ctx: EffectContext) {
    super(ctx, 'collision-effect', 'Collision: A (the scene) against B (purple)');
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(ctx.positions, 3));
    g.setIndex(new THREE.BufferAttribute(ctx.indices, 1));
    g.computeVertexNormals();
    this.meshB = new THREE.Mesh(
      g,
      new THREE.MeshStandardMaterial({ color: 0xb58bd0, roughness: 0.8, transparent: true, opacity: 0.7 }),
    );
    this.meshB.matrixAutoUpdate = false;
    this.meshB.name = 'collision-mesh-b';
    this.contacts = new THREE.Mesh(
      new THREE.BufferGeometry(),
      new THREE.MeshBasicMaterial({ color: CONTACT_COLOR, side: THREE.DoubleSide, depthTest: false }),
    );
    this.contacts.renderOrder = 7;
    this.contacts.frustumCulled = false;
    this.handle = handleObject(ctx.view.radius, 0xffffff, 'collision-b-centre');
    this.addObjects(this.meshB, this.contacts, this.handle);
  }

  protected pointOf(d: CollideFrame): Vec3 {
    return d.centerB;
  }

  protected reducerOf(d: CollideFrame) {
    const nodes = d.boxesB.length / 6;
    return collideReducer(nodes, nodes);
  }

  protected place(d: CollideFrame): void {
    const t = d.transform;
    this.meshB.matrix.set(t[0], t[1], t[2], t[3], t[4], t[5], t[6], t[7], t[8], t[9], t[10], t[11], 0, 0, 0, 1);
    this.meshB.matrixWorldNeedsUpdate = true;
    this.meshB.visible = true;
  }

  /** Both triangles of each pair (A's as drawn, B's under the transform) as one vermillion mesh. */
  private showContacts(pairs: ArrayLike<number>, n: number): void {
    if (this.drawnContacts.of === pairs && this.drawnContacts.n === n) return;
    this.drawnContacts = { of: pairs, n };
    const p = this.ctx.positions;
    const idx = this.ctx.indices;
    const t = this.live!.transform;
    const out = new Float32Array(18 * n);
    let k = 0;
    for (let i = 0; i < n; i++) {
      for (let side = 0; side < 2; side++) {
        const tri = pairs[2 * i + side];
        for (let v = 0; v < 3; v++) {
          const o = 3 * idx[3 * tri + v];
          const x = p[o];
          const y = p[o + 1];
          const z = p[o + 2];
          if (side === 0) {
            out[k++] = x;
            out[k++] = y;
            out[k++] = z;
          } else {
            for (let r = 0; r < 3; r++) out[k++] = t[4 * r] * x + t[4 * r + 1] * y + t[4 * r + 2] * z + t[4 * r + 3];
          }
        }
      }
    }
    this.contacts.geometry.setAttribute('position', new THREE.BufferAttribute(out, 3));
    this.contacts.visible = n > 0;
  }

  private boxB(node: number, color: number, opacity: number, dashed: boolean): OverlayBox {
    return { bounds: this.live!.boxesB, offset: 6 * node, color, opacity, dashed };
  }

  draw(f: DrawFrame): number {
    const d = this.live;
    if (!d) {
      f.narration = 'Placing mesh B…';
      return -1;
    }
    const tl = this.tl;
    const s = this.state();
    const brute = fmt.format(d.trianglesA * d.trianglesB);
    if (!tl || !s) {
      this.showContacts(d.pairs, d.pairCount);
      this.rows(d, null);
      f.narration = tl
        ? `Mesh B at (${d.centerB.map(num).join(', ')}): the query is recorded in ${fmt.format(tl.length)} steps. Press Play in the player, or → to step through it.`
        : `Frame ${this.frameNo}: ${fmt.format(d.pairCount)} intersecting triangle pairs after ${fmt.format(d.boxPairTests)} box-pair tests and ${fmt.format(d.trianglePairTests)} triangle-pair tests (brute force: ${brute}).`;
      return -1;
    }
    const topo = f.tree.topo;
    for (let node = 0; node < s.markA.length; node++) {
      if (s.markA[node] === PAIR_OVERLAP) f.marks[node] = MARK_VISITED;
      else if (s.markA[node] === PAIR_APART) f.marks[node] = MARK_APART;
    }
    const pair = s.pair;
    if (pair) {
      // Level by level: the boxes at the current pair's depths that have overlapped so far.
      const da = topo.depth[pair.a];
      const db = topo.depth[pair.b];
      for (let node = 0; node < s.markA.length; node++) {
        if (s.markA[node] === PAIR_OVERLAP && topo.depth[node] === da && node !== pair.a) {
          const o = f.boxOverlay(node, HIT_COLOR, 0.35, false);
          if (o) f.overlay.push(o);
        }
        if (s.markB[node] === PAIR_OVERLAP && topo.depth[node] === db && node !== pair.b) {
          f.overlay.push(this.boxB(node, B_COLOR, 0.35, false));
        }
      }
      const o = f.boxOverlay(pair.a, pair.overlap ? HIT_COLOR : MISS_COLOR, 1, !pair.overlap);
      if (o) f.overlay.push(o);
      f.overlay.push(this.boxB(pair.b, pair.overlap ? B_COLOR : MISS_COLOR, 1, !pair.overlap));
      f.labels.push({
        position: f.labelPoint(pair.a),
        text: pair.overlap ? `A ${pair.a} ∩ B ${pair.b}: overlap` : `A ${pair.a}, B ${pair.b}: apart, pruned`,
        kind: pair.overlap ? 'hit' : 'miss',
      });
    }
    this.showContacts(s.contacts, s.contacts.length / 2);
    this.rows(d, s);
    const ev = tl.proximityEvent(tl.cursor);
    let text = describeProximityEvent(ev);
    if (s.done) text += ` Brute force tests all ${brute} triangle pairs.`;
    f.narration = text;
    return pair ? pair.a : -1;
  }

  private rows(d: CollideFrame, s: CollideStepState | null): void {
    const c = s?.counters;
    const so = (now: number | undefined, total: number) => soFar(s, now, total);
    showReadouts(this.readouts, [
      ['Centre of B', d.centerB.map(num).join(', ')],
      ['Intersecting triangle pairs', so(c?.pairs, d.pairCount)],
      ['Box-pair tests', so(c?.boxPairTests, d.boxPairTests)],
      ...(c
        ? ([['Overlapping / apart (pruned)', `${fmt.format(c.overlapping)} / ${fmt.format(c.apart)}`]] as const)
        : []),
      [
        'Triangle-pair tests',
        `${so(c?.trianglePairTests, d.trianglePairTests)} (brute force: ${fmt.format(d.trianglesA * d.trianglesB)})`,
      ],
      ['Query time (fast path)', `${d.ms.toFixed(3)} ms`],
    ]);
  }

  snapshot(): Record<string, unknown> {
    const d = this.live;
    const s = this.state();
    return {
      centerB: d?.centerB ?? null,
      transform: d ? Array.from(d.transform) : null,
      pairs: d?.pairCount ?? null,
      boxPairTests: d?.boxPairTests ?? null,
      trianglePairTests: d?.trianglePairTests ?? null,
      steps: this.tl?.length ?? 0,
      atStep: s ? { ...s.counters, done: s.done } : null,
      readouts: this.readouts.textContent,
    };
  }
}

export const collisionEffect: EffectModule = {
  id: 'collision',
  simulation: 'collision',
  records: true,
  createView: (ctx) => new CollisionView(ctx),
};
