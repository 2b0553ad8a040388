/**
 * The nearest-point effect's page module (src/effects/types.ts, query-view.ts): the probe (dragged in the view, or
 * typed in the mode's point inputs), the search sphere at the current radius, the closest point so far with a line
 * to it, and the boxes tested (within the radius: solid) and pruned (beyond it: faded, with their subtrees marked in
 * the tree view). Stepping the recorded search shows the radius shrinking as closer triangles are found; the
 * readouts count box and triangle tests against brute force's one test per triangle.
 */
import * as THREE from 'three';
import {
  NEAR_LEAF,
  NEAR_PRUNED,
  NEAR_WITHIN,
  nearestReducer,
  type NearestStepState,
} from '../../app/proximity-timeline';
import { describeProximityEvent } from '../../ui/narrate-proximity';
import type { DrawFrame } from '../../ui/modes/registry';
import { MARK_PRUNED_BEYOND, MARK_SKIPPED, MARK_VISITED } from '../../ui/tree-view';
import { BEYOND_COLOR, CLOSEST_HIT_COLOR, CURRENT_COLOR, HIT_COLOR, VISITED_COLOR } from '../../view/palette';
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

interface NearestFrame {
  probe: Vec3;
  prim: number;
  distance: number;
  point: Vec3;
  boxTests: number;
  triangleTests: number;
  triangles: number;
  nodes: number;
  ms: number;
  events: WireBatch[];
}

class NearestView extends QueryViewBase<NearestFrame, NearestStepState> {
  readonly pointName = 'Probe';
  readonly handle: THREE.Mesh;
  private readonly sphere: THREE.LineSegments;
  private readonly closest: THREE.Mesh;
  private readonly line: THREE.Line;

  constructor(ctx: EffectContext) {
    super(ctx, 'nearest-effect', 'Nearest point');
    const r = ctx.view.radius;
    this.handle = handleObject(r, 0xffffff, 'nearest-probe');
    this.sphere = new THREE.LineSegments(
      new THREE.WireframeGeometry(new THREE.SphereGeometry(1, 24, 12)),
      new THREE.LineBasicMaterial({ color: CLOSEST_HIT_COLOR, transparent: true, opacity: 0.35 }),
    );
    this.closest = handleObject(r * 0.6, CLOSEST_HIT_COLOR, 'nearest-closest');
    this.line = new THREE.Line(
      new THREE.BufferGeometry().setAttribute('position', new THREE.BufferAttribute(new Float32Array(6), 3)),
      new THREE.LineBasicMaterial({ color: CLOSEST_HIT_COLOR, depthTest: false }),
    );
    this.line.renderOrder = 7;
    this.addObjects(this.sphere, this.line, this.closest, this.handle);
  }

  protected pointOf(d: NearestFrame): Vec3 {
    return d.probe;
  }

  protected reducerOf(d: NearestFrame) {
    return nearestReducer(d.nodes);
  }

  protected place(): void {}

  private showSphere(radius: number, point: Vec3 | null): void {
    const d = this.live!;
    const ok = Number.isFinite(radius) && point !== null;
    this.sphere.visible = ok;
    this.closest.visible = ok;
    this.line.visible = ok;
    if (!ok) return;
    this.sphere.position.set(...d.probe);
    this.sphere.scale.setScalar(Math.max(radius, 1e-9));
    this.closest.position.set(...point);
    const a = this.line.geometry.getAttribute('position') as THREE.BufferAttribute;
    a.setXYZ(0, ...d.probe);
    a.setXYZ(1, ...point);
    a.needsUpdate = true;
  }

  draw(f: DrawFrame): number {
    const d = this.live;
    if (!d) {
      f.narration = 'Starting the nearest-point search…';
      return -1;
    }
    const tl = this.tl;
    const s = this.state();
    const n = fmt.format(d.triangles);
    if (!tl || !s) {
      this.showSphere(d.distance, d.prim >= 0 ? d.point : null);
      this.rows(d, null);
      f.narration = tl
        ? `A probe at (${d.probe.map(num).join(', ')}): the search is recorded in ${fmt.format(tl.length)} steps. Press Play in the player, or → to step through it.`
        : `Frame ${this.frameNo}: the closest point is on triangle ${d.prim}, ${num(d.distance)} away, after ${fmt.format(d.boxTests)} box tests and ${fmt.format(d.triangleTests)} triangle tests (brute force: ${n}).`;
      return -1;
    }
    // Tree marks and boxes: visited (within the radius) and pruned (beyond it) with their subtrees.
    const topo = f.tree.topo;
    for (let node = 0; node < s.status.length; node++) {
      const st = s.status[node];
      if (st === NEAR_WITHIN || st === NEAR_LEAF) {
        f.marks[node] = MARK_VISITED;
        const o = f.boxOverlay(node, VISITED_COLOR, 0.35, false);
        if (o) f.overlay.push(o);
      }
    }
    for (let node = 0; node < s.status.length; node++) {
      if (s.status[node] !== NEAR_PRUNED) continue;
      markSubtree(f, node, MARK_PRUNED_BEYOND, MARK_SKIPPED);
      const o = f.boxOverlay(node, BEYOND_COLOR, 0.3, true);
      if (o) f.overlay.push(o);
    }
    const ev = tl.proximityEvent(tl.cursor);
    if (s.current >= 0) {
      const o = f.boxOverlay(s.current, CURRENT_COLOR, 1, false);
      if (o) f.overlay.push(o);
    }
    if (ev.kind === 'near-box-tested') {
      const o = f.boxOverlay(ev.node, ev.within ? HIT_COLOR : BEYOND_COLOR, 1, !ev.within);
      if (o) f.overlay.push(o);
      f.labels.push({
        position: f.labelPoint(ev.node),
        text: ev.within ? `${num(ev.distance)} ≤ radius` : `${num(ev.distance)} > radius`,
        kind: ev.within ? 'hit' : 'beyond',
      });
    } else if (ev.kind === 'near-pruned') {
      f.labels.push({
        position: f.labelPoint(ev.node),
        text: `pruned: ${fmt.format(ev.trianglesSkipped)} triangles skipped (beyond the radius)`,
        kind: 'beyond',
      });
    } else if (ev.kind === 'near-leaf-entered' && topo.left[ev.node] < 0) {
      f.labels.push({
        position: f.labelPoint(ev.node),
        text: `leaf: ${ev.count} triangle${ev.count === 1 ? '' : 's'} to measure`,
        kind: 'info',
      });
    }
    if (s.best)
      f.labels.push({ position: s.best.point, text: `closest so far: ${num(s.best.distance)}`, kind: 'hitpoint' });
    this.showSphere(s.radius, s.best ? s.best.point : null);
    this.rows(d, s);
    let text = describeProximityEvent(ev);
    if (s.done) {
      text += ` Brute force would measure all ${n} triangles; ${fmt.format(s.counters.trianglesSkipped)} were skipped in ${fmt.format(s.counters.pruned)} pruned subtrees.`;
    }
    f.narration = text;
    return s.current;
  }

  private rows(d: NearestFrame, s: NearestStepState | null): void {
    const so = (now: number, total: number) => soFar(s, now, total);
    showReadouts(this.readouts, [
      ['Probe', d.probe.map(num).join(', ')],
      ['Closest triangle', s ? (s.best ? String(s.best.prim) : '–') : String(d.prim)],
      ['Distance', num(s ? (s.best?.distance ?? Infinity) : d.distance)],
      ['Search radius', num(s ? s.radius : d.distance)],
      ['Box tests', so(s?.counters.boxTests ?? d.boxTests, d.boxTests)],
      [
        'Triangle tests',
        `${so(s?.counters.triangleTests ?? d.triangleTests, d.triangleTests)} (brute force: ${fmt.format(d.triangles)})`,
      ],
      ...(s
        ? ([
            [
              'Pruned subtrees',
              `${fmt.format(s.counters.pruned)} (${fmt.format(s.counters.trianglesSkipped)} triangles)`,
            ],
          ] as const)
        : []),
      ['Query time (fast path)', `${d.ms.toFixed(3)} ms`],
    ]);
  }

  snapshot(): Record<string, unknown> {
    const d = this.live;
    const s = this.state();
    return {
      probe: d?.probe ?? null,
      prim: d?.prim ?? null,
      distance: d?.distance ?? null,
      boxTests: d?.boxTests ?? null,
      triangleTests: d?.triangleTests ?? null,
      triangles: d?.triangles ?? null,
      steps: this.tl?.length ?? 0,
      atStep: s
        ? {
            radius: s.radius,
            boxTests: s.counters.boxTests,
            triangleTests: s.counters.triangleTests,
            best: s.best?.prim ?? -1,
            done: s.done,
          }
        : null,
      readouts: this.readouts.textContent,
    };
  }
}

export const nearestEffect: EffectModule = {
  id: 'nearest',
  simulation: 'nearest',
  records: true,
  createView: (ctx) => new NearestView(ctx),
};
