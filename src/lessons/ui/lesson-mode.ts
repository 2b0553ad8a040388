/**
 * Lesson mode: the lesson column of the page. It opens the step the app state names (state.lesson and
 * state.lessonStep), writes that step's state into the one StateStore (so the 3D view, the panels and the URL show
 * it), measures the live facts of whatever state is on screen (facts-client.ts) and draws the step from them:
 * narration (role="status", never moves focus), the predict-then-reveal question, the task with its hint and
 * "show me", traversal toggles, the 2D picture, the step list and previous/next. It never reaches into the app:
 * every change goes through store.set().
 *
 * Keys (when no text field has focus): N or Page Down = next step, P or Page Up = previous step.
 */
import { LAST_STEP, type AppState, type StateStore } from '../../app/state';
import { CONTROLS, type ControlId } from '../controls';
import {
  clampStep,
  correctChoices,
  factsRequestOf,
  measuresOf,
  resolveHighlights,
  resolveStep,
  stepHref,
  taskDone,
} from '../engine';
import type { Facts } from '../facts';
import { FactsClient, type MeasuredFacts } from '../facts-client';
import { findLesson, LESSONS, TOUR } from '../index';
import { renderNarration, renderSentence } from '../narrate';
import { saveStep, loadProgress } from '../progress';
import type { Lesson, LessonStep, ResolvedState, StepState, Toggle } from '../types';
import { TourControls } from './tour';
import { View2D } from './view2d';

/** state.step for "the last event": the app clamps the cursor to its timeline. */
export const STEP_END = LAST_STEP;

/** The app-state patch a resolved lesson state writes. */
export function statePatchOf(s: ResolvedState | StepState): Partial<AppState> {
  const p: Partial<AppState> = {};
  if (s.scene !== undefined) p.scene = s.scene;
  if (s.mode !== undefined) p.mode = s.mode;
  if (s.strategy !== undefined) p.strategy = s.strategy;
  if (s.bins !== undefined) p.bins = s.bins;
  if (s.leafSize !== undefined) p.leafSize = s.leafSize;
  if (s.ray !== undefined) p.ray = s.ray;
  if (s.step !== undefined) p.step = s.step === 'end' ? STEP_END : s.step;
  if (s.depth !== undefined) p.depth = s.depth;
  if (s.camera !== undefined) p.camera = s.camera;
  if (s.selected !== undefined) p.selected = s.selected;
  if (s.motion) {
    // A lesson step is a still picture of one frame (docs/motion.md): paused there, under the step's policy.
    p.motionPolicy = s.motion.policy;
    p.motionFrame = s.motion.frame;
    p.motionPlaying = false;
    if (s.motion.threshold !== undefined) p.motionThreshold = s.motion.threshold;
  }
  if (s.frame !== undefined) {
    // A still picture of frame k on the scene's own path (no point placed by an earlier visit).
    p.motionFrame = s.frame;
    p.motionPlaying = false;
    p.probe = null;
  }
  if (s.farFirst !== undefined) p.farFirst = s.farFirst;
  if (s.noClosestHitPruning !== undefined) p.noClosestHitPruning = s.noClosestHitPruning;
  if (s.unpaddedBoxes !== undefined) p.unpaddedBoxes = s.unpaddedBoxes;
  if (s.triangle !== undefined) p.triangle = s.triangle;
  if (s.coincidentFallback !== undefined) p.coincidentFallback = s.coincidentFallback;
  return p;
}

/** Modes whose lesson facts are measured at the scene's frame (motionFrame; the placed point for queries). */
const FRAME_MODES: readonly string[] = ['collide', 'cull', 'nearest', 'instances'];

/** The lesson view of the app state (what tasks and facts are judged on). */
function resolvedOf(a: Readonly<AppState>): ResolvedState {
  return {
    scene: a.scene,
    mode: (['build', 'motion', 'collide', 'cull', 'nearest', 'instances'] as const).find((m) => m === a.mode) ?? 'ray',
    strategy: a.strategy,
    bins: a.bins,
    leafSize: a.leafSize,
    ray: a.ray,
    step: a.step,
    depth: a.depth,
    camera: a.camera,
    selected: a.selected,
    motion: a.mode === 'motion' ? { policy: a.motionPolicy, frame: a.motionFrame, threshold: a.motionThreshold } : null,
    farFirst: a.farFirst,
    noClosestHitPruning: a.noClosestHitPruning,
    unpaddedBoxes: a.unpaddedBoxes,
    triangle: a.triangle,
    coincidentFallback: a.coincidentFallback,
  };
}

function h<K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Record<string, string> = {}, text?: string) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

export interface LessonModeOptions {
  store: StateStore;
  /** The page element the lesson column is added to (#app). */
  container: HTMLElement;
  /** Where app controls live, for enabling only a step's controls (default: document). */
  controlsRoot?: ParentNode;
  /** Writes the URL of the step (full page: history; embed: nothing or the host's choice). */
  onNavigate?: (href: string, replace: boolean) => void;
  /** Tour clock speed (tests), 1 = real time. */
  tourRate?: number;
}

export class LessonMode {
  readonly root: HTMLElement;
  private readonly store: StateStore;
  private readonly facts = new FactsClient();
  private readonly view2d: View2D;
  private readonly title = h('h2', { 'data-testid': 'lesson-title' });
  private readonly lessonList = h('nav', { 'data-testid': 'lesson-list', 'aria-label': 'Lessons' });
  private readonly stepList = h('ol', {
    class: 'lesson-steps',
    'data-testid': 'lesson-steps',
    'aria-label': 'Steps of this lesson',
  });
  private readonly stepTitle = h('h3', { 'data-testid': 'lesson-step-title' });
  private readonly narration = h('p', {
    class: 'lesson-narration',
    role: 'status',
    'aria-live': 'polite',
    'data-testid': 'lesson-narration',
  });
  private readonly question = h('div', { class: 'lesson-question', 'data-testid': 'lesson-question' });
  private readonly task = h('div', { class: 'lesson-task', 'data-testid': 'lesson-task' });
  private readonly toggles = h('fieldset', { class: 'lesson-toggles', 'data-testid': 'lesson-toggles' });
  private readonly prevBtn = h(
    'button',
    { type: 'button', 'data-testid': 'lesson-prev', 'aria-keyshortcuts': 'P PageUp' },
    '← Previous',
  );
  private readonly nextBtn = h(
    'button',
    { type: 'button', 'data-testid': 'lesson-next', 'aria-keyshortcuts': 'N PageDown' },
    'Next →',
  );
  private readonly position = h('span', { class: 'lesson-position', 'data-testid': 'lesson-position' });
  private readonly tourControls: TourControls;
  private lesson: Lesson | null = null;
  private index = 0;
  private measured: MeasuredFacts | null = null;
  private measuredKey = '';
  private answer: number | null = null;
  private taskSolved = false;
  private hintTimer = 0;
  private hintShown = false;
  private disabled: HTMLElement[] = [];

  constructor(private readonly options: LessonModeOptions) {
    this.store = options.store;
    this.root = h('section', { class: 'lesson', 'data-testid': 'lesson-panel', 'aria-label': 'Lesson' });
    this.root.hidden = true;
    this.view2d = new View2D({
      onRay: (ray) => this.store.set({ ray }),
      onPickNode: (node) => this.pickNode(node),
    });
    this.tourControls = new TourControls({
      rate: options.tourRate ?? 1,
      go: (n) => this.go(n, true),
      stepCount: () => this.lesson?.steps.length ?? 0,
      stepSeconds: (n) => this.lesson?.steps[n]?.seconds ?? 0,
      caption: () => this.narration.textContent ?? '',
    });
    const head = h('div', { class: 'lesson-head' });
    const leave = h('a', { href: '?', 'data-testid': 'lesson-leave', class: 'lesson-leave' }, 'Leave the lessons');
    leave.addEventListener('click', (e) => {
      e.preventDefault();
      this.store.set({ lesson: null, lessonStep: 0 });
      this.options.onNavigate?.('?', false);
    });
    head.append(this.title, leave);
    const nav = h('div', { class: 'lesson-nav' });
    nav.append(this.prevBtn, this.position, this.nextBtn);
    this.prevBtn.addEventListener('click', () => this.go(this.index - 1));
    this.nextBtn.addEventListener('click', () => this.go(this.index + 1));
    const steps = h('details', { class: 'lesson-steps-box' });
    const summary = h('summary', {}, 'All steps');
    steps.append(summary, this.stepList);
    steps.open = true;
    this.root.append(
      head,
      this.tourControls.root,
      this.stepTitle,
      this.narration,
      this.question,
      this.task,
      this.toggles,
      this.view2d.root,
      nav,
      steps,
      this.lessonList,
    );
    options.container.append(this.root);
    this.renderLessonList();
    this.store.subscribe((s, prev) => this.stateChanged(s, prev));
    document.addEventListener('keydown', (e) => this.key(e));
    this.stateChanged(this.store.get(), null);
  }

  // ---- navigation ----

  /** Opens step n of the current lesson (through the store, so the URL and every view follow). */
  go(n: number, fromTour = false): void {
    if (!this.lesson) return;
    const k = clampStep(this.lesson, n);
    if (k === this.index && this.store.get().lessonStep === k) return;
    if (!fromTour) this.tourControls.userNavigated(k);
    this.store.set({ lessonStep: k });
  }

  private key(e: KeyboardEvent): void {
    if (!this.lesson || e.altKey || e.ctrlKey || e.metaKey) return;
    const t = e.target as HTMLElement | null;
    if (t && (t.tagName === 'INPUT' || t.tagName === 'TEXTAREA' || t.tagName === 'SELECT' || t.isContentEditable))
      return;
    if (e.key === 'n' || e.key === 'N' || e.key === 'PageDown') {
      e.preventDefault();
      this.go(this.index + 1);
    } else if (e.key === 'p' || e.key === 'P' || e.key === 'PageUp') {
      e.preventDefault();
      this.go(this.index - 1);
    } else if (this.lesson.tour && (e.key === 'k' || e.key === 'K')) {
      e.preventDefault();
      this.tourControls.toggle();
    }
  }

  private stateChanged(s: Readonly<AppState>, prev: Readonly<AppState> | null): void {
    const lesson = findLesson(s.lesson) ?? null;
    if (!lesson) {
      if (this.lesson) this.close();
      return;
    }
    const step = clampStep(lesson, s.lessonStep);
    if (
      lesson !== this.lesson ||
      step !== this.index ||
      !prev ||
      prev.lesson !== s.lesson ||
      prev.lessonStep !== s.lessonStep
    ) {
      this.open(lesson, step, prev === null || prev.lesson !== s.lesson);
      return;
    }
    this.remeasure();
  }

  private open(lesson: Lesson, n: number, newLesson: boolean): void {
    const wasOpen = this.lesson !== null;
    this.lesson = lesson;
    this.index = n;
    this.answer = null;
    this.taskSolved = false;
    this.hintShown = false;
    window.clearTimeout(this.hintTimer);
    this.root.hidden = false;
    document.body.classList.add('lesson-open');
    document.body.dataset.lesson = lesson.id;
    document.body.dataset.lessonStep = String(n);
    this.root.dataset.tour = lesson.tour ? 'true' : 'false';
    const step = lesson.steps[n];
    // The step's state, whole: a deep link and a click on "Next" show exactly the same thing. Highlights need the
    // step's facts: they follow once measured (renderBody).
    this.store.set({ ...statePatchOf(resolveStep(lesson, n)), highlight: [] });
    if (this.store.get().lessonStep !== n) this.store.set({ lessonStep: n });
    saveStep(lesson.id, n);
    this.options.onNavigate?.(stepHref(lesson.id, n), !wasOpen || !newLesson);
    if (step.task) this.hintTimer = window.setTimeout(() => this.showHint(), step.task.hintAfter * 1000);
    this.applyControls(step.controls ?? []);
    this.renderChrome();
    this.tourControls.setLesson(lesson.tour === true, n);
    this.measured = null;
    this.remeasure();
  }

  private close(): void {
    this.lesson = null;
    document.body.classList.remove('lesson-predicting');
    this.root.hidden = true;
    document.body.classList.remove('lesson-open');
    delete document.body.dataset.lesson;
    delete document.body.dataset.lessonStep;
    window.clearTimeout(this.hintTimer);
    this.tourControls.setLesson(false, 0);
    this.applyControls(null);
    // What only a lesson step puts on screen does not outlive the lesson.
    this.store.set({
      highlight: [],
      farFirst: false,
      noClosestHitPruning: false,
      unpaddedBoxes: false,
      triangle: 'watertight',
      coincidentFallback: true,
    });
  }

  /** Disables the app controls a step does not list (null: enable everything again). */
  private applyControls(allowed: ControlId[] | null): void {
    for (const e of this.disabled) e.inert = false;
    this.disabled = [];
    if (allowed === null) return;
    const root = this.options.controlsRoot ?? document;
    for (const [id, c] of Object.entries(CONTROLS)) {
      if (id === 'ray2d' || allowed.includes(id as ControlId)) continue;
      root.querySelectorAll<HTMLElement>(c.selector).forEach((e) => {
        if (this.root.contains(e)) return;
        e.inert = true;
        this.disabled.push(e);
      });
    }
  }

  // ---- facts ----

  private currentStep(): LessonStep | null {
    return this.lesson ? this.lesson.steps[this.index] : null;
  }

  private remeasure(): void {
    const step = this.currentStep();
    if (!step) return;
    const a = this.store.get();
    const req = {
      ...factsRequestOf(resolvedOf(a), measuresOf(step)),
      // A query or instance scene's numbers are those of the frame shown (and the point the learner placed).
      frame: FRAME_MODES.includes(a.mode)
        ? { frame: a.motionFrame, probe: a.mode === 'instances' ? null : a.probe }
        : null,
    };
    const key = JSON.stringify([a.scene, req]);
    if (key === this.measuredKey && this.measured) {
      this.renderBody();
      return;
    }
    this.measuredKey = key;
    this.root.dataset.facts = 'measuring';
    if (!this.measured) this.narration.textContent = 'Measuring on this mesh…';
    if (a.scene.startsWith('file:')) {
      this.measured = { facts: {}, tris: null };
      this.renderBody();
      return;
    }
    const lesson = this.lesson;
    const index = this.index;
    void this.facts.measure(a.scene, req).then((m) => {
      if (!m || this.lesson !== lesson || this.index !== index || this.measuredKey !== key) return;
      this.measured = m;
      this.renderBody();
    });
  }

  /** The facts on screen plus those the lesson UI itself decides (the toggled variant's count). */
  private liveFacts(): Facts {
    const f: Facts = { ...(this.measured?.facts ?? {}) };
    const t = this.store.get();
    const pick =
      t.farFirst && t.noClosestHitPruning
        ? f.bothVariantsBoxTests
        : t.farFirst
          ? f.farFirstBoxTests
          : t.noClosestHitPruning
            ? f.noPruneBoxTests
            : f.boxTests;
    if (pick !== undefined) f.toggledBoxTests = pick;
    // While a query or instance scene plays, the facts are still those of the frame play started from.
    if (FRAME_MODES.includes(t.mode)) f.scenePlaying = t.motionPlaying ? 1 : 0;
    return f;
  }

  // ---- drawing ----

  private renderLessonList(): void {
    const ol = h('ol');
    for (const l of [...LESSONS, TOUR]) {
      const li = h('li');
      const a = h('a', { href: stepHref(l.id, 0), 'data-lesson': l.id }, l.title);
      a.addEventListener('click', (e) => {
        e.preventDefault();
        const saved = loadProgress().lessons[l.id];
        this.tourControls.userNavigated(0);
        this.store.set({ lesson: l.id, lessonStep: l.tour ? 0 : (saved?.step ?? 0) });
      });
      li.append(a, h('span', { class: 'lesson-summary' }, ` ${l.summary}`));
      ol.append(li);
    }
    this.lessonList.replaceChildren(h('h3', {}, 'Lessons'), ol);
  }

  private renderChrome(): void {
    const lesson = this.lesson!;
    const n = this.index;
    this.title.textContent = lesson.title;
    this.stepTitle.textContent = `Step ${n + 1} of ${lesson.steps.length}: ${lesson.steps[n].title}`;
    this.position.textContent = `${n + 1} / ${lesson.steps.length}`;
    this.prevBtn.disabled = n === 0;
    this.nextBtn.disabled = n === lesson.steps.length - 1;
    const seen = new Set(loadProgress().lessons[lesson.id]?.seen ?? []);
    this.stepList.replaceChildren(
      ...lesson.steps.map((s, i) => {
        const li = h('li');
        const a = h('a', { href: stepHref(lesson.id, i) }, s.title);
        if (i === n) a.setAttribute('aria-current', 'step');
        a.addEventListener('click', (e) => {
          e.preventDefault();
          this.go(i);
        });
        li.append(a);
        if (seen.has(i) && i !== n) li.append(h('span', { class: 'seen', 'aria-label': 'seen' }, ' ✓'));
        return li;
      }),
    );
    for (const a of this.lessonList.querySelectorAll('a')) {
      if (a.dataset.lesson === lesson.id) a.setAttribute('aria-current', 'page');
      else a.removeAttribute('aria-current');
    }
  }

  private renderBody(): void {
    const step = this.currentStep();
    if (!step || !this.measured) return;
    const f = this.liveFacts();
    const said = renderNarration(step.narration, f);
    // A state the lessons worker refused (say, the second camera's eye placed on the point it looks at): the
    // reason, named, and no number.
    const err = this.measured.error;
    const text = err ? `This state could not be measured: ${err}. ${said}`.trim() : said;
    // Only rewrite the live region when the words change, so screen readers are not re-read the same text.
    if (this.narration.textContent !== text) this.narration.textContent = text;
    this.renderQuestion(step, f);
    this.renderTask(step, f);
    this.renderToggles(step);
    const stepHighlights = resolveHighlights(step, f, this.answer !== null);
    this.store.set({ highlight: stepHighlights });
    const a = this.store.get();
    const highlight: number[] = stepHighlights.map((x) => x.node);
    if (this.answer !== null && step.question) {
      const c = step.question.choices[this.answer];
      const node = c?.node?.(f);
      if (node !== undefined && node >= 0) highlight.push(node);
    }
    const panelHidden = step.question?.hidesPanel === true && this.answer === null;
    this.view2d.render(
      step.panel && !panelHidden
        ? {
            panel: step.panel,
            facts: f,
            tris: this.measured.tris,
            ray: a.ray,
            depth: a.depth,
            highlight,
            bars: step.bars,
            structure: step.structure,
            rayEditable: (step.controls ?? []).includes('ray2d'),
          }
        : null,
    );
    this.root.dataset.facts = err ? 'error' : 'ready';
    if (this.lesson?.tour) this.tourControls.say(false);
  }

  private renderQuestion(step: LessonStep, f: Facts): void {
    const q = step.question;
    this.question.hidden = !q;
    if (!q) {
      document.body.classList.remove('lesson-predicting');
      this.question.replaceChildren();
      return;
    }
    const right = correctChoices(step, f);
    // While the learner predicts, the app's own readouts of the run (counts, stats) would give the answer away.
    document.body.classList.toggle('lesson-predicting', this.answer === null);
    const group = h('div', { role: 'group', 'aria-label': 'Your prediction' });
    q.choices.forEach((c, i) => {
      const b = h(
        'button',
        { type: 'button', 'data-testid': `lesson-choice-${i}`, 'data-correct': right.includes(i) ? 'true' : 'false' },
        renderSentence(c.label, f) ?? c.label,
      );
      if (this.answer === i) b.setAttribute('aria-pressed', 'true');
      b.addEventListener('click', () => this.choose(i));
      group.append(b);
    });
    const children: HTMLElement[] = [h('p', { class: 'prompt' }, renderSentence(q.prompt, f) ?? q.prompt), group];
    if (this.answer !== null) {
      const ok = right.includes(this.answer);
      const verdict = ok ? 'Right.' : 'Not this time; no harm done.';
      const reveal = h('p', {
        class: `reveal ${ok ? 'right' : 'wrong'}`,
        'data-testid': 'lesson-reveal',
        'data-verdict': ok ? 'right' : 'wrong',
      });
      reveal.textContent = `${verdict} ${renderNarration(q.reveal, f)} ${renderSentence(q.why, f) ?? ''}`.trim();
      children.push(reveal);
    }
    this.question.replaceChildren(...children);
  }

  private choose(i: number): void {
    this.answer = i;
    this.renderBody();
    // Keep focus on the chosen button (the re-render replaced it).
    (this.question.querySelector(`[data-testid="lesson-choice-${i}"]`) as HTMLButtonElement | null)?.focus();
  }

  private pickNode(node: number): void {
    const step = this.currentStep();
    if (!step?.question) return;
    const f = this.liveFacts();
    const i = step.question.choices.findIndex((c) => c.node?.(f) === node);
    if (i >= 0) this.choose(i);
  }

  private renderTask(step: LessonStep, f: Facts): void {
    const t = step.task;
    this.task.hidden = !t;
    if (!t) {
      this.task.replaceChildren();
      return;
    }
    // Once done, a task stays done for this visit of the step (the learner may go on playing with the ray).
    const done = this.taskSolved || taskDone(step, f, resolvedOf(this.store.get()));
    if (done) this.taskSolved = true;
    this.task.dataset.done = done ? 'true' : 'false';
    const children: HTMLElement[] = [h('p', { class: 'prompt' }, renderSentence(t.prompt, f) ?? t.prompt)];
    if (done)
      children.push(
        h('p', { class: 'done', 'data-testid': 'lesson-task-done' }, `Done. ${renderNarration(t.praise, f)}`),
      );
    else {
      if (this.hintShown)
        children.push(
          h('p', { class: 'hint', 'data-testid': 'lesson-hint' }, `Hint: ${renderSentence(t.hint, f) ?? t.hint}`),
        );
      const show = h('button', { type: 'button', 'data-testid': 'lesson-show-me' }, 'Show me');
      show.addEventListener('click', () => {
        const s = this.currentStep();
        if (!s?.task) return;
        this.store.set(statePatchOf(s.task.showMe(this.liveFacts(), resolvedOf(this.store.get()))));
      });
      children.push(show);
    }
    this.task.replaceChildren(...children);
  }

  private showHint(): void {
    this.hintShown = true;
    this.renderBody();
  }

  private renderToggles(step: LessonStep): void {
    const list = step.toggles ?? [];
    this.toggles.hidden = list.length === 0;
    if (list.length === 0) {
      this.toggles.replaceChildren();
      return;
    }
    if (this.toggles.childElementCount > 0 && this.toggles.dataset.for === `${this.lesson?.id}/${this.index}`) return;
    this.toggles.dataset.for = `${this.lesson?.id}/${this.index}`;
    const labels: Record<Toggle, string> = {
      farFirst: 'Far child first',
      noClosestHitPruning: 'No closest-hit pruning',
    };
    const items: HTMLElement[] = [h('legend', {}, 'Make a mistake on purpose')];
    for (const t of list) {
      const id = `lesson-toggle-${t}`;
      const input = h('input', { type: 'checkbox', id, 'data-testid': id });
      input.checked = this.store.get()[t];
      // The variant is app state: the ray mode records it and the 3D view and the player show it, at its end.
      input.addEventListener('change', () => this.store.set({ [t]: input.checked, step: STEP_END }));
      const label = h('label', { for: id });
      label.append(input, ` ${labels[t]}`);
      items.push(label);
    }
    this.toggles.replaceChildren(...items);
  }
}
