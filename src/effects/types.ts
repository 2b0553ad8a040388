/**
 * THE EFFECTS FRAMEWORK: optional behaviour a scene calls for (motion, instances, and later collision, culling,
 * nearest-point queries), each in its own folder src/effects/<name>/, loaded only when a scene declares it.
 *
 * An effect is two small modules with one interface each:
 *
 *   src/effects/<name>/<name>-effect.ts   the PAGE side, an EffectModule: what it adds to the view and the panel.
 *       export const myEffect: EffectModule = { id: 'collision', simulation: 'collision', createView(ctx) {...} };
 *   src/effects/<name>/<name>-sim.ts      the WORKER side, an EffectSimulation factory: its per-frame step.
 *       export const createCollisionSimulation: EffectSimulationFactory = () => ({ start, setParams, step });
 *
 *   and one line in each list: src/effects/registry.ts (EFFECT_MODULES, page) and src/effects/worker/simulations.ts
 *   (SIMULATIONS, worker). Both lists hold dynamic imports, so an effect's code is fetched only for a scene whose
 *   `effects` (src/scenes/registry.ts) name it: the bunny page fetches none of it.
 *
 * What the framework does (src/effects/runner.ts, frame-loop.ts, worker/): when a scene with a loadable effect is on
 * screen, it imports the effect's module, spawns the effect worker (one per page, only then), sends the simulation
 * what it needs from the scene (EffectScene: the mesh as drawn and the effect's params), and runs a frame loop ONLY
 * while the scene is playing, the page is visible and the view is on screen; a still scene, or a paused one, draws
 * no frames. Each frame: the page asks for step k (one request in flight at a time), the worker's simulation
 * computes it and returns plain data whose ArrayBuffers are TRANSFERRED (never copied), and the effect's view draws
 * it (view.requestRender). Frame k is a fixed time step (k / FRAME_RATE s), so what a frame shows does not depend on
 * the machine's speed (and tests are deterministic). A step that throws (a NaN vertex, a singular transform) is
 * reported in the panel naming the vertex or instance; the last good frame stays on screen and the loop pauses.
 */
import type { AppState, StateStore } from '../app/state';
import type { SceneEffect } from '../scenes/registry';
import type { DrawFrame } from '../ui/modes/registry';
import type { SceneView } from '../view/scene-view';
import type { BoxSet, TreeStats } from '../worker/protocol';

/** Simulated frames per second of scene time: frame k shows time k / FRAME_RATE. */
export const FRAME_RATE = 30;

/** An effect's settings, set from its panel; plain values so they cross to the worker. */
export type EffectParams = Record<string, number | string | boolean>;

/** What an effect's simulation gets from the scene, once, when it starts. */
export interface EffectScene {
  sceneId: string;
  /** The mesh as the page draws it (copies: the simulation may keep and move them). */
  positions: Float32Array;
  indices: Uint32Array;
  params: EffectParams;
}

/** One frame's data: plain values and typed arrays (their buffers are listed in `transfer`). */
export type EffectFrameData = Record<string, unknown>;

/** WORKER side: one running simulation. */
export interface EffectSimulation {
  /** Prepares from the scene (builds trees, loads a core); the first step waits for it. */
  start(scene: EffectScene): Promise<void> | void;
  /** New settings from the panel, used from the next step on. */
  setParams(params: EffectParams): void;
  /**
   * Computes frame `frame` (scene time frame / FRAME_RATE). Returns its data and the buffers to transfer. Throws an
   * Error naming the vertex or instance when the motion is bad; the page keeps the previous frame.
   */
  step(frame: number): { data: EffectFrameData; transfer: ArrayBufferLike[] };
  /**
   * Query effects (collision, culling, nearest point): frame `frame` as step() computes it, plus the step events of
   * its query recorded by the instrumented core (`data.events`: WireBatch[], their buffers transferred too).
   */
  record?(frame: number): { data: EffectFrameData; transfer: ArrayBufferLike[] };
}
export type EffectSimulationFactory = () => EffectSimulation;

/** What the page gives an effect's view. */
export interface EffectContext {
  readonly view: SceneView;
  /**
   * The app's one state: an effect's settings live there (motionPolicy, motionThreshold, ...: docs/motion.md), so
   * links, lessons and the embed API set them too. Controls call store.set; stateChanged() redraws them.
   */
  readonly store: StateStore;
  /** The scene's mesh as first drawn (rest pose). */
  readonly positions: Float32Array;
  readonly indices: Uint32Array;
  /** Sends new params to the simulation (applied from the next frame). */
  setParams(params: EffectParams): void;
  /** A frame brought a new tree (a rebuild): the view, tree view and stats take it (a refit: view.updateBoxBounds). */
  replaceTree(boxes: BoxSet, stats: TreeStats): void;
  /** The effect's step timeline (EffectView.timeline) changed: the player takes it, playing it with autoplay. */
  timelineChanged(opts?: { autoplay?: boolean }): void;
}

/** PAGE side: what one effect adds to the view and the panel. */
export interface EffectView {
  /** Its controls and readouts, shown in the panel below the framework's play control. */
  readonly section: HTMLElement;
  /** The params the simulation runs with, from the state (sent at the start and whenever they change). */
  params(state: Readonly<AppState>): EffectParams;
  /** The state changed: controls show it (the runner sends params() when they differ). */
  stateChanged?(state: Readonly<AppState>): void;
  /** Draws frame `frame` from the simulation's data (view updates, readouts, charts). */
  frame(data: EffectFrameData, frame: number): void;
  /** One line for the narration under the view. */
  narration?(): string;
  /** Effects with recorded steps (a ray through the instances): the timeline the player plays (null: none now). */
  timeline?(): EffectTimeline | null;
  /** A few words for step k (the scrubber's aria-valuetext). */
  describeStep?(k: number): string;
  /** Draws the current step into the page's frame (overlays, labels); returns the current TLAS node (-1: none). */
  drawStep?(frame: DrawFrame): number;
  /** Fields the end-to-end tests read (window.__bvhlab.app().effect). */
  snapshot?(): Record<string, unknown>;
  dispose(): void;
}

/** What the player needs from an effect's timeline (the app's Timeline satisfies it too). */
export interface EffectTimeline {
  readonly length: number;
  readonly cursor: number;
  seek(k: number): unknown;
}

/** An effect's page module. */
export interface EffectModule {
  id: SceneEffect;
  /** Key of its simulation in src/effects/worker/simulations.ts. */
  simulation: string;
  /**
   * Query effects: a frame drawn while paused is recorded (EffectSimulation.record), with its query's step events
   * for the player, and recorded again when the params change; frames while playing are live (step()).
   */
  records?: boolean;
  createView(ctx: EffectContext): EffectView;
}
