/**
 * The page side shared by the three query effects (collision, culling, nearest point): the interface a query's
 * effect view offers the query mode (src/ui/modes/query-mode.ts) on top of EffectView, its draggable handle, the
 * readouts list, and the timeline made from a recorded frame's events. The mode owns the app state (frame, probe);
 * the view draws what the worker sent and what the timeline says at the player's step.
 */
import * as THREE from 'three';
import { ProximityTimeline } from '../../app/proximity-timeline';
import type { StepReducer } from '../../app/timeline';
import type { DrawFrame } from '../../ui/modes/registry';
import { fromWire, type WireBatch } from '../../worker/event-codec';
import type { AppState } from '../../app/state';
import { describeProximityEvent } from '../../ui/narrate-proximity';
import type { EffectContext, EffectParams, EffectView } from '../types';

export type Vec3 = [number, number, number];

export interface QueryEffectView extends EffectView {
  /** The object the learner drags (the probe, B's centre, the second camera's eye); at the point the frame used. */
  readonly handle: THREE.Object3D;
  /** What the handle is, for the point inputs' legend ("Probe", "Centre of mesh B", "Second camera's eye"). */
  readonly pointName: string;
  /** The point of the last frame drawn, or null before the first. */
  point(): Vec3 | null;
  /** The query recorded with the last frame (null while the frames are live: a frame without events drops it). */
  timeline(): ProximityTimeline<unknown> | null;
  /** Draws the state at the timeline's cursor (or the live frame when there is none); returns the current node. */
  draw(f: DrawFrame): number;
  describeStep(k: number): string;
}

/**
 * The params of a query simulation, from the state: the scene's build settings (so its tree is the page's, node for
 * node) and the placed point (probe: true with px, py, pz) or the path's (probe: false).
 */
export function queryParams(s: Readonly<AppState>): EffectParams {
  const p = s.probe;
  const placed: EffectParams = p ? { probe: true, px: p[0], py: p[1], pz: p[2] } : { probe: false };
  return { strategy: s.strategy, bins: s.bins, leafSize: s.leafSize, ...placed };
}

/** The timeline of a recorded frame (null when the frame carries no events). */
export function timelineOf<S>(events: WireBatch[] | undefined, reducer: StepReducer<S>): ProximityTimeline<S> | null {
  if (!events || events.length === 0) return null;
  const tl = new ProximityTimeline(reducer, 128);
  for (const w of events) tl.append(fromWire(w));
  tl.finish();
  return tl;
}

/** A small bright sphere: a draggable handle, scaled to the scene. */
export function handleObject(radius: number, color: number, name: string): THREE.Mesh {
  const m = new THREE.Mesh(
    new THREE.SphereGeometry(1, 20, 14),
    new THREE.MeshBasicMaterial({ color, depthTest: false, transparent: true, opacity: 0.95 }),
  );
  m.scale.setScalar(radius * 0.035);
  m.renderOrder = 8;
  m.name = name;
  return m;
}

/** Replaces a definition list's rows (label, value). */
export function showReadouts(list: HTMLElement, rows: readonly (readonly [string, string])[]): void {
  const out: HTMLElement[] = [];
  for (const [k, v] of rows) {
    const dt = document.createElement('dt');
    dt.textContent = k;
    const dd = document.createElement('dd');
    dd.textContent = v;
    out.push(dt, dd);
  }
  list.replaceChildren(...out);
}

/** Disposes the geometries and materials of objects an effect made. */
export function disposeObjects(...objects: THREE.Object3D[]): void {
  for (const o of objects) {
    o.traverse((c) => {
      const m = c as THREE.Mesh;
      m.geometry?.dispose();
      const mat = m.material as THREE.Material | THREE.Material[] | undefined;
      if (Array.isArray(mat)) mat.forEach((x) => x.dispose());
      else mat?.dispose();
    });
  }
}

export const fmt = new Intl.NumberFormat('en-US');

/** A distance or coordinate for the readouts. */
export function num(x: number): string {
  if (!Number.isFinite(x)) return '∞';
  const a = Math.abs(x);
  return a !== 0 && (a < 1e-3 || a >= 1e4) ? x.toExponential(3) : x.toFixed(4);
}

/** Marks a node and everything under it (depth-first ids: the subtree is node .. node + 2 * leaves - 2). */
export function markSubtree(f: DrawFrame, node: number, mark: number, inner: number): void {
  const end = node + 2 * f.tree.topo.leafCount[node] - 1;
  f.marks.fill(inner, node + 1, Math.min(end, f.marks.length));
  f.marks[node] = mark;
}

/** "12 of 40" while a query is stepped (its count so far of the frame's total), else the total. */
export function soFar(stepping: { done: boolean } | null, now: number | undefined, total: number): string {
  return stepping && !stepping.done ? `${fmt.format(now ?? 0)} of ${fmt.format(total)}` : fmt.format(total);
}

/**
 * What the three query views share: the panel section with its readouts, the last frame's data and the timeline
 * recorded with it, the objects added to the scene (removed and disposed with the view). A view says how to read
 * its frame (pointOf, reducerOf, place) and how to draw and count it.
 */
export abstract class QueryViewBase<F extends { events: WireBatch[] }, S> implements QueryEffectView {
  readonly section = document.createElement('div');
  abstract readonly handle: THREE.Object3D;
  abstract readonly pointName: string;
  protected readonly readouts = document.createElement('dl');
  protected live: F | null = null;
  protected frameNo = 0;
  protected tl: ProximityTimeline<S> | null = null;
  private objects: THREE.Object3D[] = [];

  constructor(
    protected readonly ctx: EffectContext,
    testid: string,
    title: string,
  ) {
    this.section.className = 'query-effect';
    this.section.dataset.testid = testid;
    this.readouts.className = 'query-readouts';
    this.readouts.dataset.testid = 'query-readouts';
    const h = document.createElement('h3');
    h.textContent = title;
    this.section.append(h, this.readouts);
  }

  /** Adds the view's objects to the scene, hidden until the first frame places them. */
  protected addObjects(...objects: THREE.Object3D[]): void {
    for (const o of objects) o.visible = false;
    this.objects = objects;
    this.ctx.view.addObject(...objects);
  }

  /** The point of a frame (where the handle goes). */
  protected abstract pointOf(d: F): Vec3;
  /** The reducer of the frame's recorded query. */
  protected abstract reducerOf(d: F): StepReducer<S>;
  /** Moves the view's objects to the frame. */
  protected abstract place(d: F): void;
  abstract draw(f: DrawFrame): number;
  abstract snapshot(): Record<string, unknown>;

  params(state: Readonly<AppState>): EffectParams {
    return queryParams(state);
  }

  point(): Vec3 | null {
    return this.live ? this.pointOf(this.live) : null;
  }

  timeline(): ProximityTimeline<S> | null {
    return this.tl;
  }

  frame(data: Record<string, unknown>, frame: number): void {
    const d = data as unknown as F;
    this.live = d;
    this.frameNo = frame;
    this.tl = timelineOf(d.events, this.reducerOf(d));
    this.handle.position.set(...this.pointOf(d));
    this.handle.visible = true;
    this.place(d);
  }

  /** The recorded state at the player's cursor, or null (live frame, or the cursor before the first step). */
  protected state(): S | null {
    return this.tl && this.tl.cursor >= 0 ? this.tl.state() : null;
  }

  describeStep(k: number): string {
    return this.tl && k >= 0 ? describeProximityEvent(this.tl.proximityEvent(k)) : 'start';
  }

  narration(): string {
    return '';
  }

  dispose(): void {
    this.ctx.view.removeObject(...this.objects);
    disposeObjects(...this.objects);
    this.section.remove();
  }
}
