/**
 * The lesson format: a lesson is data (an ordered list of steps), and each step is a state of the app plus words.
 * Authors write lessons as typed data files in ./content (see docs/lessons.md); the engine (engine.ts) resolves a
 * step into the app state, the narration (narrate.ts) turns templates into sentences from the live facts
 * (facts.ts) of the run on screen, and the lesson UI (ui/) shows it. Pure types: no DOM.
 */
import type { Strategy, TriangleTest } from '../core/types';
import type { AppState } from '../app/state';
import type { ControlId } from './controls';
import type { FactName, Facts, MeasureKind } from './facts';

export type { Vec3 } from '../app/state';
import type { Vec3 } from '../app/state';

/** A ray as the app state holds it. */
export type LessonRay = NonNullable<AppState['ray']>;

/**
 * A moving scene's frame (docs/motion.md): the refit/rebuild policy, the frame shown (paused: a lesson step is a
 * still picture of frame `frame`), and the threshold of the threshold policy.
 */
export interface MotionStepState {
  policy: 'threshold' | 'refit' | 'rebuild';
  frame: number;
  threshold?: number;
}

/** The app modes a step can open: the built-in ones and those of the effects a scene declares (docs/proximity.md). */
export type LessonMode = 'ray' | 'build' | 'motion' | 'collide' | 'cull' | 'nearest' | 'instances';

/** The part of the app state (src/app/state.ts) a lesson step sets. Omitted fields take the lesson's base. */

export interface StepState {
  scene?: string;
  /** 'motion' for a moving scene (effects: ['motion']), with `motion` saying which frame under which policy. */
  mode?: LessonMode;
  strategy?: Strategy;
  bins?: number;
  leafSize?: number;
  ray?: LessonRay | null;
  /** Timeline cursor of the mode: -1 = before the first event, 'end' = the last event. */
  step?: number | 'end';
  /** Box depths drawn, [min, max]. */
  depth?: [number, number];
  camera?: { position: Vec3; target: Vec3 } | null;
  /** Highlighted node in the 3D view and the tree view (-1 = none). */
  selected?: number;
  /** Mode 'motion' only: the frame and policy (the scene is paused on that frame). */
  motion?: MotionStepState | null;
  /**
   * Query and instance scenes (modes collide, cull, nearest, instances): the frame shown, paused, on the scene's own
   * path (a point the learner placed is dropped). The step's facts are measured at the frame on screen.
   */
  frame?: number;
  /**
   * Ray mode: record the traversal with the far child first / without closest-hit pruning (the article's pitfalls
   * 3 and 2, on purpose), so the 3D view and the player show the extra boxes tested. Default false; a step's
   * `toggles` let the learner flip them.
   */
  farFirst?: boolean;
  noClosestHitPruning?: boolean;
  /**
   * Ray mode: record the traversal with the article's slab test, boxes unpadded (pitfall 1, on purpose), and with
   * this ray-triangle test ('moller': the one that leaks at shared edges). Defaults false and 'watertight'.
   */
  unpaddedBoxes?: boolean;
  triangle?: TriangleTest;
  /** Median builds: false builds the tree without the coincident-centroid fallback (pitfall 4). Default true. */
  coincidentFallback?: boolean;
}

/**
 * A box the step points at: drawn in the 3D view, the tree view and the 2D picture with its label. The node is an
 * id or a function of the live facts (the near child, the biggest pruned subtree), so it follows the ray on screen;
 * a node that cannot be worked out for the state (undefined or < 0) is not drawn.
 */
export interface Highlight {
  node: number | ((f: Facts) => number | undefined);
  /** A short label (a template; at most 60 characters once rendered). */
  label: string;
  /** Drawn only once the step's question is answered (it would give the answer away). */
  afterAnswer?: boolean;
}

/** Which 2D picture the step shows next to (or instead of) the 3D view. */
export type Panel2D =
  /** The ray against the root box from above (x and z), the slab intervals per axis, and the slab code. */
  | 'slab'
  /** The flat scene from above: triangles, the boxes at the step's depths, the tree growing beside it, the ray. */
  | 'boxes'
  /** The SAH cost of every candidate plane at the root, with the chosen minimum and the leaf cost. */
  | 'sah'
  /** Bars of measured figures (the facts named in `bars`). */
  | 'bars'
  /** The flat scene's centroids, their Morton codes, the Z curve through them in sorted order, the LBVH splits. */
  | 'morton'
  /** The flat scene split by a BVH, a kd-tree, a grid or a quadtree (`structure`), with their reference counts. */
  | 'structures';

/** Which structure the 'structures' panel opens on (the learner can switch). */
export type StructureKind = 'bvh' | 'kd' | 'grid' | 'quad';

/**
 * A narration sentence: a template with {fact} or {fact|format} placeholders (formats in narrate.ts), shown only
 * when every fact it names is known for the run on screen, and when its `when` (if any) holds.
 */
export type Sentence = string | { text: string; when: (f: Facts) => boolean };

export interface Choice {
  label: string;
  /** Whether this choice is right, decided from the live facts (never a fixed answer key). */
  correct: (f: Facts) => boolean;
  /** A node in the 2D view that stands for this choice: clicking its box answers with this choice. */
  node?: (f: Facts) => number;
}

/** Predict, then reveal: asked before the answer is shown; any choice reveals the live result. */
export interface Question {
  prompt: string;
  choices: Choice[];
  /** Shown after an answer (right or wrong), from the live facts. */
  reveal: Sentence[];
  /** One line: why the answer is what it is. */
  why: string;
  /** The step's 2D picture would give the answer away: it is drawn only once the learner has answered. */
  hidesPanel?: boolean;
}

/** A task the learner does; the engine notices when it is done. */
export interface Task {
  prompt: string;
  /** Done when this holds for the current state and its facts. */
  done: (f: Facts, s: ResolvedState) => boolean;
  hint: string;
  /** Seconds before the hint appears. */
  hintAfter: number;
  /** The state change that does the task ("show me"). */
  showMe: (f: Facts, s: ResolvedState) => StepState;
  /** Said once the task is done (templates allowed). */
  praise: Sentence[];
}

/** Traversal variants a step lets the learner toggle (lesson 6): measured with the recorded traversal's options. */
export type Toggle = 'farFirst' | 'noClosestHitPruning';

export interface LessonStep {
  title: string;
  state?: StepState;
  narration: Sentence[];
  /** Extra measurements this step's narration needs (the basic tree and ray facts are always measured). */
  measure?: MeasureKind[];
  /** The 2D picture, if any; '3d' alone otherwise. */
  panel?: Panel2D;
  /** For panel 'bars': the facts to draw, in order. */
  bars?: FactName[];
  /** For panel 'structures': the structure shown first (default 'kd'). */
  structure?: StructureKind;
  /** Boxes to point at (3D view, tree view, 2D picture). */
  highlight?: Highlight[];
  question?: Question;
  task?: Task;
  /** Controls the learner may use at this step (others are disabled while the step is shown). */
  controls?: ControlId[];
  toggles?: Toggle[];
  /** Tour only: how long the step stays on screen, seconds. */
  seconds?: number;
}

export interface Lesson {
  id: string;
  title: string;
  /** One line for the lesson list. */
  summary: string;
  /** The state every step starts from. */
  base: StepState & { scene: string };
  steps: LessonStep[];
  /** The tour: steps advance by themselves after `seconds`. */
  tour?: boolean;
}

/** A step's full state: base and step merged, with defaults (what a deep link reproduces). */
export interface ResolvedState {
  scene: string;
  mode: LessonMode;
  strategy: Strategy;
  bins: number;
  leafSize: number;
  ray: LessonRay | null;
  step: number | 'end';
  depth: [number, number];
  camera: { position: Vec3; target: Vec3 } | null;
  selected: number;
  motion: MotionStepState | null;
  frame?: number;
  farFirst: boolean;
  noClosestHitPruning: boolean;
  unpaddedBoxes: boolean;
  triangle: TriangleTest;
  coincidentFallback: boolean;
}
