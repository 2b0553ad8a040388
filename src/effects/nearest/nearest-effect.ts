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
  type ProximityTimeline,
} from '../../app/proximity-timeline';
import { describeProximityEvent } from '../../ui/narrate-proximity';
import type { DrawFrame } from '../../ui/modes/registry';
import { MARK_PRUNED_BEYOND, MARK_SKIPPED, MARK_VISITED } from '../../ui/tree-view';
import { BEYOND_COLOR, CLOSEST_HIT_COLOR, CURRENT_COLOR, HIT_COLOR, VISITED_COLOR } from '../../view/palette';
import type { WireBatch } from '../../worker/event-codec';
import type { AppState } from '../../app/state';
import type { EffectContext, EffectModule, EffectParams } from '../types';
import {
  disposeObjects,
  fmt,
  handleObject,
  markSubtree,
  num,
  queryParams,
  showReadouts,
  timelineOf,
  type QueryEffectView,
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

class NearestView implements QueryEffectView {
  readonly section = document.createElement('div');
  readonly pointName = 'Probe';
  readonly handle: THREE.Mesh;
  private readonly sphere: THREE.LineSegments;
  private readonly closest: THREE.Mesh;
  private readonly line: THREE.Line;
  private readonly readouts = document.createElement('dl');
  private live: NearestFrame | null = null;
  private frameNo = 0;
  private tl: ProximityTimeline<NearestStepState> | null = null;

  constructor(private readonly ctx: EffectContext) {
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
    for (const o of [this.handle, this.sphere, this.closest, this.line]) o.visible = false;
    ctx.view.addObject(this.sphere, this.line, this.closest, this.handle);
    this.section.className = 'query-effect';
    this.section.dataset.testid = 'nearest-effect';
    this.readouts.className = 'query-readouts';
    this.readouts.dataset.testid = 'query-readouts';
    const h = document.createElement('h3');
    h.textContent = 'Nearest point';
    this.section.append(h, this.readouts);
  }

  params(state: Readonly<AppState>): EffectParams {
    return queryParams(state);
  }

  point(): Vec3 | null {
    return this.live ? this.live.probe : null;
  }

  timeline(): ProximityTimeline<NearestStepState> | null {
    return this.tl;
  }

  frame(data: Record<string, unknown>, frame: number): void {
    const d = data as unknown as NearestFrame;
    this.live = d;
    this.frameNo = frame;
    this.tl = timelineOf(d.events, nearestReducer(d.nodes));
    this.handle.position.set(...d.probe);
    this.handle.visible = true;
  }

  private state(): NearestStepState | null {
    return this.tl && this.tl.cursor >= 0 ? this.tl.state() : null;
  }

  describeStep(k: number): string {
    return this.tl && k >= 0 ? describeProximityEvent(this.tl.proximityEvent(k)) : 'start';
  }

  private place(radius: number, point: Vec3 | null): void {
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
      this.place(d.distance, d.prim >= 0 ? d.point : null);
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
    this.place(s.radius, s.best ? s.best.point : null);
    this.rows(d, s);
    let text = describeProximityEvent(ev);
    if (s.done) {
      text += ` Brute force would measure all ${n} triangles; ${fmt.format(s.counters.trianglesSkipped)} were skipped in ${fmt.format(s.counters.pruned)} pruned subtrees.`;
    }
    f.narration = text;
    return s.current;
  }

  private rows(d: NearestFrame, s: NearestStepState | null): void {
    const so = (now: number, total: number) =>
      s && !s.done ? `${fmt.format(now)} of ${fmt.format(total)}` : fmt.format(total);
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

  narration(): string {
    return '';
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

  dispose(): void {
    this.ctx.view.removeObject(this.sphere, this.line, this.closest, this.handle);
    disposeObjects(this.sphere, this.line, this.closest, this.handle);
    this.section.remove();
  }
}

export const nearestEffect: EffectModule = {
  id: 'nearest',
  simulation: 'nearest',
  records: true,
  createView: (ctx) => new NearestView(ctx),
};
