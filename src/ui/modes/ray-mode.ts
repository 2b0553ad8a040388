/**
 * Ray mode: one ray's traversal, recorded in the worker and stepped through. The ray is the app state's `ray`
 * (cast from the inputs, by clicking the mesh, by dragging its origin, from a link or by the embed API); this
 * controller records its traversal on the tree on screen and draws the state's step of it: boxes tested, pruned
 * (with their subtrees), the stack, the triangles tested and the best hit so far.
 */
import type { TraversalEvent } from '../../app/events';
import type { RayStepState } from '../../app/ray-timeline';
import type { RecordedRay } from '../../app/session';
import type { AppState } from '../../app/state';
import type { SceneEffect } from '../../scenes/registry';
import { BEYOND_COLOR, CURRENT_COLOR, HIT_COLOR, MISS_COLOR, PRUNED_COLOR, VISITED_COLOR } from '../../view/palette';
import type { Vec3 } from '../../view/ray-layer';
import type { WireRay } from '../../worker/protocol';
import { el, fmtInt } from '../dom';
import { describeTraversalEvent, formatT, prunedLabel } from '../narrate';
import { RayControls } from '../ray-controls';
import { TracePanel } from '../trace-panel';
import { MARK_PRUNED_BEYOND, MARK_PRUNED_MISSED, MARK_SKIPPED, MARK_STACK, MARK_VISITED } from '../tree-view';
import { agreementOf } from '../agreement';
import type { DrawFrame, ModeContext, ModeController, ShownTree } from './registry';
import { registerMode } from './registry';

type StateRay = NonNullable<AppState['ray']>;

export function toWire(r: StateRay): WireRay {
  const [ox, oy, oz] = r.origin;
  const [dx, dy, dz] = r.direction;
  return { ox, oy, oz, dx, dy, dz, tMin: 0, tMax: Infinity };
}

export function fromWire(r: WireRay): StateRay {
  return { origin: [r.ox, r.oy, r.oz], direction: [r.dx, r.dy, r.dz] };
}

/** The teaching variant the state asks the recording for, in words ('' = the real traversal). */
function variantOf(s: Readonly<AppState>): string {
  const parts: string[] = [];
  if (s.farFirst) parts.push('the far child first');
  if (s.noClosestHitPruning) parts.push('no closest-hit pruning');
  if (s.unpaddedBoxes) parts.push('unpadded boxes');
  return parts.join(' and ');
}

function sameRay(a: AppState['ray'], b: AppState['ray']): boolean {
  if (a === b) return true;
  if (!a || !b) return false;
  return a.origin.every((x, i) => x === b.origin[i]) && a.direction.every((x, i) => x === b.direction[i]);
}

/** A ray from `origin` towards `target` (unit direction), or null when they coincide. */
function rayAimedAt(origin: Vec3, target: Vec3): StateRay | null {
  const d = [target[0] - origin[0], target[1] - origin[1], target[2] - origin[2]];
  const len = Math.hypot(d[0], d[1], d[2]);
  if (!(len > 0)) return null;
  return { origin: [...origin], direction: [d[0] / len, d[1] / len, d[2] / len] };
}

export class RayMode implements ModeController {
  readonly section: HTMLElement;
  private readonly controls: RayControls;
  private readonly trace: TracePanel;
  private defaultRay: StateRay | null = null;
  /** The ray being dragged (shown without its stale traversal until the drag ends), or null. */
  private preview: StateRay | null = null;
  /** A point the ray aims at, kept while the origin is dragged. */
  private aim: Vec3 | null = null;
  private recorded: RecordedRay | null = null;
  /** The ray `recorded` is of (the triangle test, the traversal variant): a state that keeps them keeps the recording. */
  private recordedFor: { ray: StateRay; triangle: string; variant: string } | null = null;
  private touched: Uint8Array | null = null;
  /** Play the next recording when it arrives (a cast by the user, not a link opened at a step). */
  private autoplayNext = false;

  constructor(private readonly ctx: ModeContext) {
    this.controls = new RayControls({
      onCast: (ray) => this.cast(fromWire(ray)),
      onReset: () => this.defaultRay && this.cast(this.defaultRay),
    });
    this.trace = new TracePanel();
    this.section = el('div', { class: 'mode-section' });
    this.section.append(this.controls.root, this.trace.root);

    ctx.view.setIntents({
      onAim: (point) => this.aimAt(point),
      onOriginDrag: (origin, final) => this.dragOrigin(origin, final),
    });
  }

  allowed(effects: ReadonlySet<SceneEffect>): boolean {
    return effects.has('rays');
  }

  timeline(): RecordedRay | null {
    return this.preview ? null : this.recorded;
  }

  boxMask(): Uint8Array | null {
    return this.ctx.store.get().touchedOnly ? this.touched : null;
  }

  /** Casts a ray from the page (inputs, a click, the default): it becomes the state's ray and plays when recorded. */
  cast(ray: StateRay, autoplay = true): void {
    const t = this.ctx.tree();
    if (!t || !this.allowed(t.effects)) return;
    this.preview = null;
    this.autoplayNext = autoplay;
    const s = this.ctx.store.get();
    if (s.mode === 'ray' && sameRay(s.ray, ray)) {
      // The same ray again: replay it from the start.
      this.ctx.store.set({ step: -1 });
      if (this.recorded) this.ctx.timelineChanged({ autoplay });
      return;
    }
    this.ctx.store.set({ mode: 'ray', ray, step: -1 });
  }

  private aimAt(point: Vec3): void {
    const t = this.ctx.tree();
    if (!t || !t.effects.has('rays')) return;
    const base = this.ctx.store.get().ray ?? this.defaultRay;
    if (!base) return;
    const ray = rayAimedAt(base.origin, point);
    if (!ray) return;
    this.aim = point;
    this.cast(ray);
  }

  private dragOrigin(origin: Vec3, final: boolean): void {
    const base = this.preview ?? this.ctx.store.get().ray;
    if (!base) return;
    const d = base.direction;
    const target: Vec3 = this.aim ?? [base.origin[0] + d[0], base.origin[1] + d[1], base.origin[2] + d[2]];
    const ray = rayAimedAt(origin, target);
    if (!ray) return;
    if (final) {
      this.cast(ray);
      return;
    }
    // While dragging, the moved ray is shown without its (now stale) traversal; the state changes at the drop.
    this.preview = ray;
    this.controls.show(toWire(ray));
    this.ctx.timelineChanged();
    this.ctx.redraw();
  }

  ensureTimeline(): Promise<void> {
    return this.ctx.work.idle();
  }

  sceneReady(tree: ShownTree): void {
    this.recorded = null;
    this.recordedFor = null;
    this.touched = null;
    this.preview = null;
    this.aim = null;
    this.defaultRay = this.makeDefaultRay(tree.aim ?? this.aimTarget(tree.positions, tree.indices));
    const s = this.ctx.store.get();
    this.controls.show(toWire(s.ray ?? this.defaultRay));
    this.record(s);
  }

  stateChanged(s: Readonly<AppState>, prev: Readonly<AppState>): void {
    if (
      !sameRay(s.ray, prev.ray) ||
      s.triangle !== prev.triangle ||
      s.mode !== prev.mode ||
      variantOf(s) !== variantOf(prev)
    )
      this.record(s);
    if (s.ray && !sameRay(s.ray, prev.ray)) this.controls.show(toWire(s.ray));
  }

  /** Records the state's ray if it is not the one recorded (only in ray mode: other modes never trace). */
  private record(s: Readonly<AppState>): void {
    const tree = this.ctx.tree();
    if (!s.ray || s.mode !== 'ray' || !tree || !tree.effects.has('rays')) {
      if (!s.ray && this.recorded) {
        this.recorded = null;
        this.recordedFor = null;
        this.touched = null;
        this.ctx.timelineChanged();
      }
      return;
    }
    const variant = variantOf(s);
    const rf = this.recordedFor;
    if (rf && sameRay(rf.ray, s.ray) && rf.triangle === s.triangle && rf.variant === variant) return;
    const ray = s.ray;
    const triangle = s.triangle;
    this.recordedFor = { ray, triangle, variant };
    this.recorded = null;
    this.touched = null;
    this.ctx.timelineChanged();
    const autoplay = this.autoplayNext;
    this.autoplayNext = false;
    const options = {
      triangle,
      farFirst: s.farFirst,
      noClosestHitPruning: s.noClosestHitPruning,
      unpaddedBoxes: s.unpaddedBoxes,
    };
    const lossy = s.unpaddedBoxes;
    const job = this.ctx.session.recordRay(toWire(ray), options).then((tl) => {
      if (this.recordedFor?.ray !== ray || this.recordedFor.variant !== variant || this.ctx.tree() !== tree) return;
      this.recorded = tl;
      const r = tl.result;
      this.trace.showAgreement(agreementOf(r.recorded, r.fast, r.fastEngine, false, variant || null, lossy));
      const touched = new Uint8Array(tree.topo.nodeCount);
      for (const b of tl.final().boxes) touched[b.node] = 1;
      this.touched = touched;
      // About 20 s for the whole traversal, within the speed steps.
      this.ctx.player.setSpeed(Math.max(4, Math.min(64, tl.length / 20)));
      this.ctx.timelineChanged({ autoplay });
    });
    job.catch((err: unknown) => {
      if (this.recordedFor?.ray === ray) this.recordedFor = null;
      const m = err instanceof Error ? err.message : String(err);
      if (m !== 'superseded' && m !== 'cancelled') this.ctx.panel.setError(`Recording the ray failed: ${m}`);
    });
    this.ctx.work.track(job);
  }

  clear(): void {
    this.ctx.view.ray.setRayVisible(false);
    this.ctx.view.setBoxesDimmed(false);
  }

  describe(): string {
    const tl = this.timeline();
    const ray = this.preview ?? this.ctx.store.get().ray;
    const tree = this.ctx.tree();
    if (!ray || !tl || !tree) return ray ? '' : 'No ray yet.';
    const s = tl.state();
    const f = (v: number) => String(Number(v.toFixed(3)));
    const parts = [
      `The ray starts at (${ray.origin.map(f).join(', ')}) and points along (${ray.direction.map(f).join(', ')}).`,
    ];
    if (s.currentNode >= 0) parts.push(`Now at node ${s.currentNode}, depth ${tree.topo.depth[s.currentNode]}.`);
    parts.push(
      s.stack.length > 0
        ? `Stack, top first: ${[...s.stack]
            .reverse()
            .map((n) => `node ${n}`)
            .join(', ')}.`
        : 'The stack is empty.',
    );
    const c = s.counters;
    const r = tl.result.recorded;
    parts.push(
      `${fmtInt(c.boxTests)} of ${fmtInt(r.boxTests)} box tests and ${fmtInt(c.triangleTests)} of ${fmtInt(r.triangleTests)} triangle tests so far; brute force would test all ${fmtInt(tree.stats.triangles)} triangles.`,
    );
    parts.push(
      s.best ? `Closest hit so far: triangle ${s.best.prim} at t = ${formatT(s.best.t)} along the ray.` : 'No hit yet.',
    );
    return parts.join(' ');
  }

  describeStep(k: number): string {
    return this.recorded && k >= 0 ? describeTraversalEvent(this.recorded.event(k) as TraversalEvent) : 'start';
  }

  snapshot(): Record<string, unknown> {
    const r = this.preview ?? this.ctx.store.get().ray;
    return { ray: r ? toWire(r) : null, recorded: this.recorded !== null && this.preview === null };
  }

  /**
   * What the default ray aims at: the centre of the triangle nearest the scene's centre, so it hits the mesh even
   * when the centre itself is empty space (a torus, scattered objects).
   */
  private aimTarget(positions: Float32Array, indices: Uint32Array): Vec3 {
    const c = this.ctx.view.center;
    let best: Vec3 = c;
    let bestD = Infinity;
    const n = indices.length / 3;
    for (let t = 0; t < n; t++) {
      let x = 0;
      let y = 0;
      let z = 0;
      for (let v = 0; v < 3; v++) {
        const i = 3 * indices[3 * t + v];
        x += positions[i];
        y += positions[i + 1];
        z += positions[i + 2];
      }
      x /= 3;
      y /= 3;
      z /= 3;
      const d = (x - c[0]) ** 2 + (y - c[1]) ** 2 + (z - c[2]) ** 2;
      if (d < bestD) {
        bestD = d;
        best = [x, y, z];
      }
    }
    return best;
  }

  /** A ray from the front left of the scene towards `target`: it crosses the view, so its path reads well. */
  private makeDefaultRay(target: Vec3): StateRay {
    const view = this.ctx.view;
    const c = view.center;
    const r = view.radius;
    const look = view.viewDirection(); // from the camera into the scene
    const up: Vec3 = [0, 1, 0];
    // right = look x up
    let rx = look[1] * up[2] - look[2] * up[1];
    let ry = look[2] * up[0] - look[0] * up[2];
    let rz = look[0] * up[1] - look[1] * up[0];
    const rl = Math.hypot(rx, ry, rz) || 1;
    rx /= rl;
    ry /= rl;
    rz /= rl;
    const round = (v: number) => Number(v.toPrecision(4));
    const o: Vec3 = [
      round(c[0] - rx * 1.1 * r - look[0] * 0.4 * r),
      round(c[1] - ry * 1.1 * r - look[1] * 0.4 * r + 0.3 * r),
      round(c[2] - rz * 1.1 * r - look[2] * 0.4 * r),
    ];
    let dx = target[0] - o[0];
    let dy = target[1] - o[1];
    let dz = target[2] - o[2];
    const dl = Math.hypot(dx, dy, dz) || 1;
    dx = round(dx / dl);
    dy = round(dy / dl);
    dz = round(dz / dl);
    return { origin: o, direction: [dx, dy, dz] };
  }

  /** Marks a pruned node and its whole subtree (depth-first: the subtree is the id range node .. node + size - 1). */
  private markPruned(f: DrawFrame, node: number, mark: number): void {
    const topo = f.tree.topo;
    const end = node + 2 * topo.leafCount[node] - 1;
    f.marks.fill(MARK_SKIPPED, node + 1, Math.min(end, f.marks.length));
    f.marks[node] = mark;
  }

  draw(f: DrawFrame): number {
    const stateRay = this.preview ?? this.ctx.store.get().ray;
    const layer = this.ctx.view.ray;
    const topo = f.tree.topo;
    if (!stateRay) {
      layer.setRayVisible(false);
      this.ctx.view.setBoxesDimmed(false);
      this.trace.clear();
      f.narration =
        'Press “Cast a ray”, or click the mesh, to send a ray into the tree and watch which boxes it tests.';
      return -1;
    }
    const ray = toWire(stateRay);
    layer.setRayVisible(true);
    this.ctx.view.setBoxesDimmed(true);
    const tFar = this.farT(ray);
    const tl = this.timeline();
    const s: RayStepState | null = tl ? tl.state() : null;
    const bestT = s?.best ? s.best.t : null;
    layer.setRay(stateRay.origin, stateRay.direction, bestT ?? tFar, tFar);
    if (!s || !tl) {
      layer.setMarks([], []);
      layer.setHit(null);
      layer.setTriangles([]);
      this.trace.clear();
      f.narration = this.preview ? 'Drop the origin to record the moved ray.' : 'Recording the traversal…';
      return -1;
    }
    const event = tl.cursor >= 0 ? (tl.event(tl.cursor) as TraversalEvent) : null;
    const { overlay, labels } = f;
    // Tree marks: visited, on the stack, pruned (with their subtrees).
    for (const n of s.visited) f.marks[n] = MARK_VISITED;
    for (const n of s.stack) f.marks[n] = MARK_STACK;
    for (const p of s.pruned)
      this.markPruned(f, p.node, p.reason === 'missed' ? MARK_PRUNED_MISSED : MARK_PRUNED_BEYOND);

    // 3D: faded pruned boxes, visited boxes, the current node, and the child boxes under test.
    for (const p of s.pruned) {
      const o = f.boxOverlay(p.node, p.reason === 'missed' ? PRUNED_COLOR : BEYOND_COLOR, 0.3, true);
      if (o) overlay.push(o);
    }
    for (const n of s.visited) {
      if (n === s.currentNode) continue;
      const o = f.boxOverlay(n, VISITED_COLOR, 0.35, false);
      if (o) overlay.push(o);
    }
    // The tests of the current node's children (or of the root, before anything is entered) flash.
    const testParent = s.currentNode >= 0 ? s.currentNode : s.done ? -2 : -1;
    for (let i = s.boxes.length - 1; i >= 0; i--) {
      const b = s.boxes[i];
      if (topo.parent[b.node] !== testParent || (testParent === -1 && b.node !== 0)) break;
      const o = f.boxOverlay(b.node, b.hit ? HIT_COLOR : MISS_COLOR, 1, !b.hit);
      if (o) overlay.push(o);
      // A missed box that is pruned at this very step gets the prune label instead.
      if (event && event.kind === 'pruned' && event.node === b.node) continue;
      labels.push({ position: f.labelPoint(b.node), text: b.hit ? '✓ hit' : '✗ miss', kind: b.hit ? 'hit' : 'miss' });
    }
    // The newest prune (this step, or since the current node was entered) gets its label.
    if (event && event.kind === 'pruned') {
      const o = f.boxOverlay(event.node, event.reason === 'missed' ? MISS_COLOR : BEYOND_COLOR, 0.9, true);
      if (o) overlay.push(o);
      labels.push({
        position: f.labelPoint(event.node),
        text: prunedLabel(event.trianglesSkipped, event.reason),
        kind: event.reason === 'missed' ? 'pruned' : 'beyond',
      });
    }
    if (s.currentNode >= 0) {
      const o = f.boxOverlay(s.currentNode, CURRENT_COLOR, 1, false);
      if (o) overlay.push(o);
      if (topo.left[s.currentNode] < 0 && event?.kind === 'leaf-entered') {
        labels.push({
          position: f.labelPoint(s.currentNode),
          text: `leaf: ${event.count} triangles to test`,
          kind: 'info',
        });
      }
    }
    if (event && event.kind === 'popped') {
      const o = f.boxOverlay(event.node, HIT_COLOR, 1, false);
      if (o) overlay.push(o);
      labels.push({ position: f.labelPoint(event.node), text: 'popped from the stack', kind: 'hit' });
    }
    // The triangle just tested, at its centre: bunny triangles are too small to see lit up on their own.
    if (event && event.kind === 'triangle-tested') {
      labels.push({
        position: layer.triangleCentre(event.prim),
        text: event.hit ? `✓ triangle ${event.prim} hit` : `✗ triangle ${event.prim} missed`,
        kind: event.hit ? 'hit' : 'miss',
      });
    }

    // Entry and exit marks of every box the ray entered, the triangles tested, the closest hit.
    const enter: number[] = [];
    const exit: number[] = [];
    for (const b of s.boxes) {
      if (!b.hit) continue;
      enter.push(Math.max(0, b.tEnter));
      if (Number.isFinite(b.tExit)) exit.push(b.tExit);
    }
    layer.setMarks(enter, exit);
    const bestPrim = s.best ? s.best.prim : -1;
    layer.setTriangles(s.tested.map((t) => ({ prim: t.prim, hit: t.hit, best: t.hit && t.prim === bestPrim })));
    layer.setHit(bestT);
    if (s.best) {
      const p = layer.pointAt(s.best.t);
      labels.push({
        position: [p.x, p.y, p.z],
        text: `${s.done ? 'closest hit' : 'best so far'}: triangle ${s.best.prim}`,
        kind: 'hitpoint',
      });
    }
    const triangles = f.tree.stats.triangles;
    this.trace.show(s, tl.result.recorded, triangles, (n) => topo.depth[n]);
    let text = event
      ? describeTraversalEvent(event)
      : `A ray from (${ray.ox.toFixed(2)}, ${ray.oy.toFixed(2)}, ${ray.oz.toFixed(2)}): ${tl.length} steps recorded. Press Play, or → to step through it.`;
    if (event && event.kind === 'done' && triangles > 0) {
      const skipped = s.counters.trianglesSkipped;
      text += ` ${skipped.toLocaleString('en-US')} of the ${triangles.toLocaleString('en-US')} triangles (${(
        (100 * skipped) /
        triangles
      ).toFixed(1)}%) were skipped without a test.`;
    }
    const variant = variantOf(this.ctx.store.get());
    if (variant) text += ` (Recorded with ${variant}, on purpose: ${s.counters.boxTests} box tests so far.)`;
    f.narration = text;
    return s.currentNode;
  }

  /** Where the drawn ray ends: where it leaves a sphere a bit larger than the scene (or 3 radii out). */
  private farT(ray: WireRay): number {
    const view = this.ctx.view;
    const c = view.center;
    const R = view.radius * 1.25;
    const ox = ray.ox - c[0];
    const oy = ray.oy - c[1];
    const oz = ray.oz - c[2];
    const a = ray.dx * ray.dx + ray.dy * ray.dy + ray.dz * ray.dz;
    const b = ox * ray.dx + oy * ray.dy + oz * ray.dz;
    const cc = ox * ox + oy * oy + oz * oz - R * R;
    const disc = b * b - a * cc;
    if (disc <= 0) return (Math.hypot(ox, oy, oz) + R) / Math.sqrt(a);
    const t = (-b + Math.sqrt(disc)) / a;
    return t > 0 ? t : 3 * view.radius;
  }
}

registerMode({ id: 'ray', label: 'A ray', needs: 'rays', order: 10, create: (ctx) => new RayMode(ctx) });
