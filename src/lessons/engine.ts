/**
 * The lesson engine as pure functions over a lesson, a step index, the live facts and the app state: resolving a
 * step into the full state it shows (what a deep link reproduces), deep links, validation of authored lessons,
 * answers to questions and task completion. No DOM: the UI in ./ui calls these.
 */
import { CONTROL_IDS } from './controls';
import { FACT_NAMES, type FactName, type Facts, type MeasureKind } from './facts';
import { FACT_SOURCE } from './fact-sources';
import { renderSentence, templateRefs } from './narrate';
import { MAX_HIGHLIGHT_LABEL, type Highlight as AppHighlight } from '../app/state';
import type { Lesson, LessonStep, ResolvedState, Sentence, StepState } from './types';
import type { FactsRequest } from './measure';
import { findScene } from '../scenes/registry';

export const STEP_DEFAULTS: Omit<ResolvedState, 'scene'> = {
  mode: 'ray',
  strategy: 'sah-binned',
  bins: 16,
  leafSize: 4,
  ray: null,
  step: 'end',
  depth: [0, 5],
  camera: null,
  selected: -1,
  motion: null,
  farFirst: false,
  noClosestHitPruning: false,
  unpaddedBoxes: false,
  triangle: 'watertight',
  coincidentFallback: true,
};

/** Scenes in the plane y = 0, which the 2D 'boxes' panel draws from above. */
export const FLAT_SCENES: readonly string[] = ['flat-2d', 'overlap-bars'];

/**
 * What the lessons worker measures for a state shown with a step: the tree and the ray exactly as the page builds and
 * records them (a median build without the coincident fallback, the ray's triangle test, unpadded boxes), so the
 * narrated numbers are those of the run on screen; plus the step's measurements.
 */
export function factsRequestOf(s: ResolvedState, measure: MeasureKind[]): FactsRequest {
  return {
    strategy: s.strategy,
    bins: s.bins,
    leafSize: s.leafSize,
    ray: s.ray,
    measure,
    motion: s.motion,
    coincidentFallback: s.coincidentFallback || s.strategy !== 'median',
    triangle: s.triangle,
    unpaddedBoxes: s.unpaddedBoxes,
  };
}

/** Clamps a step index into the lesson (NaN or junk -> 0). */
export function clampStep(lesson: Lesson, n: number): number {
  if (!Number.isFinite(n)) return 0;
  return Math.max(0, Math.min(lesson.steps.length - 1, Math.trunc(n)));
}

/** The full state of step n: defaults, then the lesson's base, then the step's own state. */
export function resolveStep(lesson: Lesson, n: number): ResolvedState {
  const step = lesson.steps[clampStep(lesson, n)];
  const scene = findScene(step.state?.scene ?? lesson.base.scene);
  const sceneBuild = scene?.build;
  const fromScene: Partial<ResolvedState> = sceneBuild
    ? {
        strategy: sceneBuild.strategy,
        bins: sceneBuild.bins ?? STEP_DEFAULTS.bins,
        leafSize: sceneBuild.maxLeafSize ?? STEP_DEFAULTS.leafSize,
      }
    : {};
  return { ...STEP_DEFAULTS, ...fromScene, ...lesson.base, ...step.state } as ResolvedState;
}

/** The state a task's "show me" or an edit produces: the step's state with a patch on top. */
export function applyPatch(s: ResolvedState, patch: StepState): ResolvedState {
  return { ...s, ...patch } as ResolvedState;
}

/** The deep link of a step (relative: works in the full page and in the embed page alike). */
export function stepHref(lessonId: string, n: number): string {
  return `?lesson=${encodeURIComponent(lessonId)}&step=${n}`;
}

/** Parses ?lesson=&step= (step defaults to null: "resume where you left off"). */
export function parseLessonQuery(search: string): { lesson: string | null; step: number | null } {
  const p = new URLSearchParams(search);
  const lesson = p.get('lesson');
  const raw = p.get('step');
  const step = raw !== null && /^\d+$/.test(raw) ? Number(raw) : null;
  return { lesson: lesson && lesson.length > 0 ? lesson : null, step };
}

/** The measurements a step needs: those it asks for, plus those its facts imply. */
export function measuresOf(step: LessonStep): MeasureKind[] {
  const need = new Set<MeasureKind>(step.measure ?? []);
  for (const text of sentencesOf(step)) {
    for (const name of templateRefs(text).facts) {
      const src = FACT_SOURCE[name as FactName];
      if (src && src !== 'tree' && src !== 'ray') need.add(src);
    }
  }
  for (const b of step.bars ?? []) {
    const src = FACT_SOURCE[b];
    if (src && src !== 'tree' && src !== 'ray') need.add(src);
  }
  if (step.toggles?.length) need.add('variants');
  if (step.panel === 'sah') need.add('sah');
  if (step.panel === 'morton') need.add('morton');
  if (step.panel === 'structures') need.add('structures');
  return [...need];
}

/** Every template text of a step (narration, question, task), for validation and measurement. */
export function sentencesOf(step: LessonStep): string[] {
  const texts = (list: readonly Sentence[] | undefined) =>
    (list ?? []).map((s) => (typeof s === 'string' ? s : s.text));
  return [
    ...texts(step.narration),
    ...(step.question
      ? [
          step.question.prompt,
          step.question.why,
          ...texts(step.question.reveal),
          ...step.question.choices.map((c) => c.label),
        ]
      : []),
    ...(step.task ? [step.task.prompt, step.task.hint, ...texts(step.task.praise)] : []),
    ...(step.highlight ?? []).map((h) => h.label),
  ];
}

function vecOk(v: unknown): boolean {
  return Array.isArray(v) && v.length === 3 && v.every((x) => typeof x === 'number' && Number.isFinite(x));
}

/** Problems with one resolved state for its scene (empty when valid). */
export function stateProblems(s: ResolvedState): string[] {
  const p: string[] = [];
  const scene = findScene(s.scene);
  if (!scene) return [`unknown scene "${s.scene}"`];
  const effects = new Set(scene.effects);
  if (s.mode === 'ray' && !effects.has('rays')) p.push(`scene ${s.scene} has no rays, so mode "ray" is not offered`);
  if (s.mode === 'build' && !effects.has('build')) p.push(`scene ${s.scene} has no build mode`);
  if (s.mode === 'motion' && !effects.has('motion')) p.push(`scene ${s.scene} does not move (no motion mode)`);
  const queryEffect = { collide: 'collision', cull: 'culling', nearest: 'nearest', instances: 'instancing' } as const;
  if (s.mode in queryEffect && !effects.has(queryEffect[s.mode as keyof typeof queryEffect]))
    p.push(`scene ${s.scene} has no ${s.mode} mode`);
  if (s.mode === 'motion' && !s.motion) p.push('mode "motion" needs motion: { policy, frame }');
  if (s.motion) {
    if (!['threshold', 'refit', 'rebuild'].includes(s.motion.policy))
      p.push(`unknown motion policy ${s.motion.policy}`);
    if (!Number.isInteger(s.motion.frame) || s.motion.frame < 0 || s.motion.frame > 16_384)
      p.push(`motion frame ${s.motion.frame} outside 0..16384`);
    const t = s.motion.threshold;
    if (t !== undefined && !(t >= 1.01 && t <= 3)) p.push(`motion threshold ${t} outside 1.01..3`);
  }
  if (s.frame !== undefined) {
    if (!Number.isInteger(s.frame) || s.frame < 0 || s.frame > 16_384) p.push(`frame ${s.frame} outside 0..16384`);
    if (!['collide', 'cull', 'nearest', 'instances'].includes(s.mode))
      p.push(`frame needs a query or instance mode (collide, cull, nearest, instances), not "${s.mode}"`);
  }
  if (!['median', 'sah-sweep', 'sah-binned', 'lbvh'].includes(s.strategy)) p.push(`unknown strategy ${s.strategy}`);
  if (!Number.isInteger(s.bins) || s.bins < 2 || s.bins > 256) p.push(`bins ${s.bins} outside 2..256`);
  if (!Number.isInteger(s.leafSize) || s.leafSize < 1 || s.leafSize > 64)
    p.push(`leafSize ${s.leafSize} outside 1..64`);
  if (s.ray) {
    if (!vecOk(s.ray.origin) || !vecOk(s.ray.direction)) p.push('ray origin and direction must be 3 finite numbers');
    else if (s.ray.direction.every((d) => d === 0)) p.push('ray direction is zero');
  }
  if (s.step !== 'end' && (!Number.isInteger(s.step) || s.step < -1))
    p.push(`step ${String(s.step)} must be >= -1 or "end"`);
  const [d0, d1] = s.depth;
  if (!Number.isInteger(d0) || !Number.isInteger(d1) || d0 < 0 || d1 < d0)
    p.push(`depth [${d0}, ${d1}] is not a range`);
  if (s.camera && (!vecOk(s.camera.position) || !vecOk(s.camera.target))) p.push('camera needs position and target');
  if (!Number.isInteger(s.selected) || s.selected < -1) p.push(`selected ${s.selected} must be a node id or -1`);
  if (typeof s.farFirst !== 'boolean' || typeof s.noClosestHitPruning !== 'boolean')
    p.push('farFirst and noClosestHitPruning must be true or false');
  if ((s.farFirst || s.noClosestHitPruning) && s.mode !== 'ray') p.push('a traversal variant needs mode "ray"');
  if (typeof s.unpaddedBoxes !== 'boolean' || typeof s.coincidentFallback !== 'boolean')
    p.push('unpaddedBoxes and coincidentFallback must be true or false');
  if (s.triangle !== 'watertight' && s.triangle !== 'moller') p.push(`unknown triangle test ${String(s.triangle)}`);
  if (!s.coincidentFallback && s.strategy !== 'median')
    p.push('coincidentFallback: false is a variant of the median builder only');
  return p;
}

/** Every problem of an authored lesson, each naming the step (empty when valid). */
export function validateLesson(lesson: Lesson): string[] {
  const out: string[] = [];
  if (!/^[a-z0-9-]+$/.test(lesson.id)) out.push(`lesson id "${lesson.id}" must be lowercase words and dashes`);
  if (lesson.steps.length === 0) out.push(`${lesson.id}: no steps`);
  lesson.steps.forEach((step, i) => {
    const where = `${lesson.id} step ${i} (${step.title})`;
    const s = resolveStep(lesson, i);
    for (const p of stateProblems(s)) out.push(`${where}: ${p}`);
    if (step.narration.length === 0) out.push(`${where}: no narration`);
    for (const text of sentencesOf(step)) {
      const refs = templateRefs(text);
      for (const u of refs.unknown) out.push(`${where}: unknown fact or format {${u}} in "${text}"`);
      for (const name of refs.facts) {
        if (FACT_SOURCE[name as FactName] === 'ray' && !s.ray)
          out.push(`${where}: {${name}} needs a ray, the step has none`);
      }
    }
    for (const c of step.controls ?? []) if (!CONTROL_IDS.includes(c)) out.push(`${where}: unknown control "${c}"`);
    for (const b of step.bars ?? []) if (!FACT_NAMES.includes(b)) out.push(`${where}: unknown bar fact "${b}"`);
    if (step.panel === 'bars' && !(step.bars && step.bars.length > 0)) out.push(`${where}: panel "bars" without bars`);
    if ((step.panel === 'slab' || step.toggles?.length) && !s.ray) out.push(`${where}: panel needs a ray`);
    if (
      (step.panel === 'boxes' || step.panel === 'morton' || step.panel === 'structures') &&
      !FLAT_SCENES.includes(s.scene)
    )
      out.push(`${where}: the ${step.panel} panel draws the flat scenes only (${FLAT_SCENES.join(', ')})`);
    for (const h of step.highlight ?? []) {
      if (typeof h.node === 'number' && !(Number.isInteger(h.node) && h.node >= 0))
        out.push(`${where}: highlight node ${h.node} must be a node id >= 0`);
      if (h.label.trim() === '' || h.label.length > MAX_HIGHLIGHT_LABEL || /[;\n]/.test(h.label))
        out.push(`${where}: highlight label "${h.label}" must be 1..${MAX_HIGHLIGHT_LABEL} characters without ";"`);
      if (h.afterAnswer && !step.question) out.push(`${where}: highlight afterAnswer without a question`);
    }
    if (step.question && step.question.choices.length < 2) out.push(`${where}: a question needs two or more choices`);
    if (step.task && !(step.task.hintAfter > 0)) out.push(`${where}: task hintAfter must be > 0 seconds`);
    if (lesson.tour && !(step.seconds && step.seconds > 0)) out.push(`${where}: a tour step needs seconds`);
  });
  if (lesson.tour) {
    const total = lesson.steps.reduce((t, s) => t + (s.seconds ?? 0), 0);
    if (total > 60) out.push(`${lesson.id}: the tour lasts ${total} s, over 60 s`);
  }
  return out;
}

/** Which choices are right for these facts. */
export function correctChoices(step: LessonStep, f: Facts): number[] {
  const q = step.question;
  if (!q) return [];
  const out: number[] = [];
  q.choices.forEach((c, i) => {
    try {
      if (c.correct(f)) out.push(i);
    } catch {
      /* a choice that cannot be judged on these facts is not right */
    }
  });
  return out;
}

/**
 * The highlights of a step for these facts, as the app state holds them: nodes worked out, labels rendered (a
 * highlight whose node or label cannot be computed is left out; `afterAnswer` ones only once `answered`).
 */
export function resolveHighlights(step: LessonStep, f: Facts, answered: boolean): AppHighlight[] {
  const out: AppHighlight[] = [];
  for (const h of step.highlight ?? []) {
    if (h.afterAnswer && !answered) continue;
    let node: number | undefined;
    try {
      node = typeof h.node === 'number' ? h.node : h.node(f);
    } catch {
      node = undefined;
    }
    if (node === undefined || !Number.isInteger(node) || node < 0) continue;
    if (f.nodes !== undefined && node >= f.nodes) continue;
    const label = renderSentence(h.label, f);
    if (label === null) continue;
    out.push({ node, label: label.slice(0, MAX_HIGHLIGHT_LABEL).replace(/[;\n]/g, ',') });
  }
  return out;
}

/** Whether a step's task is done for this state (false when there is no task or facts are missing). */
export function taskDone(step: LessonStep, f: Facts, s: ResolvedState): boolean {
  if (!step.task) return false;
  try {
    return step.task.done(f, s) === true;
  } catch {
    return false;
  }
}

export { FACT_NAMES };
