/**
 * The mode registry: each mode of the page (a ray's traversal, the build, the cost heatmap, and later the
 * comparison, a lesson, an effect's mode) is one small controller registered here. The page shell (src/ui/app.ts)
 * knows no mode by name: it makes the mode switch from this list, shows the active controller's panel section,
 * hands its timeline to the player and asks it to draw.
 *
 * EXTENSION POINT — adding a mode is registering a controller; nothing central is edited:
 *
 *   // src/ui/modes/my-mode.ts
 *   import { registerMode, type ModeController, type ModeContext } from './registry';
 *   registerMode({ id: 'compare', label: 'Compare strategies', order: 40, create: (ctx) => new CompareMode(ctx) });
 *
 *   and import the file once for its side effect (src/ui/modes/builtin.ts lists the page's modes, one line each;
 *   an effect's mode can be imported by the effect's own loader, so it loads only for scenes that declare it).
 *
 * registerMode() also makes the id valid in URLs and in the embed API's setMode/setState (registerModeId in
 * src/app/state.ts). A controller reads the one app state (ctx.store) and changes it only through ctx.store.set;
 * it keeps only what is derived from the state (a recorded timeline, a computed image), never a second copy of it.
 */
import type { AppState, StateStore } from '../../app/state';
import { registerModeId } from '../../app/state';
import type { Session } from '../../app/session';
import type { WorkTracker } from '../../app/work';
import type { SceneEffect } from '../../scenes/registry';
import type { OverlayBox } from '../../view/overlay-boxes';
import type { Vec3 } from '../../view/ray-layer';
import type { SceneView, ViewLabel } from '../../view/scene-view';
import type { TreeTopology } from '../../view/tree-topology';
import type { BoxSet, TreeStats } from '../../worker/protocol';
import type { Panel } from '../panel';
import type { Player, PlayerTimeline } from '../player';

/** The tree on screen, as the shell knows it (replaced on each scene load or committed build). */
export interface ShownTree {
  boxes: BoxSet;
  topo: TreeTopology;
  stats: TreeStats;
  positions: Float32Array;
  indices: Uint32Array;
  /** Where the default ray aims, worked out in the worker (src/worker/mesh-attributes.ts), when it was. */
  aim?: Vec3;
  effects: ReadonlySet<SceneEffect>;
}

/** What a controller is given: the state, the view, the worker session and the shared page parts. */
export interface ModeContext {
  readonly store: StateStore;
  readonly view: SceneView;
  readonly panel: Panel;
  readonly session: Session;
  readonly player: Player;
  /** Tracks the controller's async work so embed commands answer when its effect is on screen. */
  readonly work: WorkTracker;
  /** The tree on screen, or null before the first scene. */
  tree(): ShownTree | null;
  /** A committed build replaced the tree (same mesh): the view, tree view and stats follow. */
  replaceTree(boxes: BoxSet, stats: TreeStats): void;
  /** Whether this controller's mode is the active one. */
  active(): boolean;
  /** Redraw from the state (after something derived changed: a recording finished, an image arrived). */
  redraw(): void;
  /** The controller's timeline changed (recorded, replaced or dropped): the player takes it, at the state's step. */
  timelineChanged(opts?: { autoplay?: boolean }): void;
}

/** What a controller adds to a frame: overlays, labels, tree marks, the narration line. */
export interface DrawFrame {
  overlay: OverlayBox[];
  labels: ViewLabel[];
  /** Per node id (MARK_* of tree-view.ts). */
  marks: Uint8Array;
  tree: ShownTree;
  narration: string;
  /** An overlay of a node's box (null for an unknown node). */
  boxOverlay(node: number, color: number, opacity: number, dashed: boolean): OverlayBox | null;
  /** Top centre of a node's box, where its label goes. */
  labelPoint(node: number): Vec3;
}

export interface ModeController {
  /** The controls shown in the panel while the mode is active (null: none). */
  readonly section: HTMLElement | null;
  /** Whether a scene with these effects offers the mode (default: always). */
  allowed?(effects: ReadonlySet<SceneEffect>): boolean;
  /**
   * Why the scene on screen does not offer the mode (said under the mode switch while the mode is hidden), with a
   * link to where it is offered; null: nothing to say.
   */
  unavailable?(effects: ReadonlySet<SceneEffect>): { text: string; href: string | null } | null;
  /** The timeline the player plays in this mode (null: none yet). */
  timeline?(): PlayerTimeline | null;
  /**
   * Makes sure the timeline exists (records it if the state asks for one that is not recorded yet), for the
   * embed API's play and seek. Resolves when it is ready or cannot be made.
   */
  ensureTimeline?(): Promise<void>;
  /** Boxes to draw only (a mask by node id), or null for all. */
  boxMask?(): Uint8Array | null;
  /** The mode became active / inactive. */
  enter?(): void;
  leave?(): void;
  /** A new tree is on screen: drop what was derived from the old one, and derive again from the state. */
  sceneReady?(tree: ShownTree): void;
  /** The state changed (called whether or not the mode is active). */
  stateChanged?(state: Readonly<AppState>, prev: Readonly<AppState>): void;
  /** Draws the active mode into the frame; returns the current node (-1: none). Only called while active. */
  draw(frame: DrawFrame): number;
  /** Removes what the mode put in the view (called when it becomes inactive). */
  clear?(): void;
  /** The mode's state in words beyond the narration (what is tested, the stack, the counts), for "Describe". */
  describe?(): string;
  /** A few words for step k (the scrubber's aria-valuetext). */
  describeStep?(k: number): string;
  /** Fields the end-to-end tests read through window.__bvhlab.app(). */
  snapshot?(): Record<string, unknown>;
}

export interface ModeRegistration {
  id: string;
  /** The mode switch's label ("A ray"). */
  label: string;
  /** Position in the mode switch (smaller first). */
  order: number;
  /** The scene effect without which a scene does not offer the mode (null or absent: every scene). */
  needs?: SceneEffect | null;
  create(ctx: ModeContext): ModeController;
}

const registrations = new Map<string, ModeRegistration>();

export function registerMode(reg: ModeRegistration): void {
  if (registrations.has(reg.id)) throw new Error(`mode "${reg.id}" is registered twice`);
  registrations.set(reg.id, reg);
  registerModeId(reg.id, reg.needs ?? null);
}

/** The registered modes in switch order. */
export function registeredModes(): ModeRegistration[] {
  return [...registrations.values()].sort((a, b) => a.order - b.order);
}
