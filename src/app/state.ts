/**
 * THE app state: one plain, serializable object that says everything a view of BVH Lab shows (scene, engine,
 * build settings, mode, ray, timeline step, box filters, camera, selection, lesson). Every view and panel is drawn
 * from it, every input only changes it (through StateStore.set), the URL mirrors it (stateToSearch /
 * stateFromSearch) and the embed API reads and writes it (src/embed). Pure: no DOM, so Node tests it.
 *
 * One table (FIELDS) says, per field, how a value is checked (from a URL parameter or from a JSON value sent by a
 * host page) and how it is written back; adding a field is adding a row there and a default in defaultState().
 * Checks never throw on user input: each bad field gives a problem naming it ("ray: expected 6 numbers, got 5")
 * and keeps its default, and the rest of the input still applies.
 */
import type { Strategy, TriangleTest } from '../core/types';
import type { EngineChoice } from '../worker/protocol';
import {
  DEFAULT_SCENE_ID,
  findScene,
  SCENES,
  USER_FILE_BUILD,
  USER_FILE_EFFECTS,
  type SceneEffect,
} from '../scenes/registry';
import { parseSceneQuery, sceneSearch } from '../scenes/url';

export type Vec3 = [number, number, number];

/** The modes built into the page; others (compare, lesson, an effect's mode) register their id (registerModeId). */
export type BuiltinMode = 'ray' | 'build' | 'heatmap';
export type Mode = BuiltinMode | 'compare' | (string & {});

export type HeatMetric = 'boxTests' | 'triangleTests';

export interface AppState {
  /** Gallery scene id (canonical, see findScene), or 'file:<name>' for a file the user opened. */
  scene: string;
  engine: EngineChoice;
  /** How the tree on screen is built. Defaults come from the scene (its `build`). */
  strategy: Strategy;
  bins: number;
  leafSize: number;
  /** The ray-triangle test of recorded rays. */
  triangle: TriangleTest;
  mode: Mode;
  /** The ray cast in ray mode (null: none cast yet). Direction need not be unit length. */
  ray: { origin: Vec3; direction: Vec3 } | null;
  /** The current mode's timeline cursor; -1 = before the first step. */
  step: number;
  /** Box depths shown, inclusive [from, to]; the view clamps `to` to the tree's depth. */
  depth: [number, number];
  leavesOnly: boolean;
  /** Ray mode: only the boxes the ray touched. */
  touchedOnly: boolean;
  heatMetric: HeatMetric;
  /** null: the scene's own framing. */
  camera: { position: Vec3; target: Vec3 } | null;
  /** Selected node id; -1 = none. */
  selected: number;
  /**
   * Highlighted nodes, each with a short label ("root box", "near child"): drawn in the 3D view and the tree view
   * on top of whatever the mode draws. Lessons point at boxes with it; an embedding page may too.
   */
  highlight: Highlight[];
  /** Ray mode: record the traversal visiting the far child first (the article's pitfall 3, on purpose). */
  farFirst: boolean;
  /** Ray mode: record the traversal without pruning by the closest hit (the article's pitfall 2, on purpose). */
  noClosestHitPruning: boolean;
  /**
   * Ray mode: record the traversal with the slab test exactly as the article prints it, boxes not padded (the
   * article's pitfall 1, on purpose): a ray aimed at an edge a leaf box shares with its triangle can miss.
   */
  unpaddedBoxes: boolean;
  /**
   * The median builder's fallback for a node whose centroids all coincide (split by index). false builds without it
   * (the article's pitfall 4, on purpose): such a node stays one leaf, whatever the leaf size. Median only (the
   * other builders price splits and have no centroid median); the TS core builds it.
   */
  coincidentFallback: boolean;
  /** The open lesson (src/lessons) and its step, or null. */
  lesson: string | null;
  lessonStep: number;
  /**
   * Moving scenes (src/effects, docs/motion.md): the refit / rebuild policy and its threshold (the quality ratio,
   * SAH cost / cost at the last rebuild, above which the tree is rebuilt), whether the scene plays, and the frame
   * shown (frame k = k / 30 s of scene time; while playing it is the frame play started from, written back on pause).
   */
  motionPolicy: MotionPolicy;
  motionThreshold: number;
  motionPlaying: boolean;
  motionFrame: number;
  /**
   * Query scenes (collision, culling, nearest point; docs/proximity.md): the point the learner placed (the
   * nearest-point probe, the centre of the moving mesh B, the second camera's eye), which replaces the point of the
   * scene's path at motionFrame; null: the path's. A query scene starts paused on its recorded query.
   */
  probe: Vec3 | null;
}

/** 'threshold': refit, rebuild once the quality ratio passes motionThreshold; 'refit': never rebuild; 'rebuild': every frame. */
export type MotionPolicy = 'threshold' | 'refit' | 'rebuild';
export const MOTION_POLICIES: readonly MotionPolicy[] = ['threshold', 'refit', 'rebuild'];
/** The threshold slider's range and default. */
export const MOTION_THRESHOLD_RANGE: readonly [number, number] = [1.01, 3];
export const DEFAULT_MOTION_THRESHOLD = 1.3;
/** Highest frame a link or lesson may ask for (about 9 minutes of scene time). */
export const MAX_MOTION_FRAME = 16_384;

export type StatePatch = Partial<AppState>;

/** A highlighted node: its id in the tree on screen and a label of at most MAX_HIGHLIGHT_LABEL characters. */
export interface Highlight {
  node: number;
  label: string;
}

export const STRATEGIES: readonly Strategy[] = ['sah-binned', 'sah-sweep', 'median', 'lbvh'];
export const ENGINES: readonly EngineChoice[] = ['auto', 'ts', 'wasm'];
export const TRIANGLE_TESTS: readonly TriangleTest[] = ['watertight', 'moller'];
export const HEAT_METRICS: readonly HeatMetric[] = ['boxTests', 'triangleTests'];
/** Box depths shown by default: the first six levels. */
export const DEFAULT_DEPTH: [number, number] = [0, 5];
export const MAX_DEPTH = 64;
export const MAX_BINS = 256;
export const MAX_LEAF_SIZE = 64;
export const MAX_HIGHLIGHTS = 16;
export const MAX_HIGHLIGHT_LABEL = 60;
/** A step that means "the last step of whatever timeline is shown" (lessons use it): clamped without a notice. */
export const LAST_STEP = 2 ** 31 - 1;

/** Mode ids and the scene effect each needs (null: any scene). */
const modeIds = new Map<string, SceneEffect | null>([
  ['ray', 'rays'],
  ['build', 'build'],
  ['heatmap', 'rays'],
]);

/**
 * Makes a mode id valid in URLs and setState (the controller registry calls this when a mode registers); `needs`
 * is the scene effect without which a scene does not offer the mode.
 */
export function registerModeId(id: string, needs: SceneEffect | null = null): void {
  modeIds.set(id, needs);
}

/** Whether a scene offers a mode (a file offers what the user's files offer). */
export function sceneOffersMode(scene: string, mode: string): boolean {
  if (!modeIds.has(mode)) return false;
  const needs = modeIds.get(mode);
  if (!needs) return true;
  const effects = scene.startsWith('file:') ? USER_FILE_EFFECTS : (findScene(scene)?.effects ?? USER_FILE_EFFECTS);
  return effects.includes(needs);
}

/** The mode a scene opens in: a ray where the scene offers rays, else the first mode it offers. */
export function sceneDefaultMode(scene: string): Mode {
  return [...modeIds.keys()].find((m) => sceneOffersMode(scene, m)) ?? 'ray';
}

export function knownModes(): string[] {
  return [...modeIds.keys()];
}

/** URL parameters that are not state but page options (src/embed/options.ts); the codec leaves them alone. */
const pageParams = new Set<string>(['embed', 'controls', 'autoplay', 'origin', 'triangles']);

export function registerPageParam(name: string): void {
  pageParams.add(name);
}

export function isPageParam(name: string): boolean {
  return pageParams.has(name);
}

/**
 * Whether the state asks for the median build without the coincident-centroid fallback (the flag means nothing to
 * the other builders, so it does not change their tree).
 */
export function withoutCoincidentFallback(s: Pick<AppState, 'strategy' | 'coincidentFallback'>): boolean {
  return s.strategy === 'median' && !s.coincidentFallback;
}

/** The build settings a scene is built with when the state does not say otherwise. */
export function sceneBuildDefaults(scene: string): Pick<AppState, 'strategy' | 'bins' | 'leafSize'> {
  const build = scene.startsWith('file:') ? USER_FILE_BUILD : (findScene(scene)?.build ?? USER_FILE_BUILD);
  return { strategy: build.strategy, bins: build.bins ?? 16, leafSize: build.maxLeafSize ?? 4 };
}

/** The state of a freshly opened scene (the default scene when none is named). */
export function defaultState(scene: string = DEFAULT_SCENE_ID): AppState {
  return {
    scene,
    engine: 'auto',
    ...sceneBuildDefaults(scene),
    triangle: 'watertight',
    mode: sceneDefaultMode(scene),
    ray: null,
    step: -1,
    depth: [DEFAULT_DEPTH[0], DEFAULT_DEPTH[1]],
    leavesOnly: false,
    touchedOnly: false,
    heatMetric: 'boxTests',
    camera: null,
    selected: -1,
    highlight: [],
    farFirst: false,
    noClosestHitPruning: false,
    unpaddedBoxes: false,
    coincidentFallback: true,
    lesson: null,
    lessonStep: 0,
    motionPolicy: 'threshold',
    motionThreshold: DEFAULT_MOTION_THRESHOLD,
    motionPlaying: !isQueryScene(scene),
    motionFrame: 0,
    probe: null,
  };
}

/** A scene of the proximity queries: it opens still, on its recorded query. */
function isQueryScene(scene: string): boolean {
  const effects = findScene(scene)?.effects ?? [];
  return effects.some((e) => e === 'collision' || e === 'culling' || e === 'nearest');
}

// ---- checking values ----

/** A checked value, or the reason it was refused (the message part after "field: "). */
type Checked<T> = { ok: true; value: T } | { ok: false; why: string };
const ok = <T>(value: T): Checked<T> => ({ ok: true, value });
const bad = (why: string): Checked<never> => ({ ok: false, why });

function describe(v: unknown): string {
  if (typeof v === 'string') return JSON.stringify(v.length > 40 ? `${v.slice(0, 40)}…` : v);
  if (v === null) return 'null';
  if (Array.isArray(v)) return `an array of ${v.length}`;
  if (typeof v === 'number') return String(v);
  return `a ${typeof v}`;
}

function oneOf<T extends string>(allowed: readonly T[]) {
  return (v: unknown): Checked<T> =>
    typeof v === 'string' && (allowed as readonly string[]).includes(v)
      ? ok(v as T)
      : bad(`expected one of ${allowed.join(', ')}, got ${describe(v)}`);
}

/** -0 is stored as 0 so a value written to a URL and read back is the same. */
const noNegZero = (x: number) => (x === 0 ? 0 : x);

function integer(min: number, max: number) {
  return (v: unknown): Checked<number> => {
    if (typeof v !== 'number' || !Number.isInteger(v)) return bad(`expected an integer, got ${describe(v)}`);
    if (v < min || v > max) return bad(`${v} is out of range ${min}..${max}`);
    return ok(noNegZero(v));
  };
}

function boolean(v: unknown): Checked<boolean> {
  return typeof v === 'boolean' ? ok(v) : bad(`expected true or false, got ${describe(v)}`);
}

function numbers(count: number, v: unknown): Checked<number[]> {
  if (!Array.isArray(v)) return bad(`expected ${count} numbers, got ${describe(v)}`);
  if (v.length !== count) return bad(`expected ${count} numbers, got ${v.length}`);
  for (let i = 0; i < count; i++) {
    const x = v[i];
    if (typeof x !== 'number' || !Number.isFinite(x)) return bad(`number ${i + 1} is not a finite number`);
  }
  return ok((v as number[]).map(noNegZero));
}

function vec3(v: unknown, name: string): Checked<Vec3> {
  const c = numbers(3, v);
  return c.ok ? ok(c.value as Vec3) : bad(`${name}: ${c.why}`);
}

function checkScene(v: unknown): Checked<string> {
  if (typeof v !== 'string' || v.trim() === '') return bad(`expected a scene id, got ${describe(v)}`);
  if (v.startsWith('file:') && v.length > 5) return ok(v);
  const scene = findScene(v.trim().toLowerCase());
  if (!scene) return bad(`unknown scene ${describe(v)}; known scenes: ${SCENES.map((s) => s.id).join(', ')}`);
  return ok(scene.id);
}

function checkMode(v: unknown): Checked<Mode> {
  return typeof v === 'string' && modeIds.has(v)
    ? ok(v)
    : bad(`expected one of ${knownModes().join(', ')}, got ${describe(v)}`);
}

/** A pair of points given as { a, b } or as six numbers (the URL's form: "ax,ay,az,bx,by,bz"). */
function pairOf(v: unknown, a: string, b: string): Checked<[Vec3, Vec3]> {
  if (Array.isArray(v)) {
    const c = numbers(6, v);
    return c.ok ? ok([c.value.slice(0, 3) as Vec3, c.value.slice(3) as Vec3]) : c;
  }
  if (typeof v !== 'object' || v === null) return bad(`expected { ${a}, ${b} }, 6 numbers or null, got ${describe(v)}`);
  const r = v as Record<string, unknown>;
  const p = vec3(r[a], a);
  if (!p.ok) return p;
  const q = vec3(r[b], b);
  return q.ok ? ok([p.value, q.value]) : q;
}

function checkRay(v: unknown): Checked<AppState['ray']> {
  if (v === null) return ok(null);
  const c = pairOf(v, 'origin', 'direction');
  if (!c.ok) return c;
  const [origin, direction] = c.value;
  if (direction[0] === 0 && direction[1] === 0 && direction[2] === 0) return bad('the direction must not be zero');
  return ok({ origin, direction });
}

function checkCamera(v: unknown): Checked<AppState['camera']> {
  if (v === null) return ok(null);
  const c = pairOf(v, 'position', 'target');
  if (!c.ok) return c;
  const [position, target] = c.value;
  if (position.every((x, i) => x === target[i])) return bad('the position must differ from the target');
  return ok({ position, target });
}

function checkDepth(v: unknown): Checked<[number, number]> {
  const c = numbers(2, v);
  if (!c.ok) return c;
  const [a, b] = c.value;
  if (!Number.isInteger(a) || !Number.isInteger(b)) return bad('expected 2 integers');
  if (a < 0 || b > MAX_DEPTH || a > b) return bad(`expected 0 <= from <= to <= ${MAX_DEPTH}, got ${a}, ${b}`);
  return ok([a, b]);
}

function checkThreshold(v: unknown): Checked<number> {
  const [lo, hi] = MOTION_THRESHOLD_RANGE;
  if (typeof v !== 'number' || !Number.isFinite(v)) return bad(`expected a number, got ${describe(v)}`);
  if (v < lo || v > hi) return bad(`${v} is out of range ${lo}..${hi}`);
  return ok(v);
}

/** Highlights as a list of { node, label } (or bare node ids, labelled "node <id>"). */
function checkHighlight(v: unknown): Checked<Highlight[]> {
  if (!Array.isArray(v)) return bad(`expected a list of { node, label }, got ${describe(v)}`);
  if (v.length > MAX_HIGHLIGHTS) return bad(`at most ${MAX_HIGHLIGHTS} highlights, got ${v.length}`);
  const out: Highlight[] = [];
  for (let i = 0; i < v.length; i++) {
    const item: unknown = v[i];
    const h = typeof item === 'number' ? { node: item, label: `node ${item}` } : item;
    if (typeof h !== 'object' || h === null) return bad(`item ${i + 1}: expected { node, label }, got ${describe(h)}`);
    const { node, label } = h as Record<string, unknown>;
    if (typeof node !== 'number' || !Number.isInteger(node) || node < 0)
      return bad(`item ${i + 1}: node must be an integer >= 0, got ${describe(node)}`);
    if (typeof label !== 'string' || label.length > MAX_HIGHLIGHT_LABEL || /[;\n]/.test(label))
      return bad(`item ${i + 1}: label must be a text of at most ${MAX_HIGHLIGHT_LABEL} characters without ";"`);
    out.push({ node, label });
  }
  return ok(out);
}

/** URL form of highlights: "0:root box;5:near child" (a bare "5" is node 5 with its default label). */
function readHighlight(text: string): unknown {
  if (text === '') return [];
  return text.split(';').map((part) => {
    const colon = part.indexOf(':');
    const id = readInt(colon < 0 ? part : part.slice(0, colon));
    return colon < 0 ? id : { node: id, label: part.slice(colon + 1) };
  });
}

function checkLesson(v: unknown): Checked<string | null> {
  if (v === null) return ok(null);
  return typeof v === 'string' && /^[a-z0-9][a-z0-9-]{0,63}$/.test(v)
    ? ok(v)
    : bad(`expected a lesson id (lower-case letters, digits and dashes) or null, got ${describe(v)}`);
}

// ---- the field table ----

/** How one state field is checked, read from its URL parameter and written back to it. */
interface FieldCodec<K extends keyof AppState> {
  key: K;
  /** The URL parameter's name. */
  param: string;
  check(v: unknown): Checked<AppState[K]>;
  /** URL text -> the JSON-like value check() takes (numbers as numbers; anything unreadable passes through). */
  read(text: string): unknown;
  write(v: AppState[K]): string;
}

/** "12" -> 12; an empty or non-numeric text stays as it was, so check() reports it as written. */
const readInt = (text: string) => (text.trim() === '' || Number.isNaN(Number(text)) ? text : Number(text));
/** "1,2,3" -> [1, 2, 3] (items as readInt reads them). */
function readNumbers(text: string): unknown[] {
  return text.split(',').map(readInt);
}
const readBool = (text: string) =>
  text === '1' || text === 'true' ? true : text === '0' || text === 'false' ? false : text;
const writeBool = (b: boolean) => (b ? '1' : '0');
const same = (text: string) => text;

const field = <K extends keyof AppState>(f: FieldCodec<K>) => f;

const FIELDS = [
  field({ key: 'scene', param: 'scene', check: checkScene, read: same, write: same }),
  field({ key: 'engine', param: 'engine', check: oneOf(ENGINES), read: same, write: same }),
  field({ key: 'strategy', param: 'strategy', check: oneOf(STRATEGIES), read: same, write: same }),
  field({ key: 'bins', param: 'bins', check: integer(2, MAX_BINS), read: readInt, write: String }),
  field({ key: 'leafSize', param: 'leaf', check: integer(1, MAX_LEAF_SIZE), read: readInt, write: String }),
  field({ key: 'triangle', param: 'triangle', check: oneOf(TRIANGLE_TESTS), read: same, write: same }),
  field({ key: 'mode', param: 'mode', check: checkMode, read: same, write: same }),
  field({
    key: 'ray',
    param: 'ray',
    check: checkRay,
    read: (text) => (text === 'none' ? null : readNumbers(text)),
    write: (r) => (r ? [...r.origin, ...r.direction].map(String).join(',') : 'none'),
  }),
  field({ key: 'step', param: 'step', check: integer(-1, 2 ** 31 - 1), read: readInt, write: String }),
  field({ key: 'depth', param: 'depth', check: checkDepth, read: readNumbers, write: (d) => d.join(',') }),
  field({ key: 'leavesOnly', param: 'leaves', check: boolean, read: readBool, write: writeBool }),
  field({ key: 'touchedOnly', param: 'touched', check: boolean, read: readBool, write: writeBool }),
  field({ key: 'heatMetric', param: 'metric', check: oneOf(HEAT_METRICS), read: same, write: same }),
  field({
    key: 'camera',
    param: 'cam',
    check: checkCamera,
    read: (text) => (text === 'scene' ? null : readNumbers(text)),
    write: (c) => (c ? [...c.position, ...c.target].map(String).join(',') : 'scene'),
  }),
  field({ key: 'selected', param: 'node', check: integer(-1, 2 ** 31 - 1), read: readInt, write: String }),
  field({
    key: 'highlight',
    param: 'hl',
    check: checkHighlight,
    read: readHighlight,
    write: (list) => list.map((h) => `${h.node}:${h.label}`).join(';'),
  }),
  field({ key: 'farFirst', param: 'farfirst', check: boolean, read: readBool, write: writeBool }),
  field({ key: 'noClosestHitPruning', param: 'noprune', check: boolean, read: readBool, write: writeBool }),
  field({ key: 'unpaddedBoxes', param: 'unpadded', check: boolean, read: readBool, write: writeBool }),
  field({ key: 'coincidentFallback', param: 'fallback', check: boolean, read: readBool, write: writeBool }),
  field({
    key: 'lesson',
    param: 'lesson',
    check: checkLesson,
    read: (t) => (t === '' ? null : t),
    write: (l) => l ?? '',
  }),
  field({ key: 'lessonStep', param: 'lstep', check: integer(0, 9999), read: readInt, write: String }),
  field({ key: 'motionPolicy', param: 'policy', check: oneOf(MOTION_POLICIES), read: same, write: same }),
  field({ key: 'motionThreshold', param: 'threshold', check: checkThreshold, read: readInt, write: String }),
  field({ key: 'motionPlaying', param: 'play', check: boolean, read: readBool, write: writeBool }),
  field({ key: 'motionFrame', param: 'frame', check: integer(0, MAX_MOTION_FRAME), read: readInt, write: String }),
  field({
    key: 'probe',
    param: 'probe',
    check: (v) => (v === null ? ok(null) : vec3(v, 'probe')),
    read: (text) => (text === 'path' ? null : readNumbers(text)),
    write: (p) => (p ? p.map(String).join(',') : 'path'),
  }),
] as const;

type AnyCodec = FieldCodec<keyof AppState>;
const CODECS = FIELDS as unknown as readonly AnyCodec[];
const BY_KEY = new Map<string, AnyCodec>(CODECS.map((f) => [f.key, f]));

/** The URL parameter that holds a state field (docs and messages use it). */
export function paramOf(key: keyof AppState): string {
  return BY_KEY.get(key)!.param;
}

// ---- patches ----

/**
 * Checks a partial state given as plain JSON values (what a host sends with setState, or code builds). Unknown
 * fields and bad values are reported by field name and left out; the rest is returned. Never throws.
 */
export function checkPatch(input: unknown): { patch: StatePatch; problems: string[] } {
  const problems: string[] = [];
  const patch: Record<string, unknown> = {};
  if (typeof input !== 'object' || input === null || Array.isArray(input)) {
    return { patch, problems: [`state: expected an object of state fields, got ${describe(input)}`] };
  }
  for (const [key, value] of Object.entries(input)) {
    const codec = BY_KEY.get(key);
    if (!codec) {
      problems.push(`${key}: unknown state field (known: ${CODECS.map((f) => f.key).join(', ')})`);
      continue;
    }
    const c = codec.check(value);
    if (c.ok) patch[key] = c.value;
    else problems.push(`${key}: ${c.why}`);
  }
  return { patch: patch as StatePatch, problems };
}

function equalValue(a: unknown, b: unknown): boolean {
  if (a === b) return true;
  if (typeof a !== 'object' || typeof b !== 'object' || a === null || b === null) return false;
  if (Array.isArray(a) !== Array.isArray(b)) return false;
  const ka = Object.keys(a);
  const kb = Object.keys(b);
  if (ka.length !== kb.length) return false;
  return ka.every((k) => equalValue((a as Record<string, unknown>)[k], (b as Record<string, unknown>)[k]));
}

export function statesEqual(a: AppState, b: AppState): boolean {
  return equalValue(a, b);
}

/**
 * The state after a patch, with the rules that keep it coherent: a new scene starts from that scene's defaults
 * (build settings, no ray, step -1, its own camera, no selection, default depths) except for fields the patch
 * names; a new tree (strategy, bins, leaf size, engine), a new ray or a new mode starts its timeline at -1 unless
 * the patch gives the step. Values are not checked here (see checkPatch).
 */
export function applyPatch(state: AppState, patch: StatePatch): AppState {
  const has = (k: keyof AppState) => patch[k] !== undefined;
  let next: AppState = { ...state };
  if (has('scene') && patch.scene !== state.scene) {
    const d = defaultState(patch.scene);
    next = { ...next, ...sceneBuildDefaults(patch.scene!) };
    next.ray = null;
    next.camera = null;
    next.selected = -1;
    next.highlight = [];
    next.depth = d.depth;
    // A moving scene starts at its first frame, playing, with the default policy.
    next.motionPolicy = d.motionPolicy;
    next.motionThreshold = d.motionThreshold;
    next.motionPlaying = d.motionPlaying;
    next.motionFrame = d.motionFrame;
    next.probe = null;
    next.coincidentFallback = d.coincidentFallback;
    // A mode the new scene does not offer gives way to the scene's own.
    if (!has('mode') && !sceneOffersMode(patch.scene!, state.mode)) next.mode = d.mode;
  }
  for (const [k, v] of Object.entries(patch)) if (v !== undefined) (next as unknown as Record<string, unknown>)[k] = v;
  const changed = (k: keyof AppState) => !equalValue(next[k], state[k]);
  const newTree = ['scene', 'strategy', 'bins', 'leafSize', 'engine', 'coincidentFallback'].some((k) =>
    changed(k as keyof AppState),
  );
  if (
    !has('step') &&
    (newTree ||
      ['mode', 'ray', 'triangle', 'motionFrame', 'probe', 'farFirst', 'noClosestHitPruning', 'unpaddedBoxes'].some(
        (k) => changed(k as keyof AppState),
      ))
  )
    next.step = -1;
  if (!has('selected') && newTree) next.selected = -1;
  // Node ids name nodes of one tree: a new tree drops the highlights unless the patch gives new ones.
  if (!has('highlight') && newTree) next.highlight = [];
  return next;
}

// ---- the store ----

export type StateListener = (state: Readonly<AppState>, prev: Readonly<AppState>) => void;

/**
 * The one state object. Views render from get() and subscribe(); input calls set(). A set() that changes nothing
 * notifies nobody; a set() made by a listener while listeners run is applied at once and notified in a second
 * round after the first, so every listener sees every state in order and none sees a half-applied one.
 */
export class StateStore {
  private state: AppState;
  private readonly listeners = new Set<StateListener>();
  private notifying = false;
  private lastNotified: AppState;

  constructor(initial: AppState = defaultState()) {
    const { problems } = checkPatch(initial);
    if (problems.length) throw new Error(`StateStore: invalid initial state: ${problems.join('; ')}`);
    this.state = initial;
    this.lastNotified = initial;
  }

  get(): Readonly<AppState> {
    return this.state;
  }

  /** Applies a typed patch. A value that fails its check is a programming error and throws, naming the field. */
  set(patch: StatePatch): void {
    const { problems } = checkPatch(patch);
    if (problems.length) throw new Error(`StateStore.set: ${problems.join('; ')}`);
    const next = applyPatch(this.state, patch);
    if (statesEqual(next, this.state)) return;
    this.state = next;
    if (this.notifying) return;
    this.notifying = true;
    try {
      while (this.lastNotified !== this.state) {
        const prev = this.lastNotified;
        const now = this.state;
        this.lastNotified = now;
        for (const fn of [...this.listeners]) fn(now, prev);
      }
    } finally {
      this.notifying = false;
      this.lastNotified = this.state;
    }
  }

  /** Calls fn after each change (not now); returns the unsubscribe function. */
  subscribe(fn: StateListener): () => void {
    this.listeners.add(fn);
    return () => this.listeners.delete(fn);
  }
}

// ---- the URL ----

/**
 * The query string of a state: only fields that differ from the scene's defaults, in the table's order, so the
 * default view of a scene is just `?scene=<id>`. Page parameters in `keep` (embed options) are carried over.
 */
export function stateToSearch(s: AppState, keep: string | URLSearchParams = ''): string {
  const kept = new URLSearchParams(keep);
  if (s.lesson !== null) return lessonSearch(s.lesson, s.lessonStep, kept);
  const params = new URLSearchParams();
  const base = defaultState(s.scene);
  // The scene first, in the form the scene links use (scale scenes off the presets: ?scene=shape&triangles=n).
  const scene = s.scene.startsWith('file:')
    ? new URLSearchParams({ scene: s.scene })
    : new URLSearchParams(sceneSearch(s.scene));
  for (const [k, v] of scene) params.set(k, v);
  for (const f of CODECS) {
    if (f.key === 'scene') continue;
    if (equalValue(s[f.key], base[f.key])) continue;
    params.set(f.param, f.write(s[f.key] as never));
  }
  for (const [k, v] of kept) if (isPageParam(k) && k !== 'triangles' && !params.has(k)) params.set(k, v);
  const q = params.toString().replace(/%2C/g, ',');
  return q ? `?${q}` : '';
}

/**
 * The state a query string asks for. Never throws: each unknown or invalid parameter gives a problem naming it
 * ("ray: expected 6 numbers, got 5") and keeps that field's default; everything else still applies.
 */
export function stateFromSearch(search: string): { state: AppState; problems: string[] } {
  const problems: string[] = [];
  let params: URLSearchParams;
  try {
    params = new URLSearchParams(search);
  } catch {
    return { state: defaultState(), problems: ['the query string could not be read'] };
  }
  // A lesson link (a valid lesson id): its step says the rest. A bad id is reported below like any bad field.
  const lessonText = params.get('lesson');
  if (lessonText !== null && lessonText !== '' && checkLesson(lessonText).ok) return lessonFromSearch(params);
  // The scene decides the other fields' defaults, so it is read first (with the scene links' own rules).
  const sceneText = params.get('scene');
  let scene = DEFAULT_SCENE_ID;
  if (sceneText !== null && sceneText.startsWith('file:')) {
    problems.push(
      `scene: "${sceneText.slice(5)}" was a file opened on another page and cannot be reopened from a link; showing the default scene`,
    );
  } else {
    const q = parseSceneQuery(params);
    scene = q.sceneId;
    if (q.notice) problems.push(`scene: ${q.notice}`);
  }
  const patch: Record<string, unknown> = {};
  const seen = new Set<string>();
  for (const [name, text] of params) {
    if (name === 'scene' || isPageParam(name)) continue;
    if (seen.has(name)) {
      problems.push(`${name}: given more than once; the first value is used`);
      continue;
    }
    seen.add(name);
    const codec = CODECS.find((f) => f.param === name);
    if (!codec) {
      problems.push(`${name}: unknown parameter, ignored`);
      continue;
    }
    const c = codec.check(codec.read(text));
    if (c.ok) patch[codec.key] = c.value;
    else problems.push(`${name}: ${c.why}; using the default`);
  }
  const state = { ...defaultState(scene), ...(patch as StatePatch) };
  return { state, problems };
}

/** The search of a page location without its embed options (for "Open in BVH Lab" and copied links). */
export function shareableSearch(s: AppState): string {
  return stateToSearch(s);
}

// ---- lesson deep links ----

/**
 * A lesson step's link is `?lesson=<id>&step=<n>` (the lesson issue's format): the step's own data says the rest of
 * the state (src/lessons resolves it), so nothing else is written. In such a link `step` is the lesson step, not the
 * timeline cursor; page parameters in `kept` are carried over.
 */
function lessonSearch(lesson: string, step: number, kept: URLSearchParams): string {
  const params = new URLSearchParams({ lesson, step: String(step) });
  for (const [k, v] of kept) if (isPageParam(k) && k !== 'triangles' && !params.has(k)) params.set(k, v);
  return `?${params.toString()}`;
}

/** Reads a lesson link: the lesson id and its step (0 when absent or bad: lesson mode then resumes saved progress). */
function lessonFromSearch(params: URLSearchParams): { state: AppState; problems: string[] } {
  const problems: string[] = [];
  const state = defaultState();
  state.lesson = params.get('lesson');
  const stepText = params.get('step');
  if (stepText !== null) {
    const c = integer(0, 9999)(readInt(stepText));
    if (c.ok) state.lessonStep = c.value;
    else problems.push(`step: ${c.why}; starting at the first step`);
  }
  for (const [name] of params) {
    if (name !== 'lesson' && name !== 'step' && !isPageParam(name))
      problems.push(`${name}: a lesson link sets the whole state from its step, so ${name} is ignored`);
  }
  return { state, problems };
}
