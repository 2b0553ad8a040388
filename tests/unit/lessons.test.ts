/**
 * Lessons are data, and this checks the data against the engine and the real scenes:
 *  - every lesson (and the tour) validates: each step's state is valid for its scene, every scene, control, fact
 *    and format it names exists, and a broken lesson is reported (the validator can fail);
 *  - every narration template renders on the scene its step names, from facts measured on the real mesh: every
 *    unconditional sentence has all its facts, no placeholder is left, each question has exactly one right choice
 *    for the live facts, and each task is not done at the start of its step but is done by its "show me";
 *  - the template renderer drops a sentence whose fact is missing (hand-written cases).
 */
import { beforeAll, describe, expect, it } from 'vitest';
import {
  correctChoices,
  measuresOf,
  resolveStep,
  taskDone,
  validateLesson,
  applyPatch,
  stepHref,
  parseLessonQuery,
  resolveHighlights,
  factsRequestOf,
} from '../../src/lessons/engine';
import { LESSONS, TOUR } from '../../src/lessons/index';
import { TreeCache, measureFacts } from '../../src/lessons/measure';
import { renderNarration, renderSentence, templateRefs } from '../../src/lessons/narrate';
import type { Facts } from '../../src/lessons/facts';
import type { Mesh } from '../../src/core/types';
import type { Lesson, ResolvedState } from '../../src/lessons/types';
import { loadSceneMesh } from '../../src/scenes/load';
import { tumbleMeshes } from '../../src/effects/instances/tumble-scene';
import { readFile } from 'node:fs/promises';
import { join } from 'node:path';
import { createWasmCore, type WasmCore } from '../../src/wasm/wasm-core';

const ALL: Lesson[] = [...LESSONS, TOUR];
const caches = new Map<string, TreeCache>();
let wasm: WasmCore | null = null;
/** The instance scene's meshes (the two-level lesson measures on them). */
let tumble: Mesh[] | null = null;
/** Facts per request: the two-level lesson's steps share one timed measurement of their frame, as on the page. */
const measured = new Map<string, Facts>();

/** In Node the packed gallery meshes (generated/meshes/, made by `npm ci`'s prepare) are read from disk, not fetched. */
async function withDiskFetch<T>(run: () => Promise<T>): Promise<T> {
  const real = globalThis.fetch;
  globalThis.fetch = (async (input: RequestInfo | URL) => {
    const url = String(input);
    const m = /generated\/meshes\/[\w.-]+$/.exec(url);
    if (!m) return real(input);
    const bytes = await readFile(join(process.cwd(), m[0]));
    return new Response(bytes, { headers: { 'content-length': String(bytes.byteLength) } });
  }) as typeof fetch;
  try {
    return await run();
  } finally {
    globalThis.fetch = real;
  }
}

beforeAll(async () => {
  wasm = await createWasmCore();
  tumble = await tumbleMeshes();
  const scenes = new Set<string>();
  for (const l of ALL) l.steps.forEach((_s, i) => scenes.add(resolveStep(l, i).scene));
  for (const id of scenes) caches.set(id, new TreeCache(await withDiskFetch(() => loadSceneMesh(id))));
}, 120_000);

/** Facts for a state, with the expensive timed measurements left out where only their presence matters. */
function factsFor(s: ResolvedState, measure: ReturnType<typeof measuresOf>): Facts {
  const req = {
    ...factsRequestOf(s, measure),
    frame: s.frame !== undefined ? { frame: s.frame, probe: null } : null,
  };
  const key = JSON.stringify([s.scene, req]);
  const f = { ...(measured.get(key) ?? measureFacts(caches.get(s.scene)!, req, { wasm, tumble })) };
  measured.set(key, { ...f });
  if (f.boxTests !== undefined) f.toggledBoxTests = f.boxTests;
  return f;
}

describe('lesson data', () => {
  it('every lesson and the tour validate', () => {
    for (const l of ALL) expect(validateLesson(l), l.id).toEqual([]);
    expect(new Set(ALL.map((l) => l.id)).size).toBe(ALL.length);
  });

  it('the validator reports broken lessons', () => {
    const broken: Lesson = {
      id: 'Broken Lesson',
      title: 'x',
      summary: 'x',
      base: { scene: 'no-such-scene' },
      steps: [{ title: 'a', narration: ['{noSuchFact} and {boxTests|weird}'], controls: ['nope' as never] }],
    };
    const p = validateLesson(broken).join('\n');
    expect(p).toMatch(/lesson id/);
    expect(p).toMatch(/unknown scene "no-such-scene"/);
    const bad2: Lesson = {
      id: 'bad',
      title: 'x',
      summary: 'x',
      base: { scene: 'centroid-fan', mode: 'ray', ray: { origin: [0, 0, 0], direction: [0, 0, 0] } },
      steps: [
        { title: 'a', narration: ['{noSuchFact} and {boxTests|weird} {'], controls: ['nope' as never], panel: 'boxes' },
      ],
    };
    const q = validateLesson(bad2).join('\n');
    expect(q).toMatch(/has no rays/);
    expect(q).toMatch(/direction is zero/);
    expect(q).toMatch(/\{noSuchFact\}/);
    expect(q).toMatch(/boxTests\|weird/);
    expect(q).toMatch(/stray brace/);
    expect(q).toMatch(/unknown control "nope"/);
    expect(q).toMatch(/flat scenes only/);
    const tooLong: Lesson = { ...TOUR, id: 'long', steps: TOUR.steps.map((s) => ({ ...s, seconds: 20 })) };
    expect(validateLesson(tooLong).join('\n')).toMatch(/over 60 s/);
  });

  it('the tour lasts under 60 seconds', () => {
    const total = TOUR.steps.reduce((t, s) => t + (s.seconds ?? 0), 0);
    expect(total).toBeGreaterThan(0);
    expect(total).toBeLessThanOrEqual(60);
  });
});

describe('narration renders from measured facts on every scene it names', () => {
  for (const lesson of ALL) {
    it(`${lesson.id}: every step`, () => {
      lesson.steps.forEach((step, i) => {
        const where = `${lesson.id} step ${i}`;
        const s = resolveStep(lesson, i);
        const f = factsFor(s, measuresOf(step));
        for (const sentence of step.narration) {
          if (typeof sentence === 'string')
            expect(renderSentence(sentence, f), `${where}: "${sentence}"`).not.toBeNull();
        }
        const text = renderNarration(step.narration, f);
        expect(text.length, where).toBeGreaterThan(20);
        expect(text, where).not.toMatch(/[{}]|NaN|undefined/);
        if (step.question) {
          expect(correctChoices(step, f), `${where}: exactly one right choice`).toHaveLength(1);
          for (const c of step.question.choices) expect(renderSentence(c.label, f), where).not.toBeNull();
          expect(renderNarration(step.question.reveal, f).length, where).toBeGreaterThan(10);
        }
        if (step.highlight) {
          const shown = resolveHighlights(step, f, true);
          expect(shown, `${where}: every highlight is drawn`).toHaveLength(step.highlight.length);
          for (const h of shown) {
            expect(h.node, where).toBeLessThan(f.nodes!);
            expect(h.label, where).not.toMatch(/[{};]|NaN|undefined/);
          }
          if (step.highlight.some((h) => h.afterAnswer))
            expect(resolveHighlights(step, f, false).length, `${where}: held back`).toBeLessThan(shown.length);
        }
        if (step.task) {
          expect(taskDone(step, f, s), `${where}: task not done at the start`).toBe(false);
          const shown = applyPatch(s, step.task.showMe(f, s));
          const g = factsFor(shown, measuresOf(step));
          expect(taskDone(step, g, shown), `${where}: show me does the task`).toBe(true);
          expect(renderNarration(step.task.praise, g).length, where).toBeGreaterThan(10);
        }
      });
    });
  }
});

describe('templates and links', () => {
  it('drops a sentence whose fact is absent, formats the others', () => {
    const f: Facts = { boxTests: 37, triangles: 3674, ratio: undefined } as Facts;
    expect(renderSentence('{boxTests} boxes, not {triangles}', f)).toBe('37 boxes, not 3,674');
    expect(renderSentence('{boxTests} boxes and {triangleTests} triangles', f)).toBeNull();
    expect(renderSentence({ text: 'hit', when: (g) => g.hit === 1 }, f)).toBeNull();
    expect(renderNarration(['{boxTests} boxes.', 'Missing {hitT}.', 'Plain.'], f)).toBe('37 boxes. Plain.');
    expect(renderSentence('{skippedPct|pct}', { skippedPct: 99.86 })).toBe('99.9%');
    expect(renderSentence('{speedRatio|x}', { speedRatio: 1.0693 })).toBe('1.1x');
    expect(renderSentence('{bruteFrameTests|words}', { bruteFrameTests: 7_618_406_400 })).toBe('7.62 billion');
    expect(renderSentence('{sahAxis|axis}', { sahAxis: 2 })).toBe('z');
    expect(templateRefs('{a} {boxTests|f9}').unknown).toEqual(['a', 'boxTests|f9']);
  });

  it('deep links round-trip', () => {
    expect(stepHref('slab-test', 3)).toBe('?lesson=slab-test&step=3');
    expect(parseLessonQuery('?lesson=slab-test&step=3')).toEqual({ lesson: 'slab-test', step: 3 });
    expect(parseLessonQuery('?lesson=sah')).toEqual({ lesson: 'sah', step: null });
    expect(parseLessonQuery('?lesson=sah&step=-2')).toEqual({ lesson: 'sah', step: null });
    expect(parseLessonQuery('?scene=bunny')).toEqual({ lesson: null, step: null });
  });
});

/** The textbook slab test (written here, not the core's): entry t of a ray into a box, or Infinity on a miss. */
function entryT(o: number[], d: number[], b: ArrayLike<number>, at: number): number {
  let t0 = 0;
  let t1 = Infinity;
  for (let a = 0; a < 3; a++) {
    const lo = b[at + a];
    const hi = b[at + 3 + a];
    if (d[a] === 0) {
      if (o[a] < lo || o[a] > hi) return Infinity;
      continue;
    }
    let n = (lo - o[a]) / d[a];
    let x = (hi - o[a]) / d[a];
    if (n > x) [n, x] = [x, n];
    t0 = Math.max(t0, n);
    t1 = Math.min(t1, x);
  }
  return t0 <= t1 ? t0 : Infinity;
}

describe('highlights point at the boxes they name (oracles: a slab test and a tree walk written here)', () => {
  it('"near child" is the root child the ray enters first; "far child" the other', () => {
    const lesson = LESSONS.find((l) => l.id === 'traversal')!;
    const s = resolveStep(lesson, 0);
    const f = factsFor(s, measuresOf(lesson.steps[0]));
    const [near, far] = resolveHighlights(lesson.steps[0], f, true);
    const bvh = caches.get(s.scene)!.get(s.strategy, s.bins, s.leafSize).bvh;
    const left = 1;
    const right = bvh.u32[6];
    const o = s.ray!.origin;
    const d = s.ray!.direction;
    const tl = entryT(o, d, bvh.f32, 8 * left);
    const tr = entryT(o, d, bvh.f32, 8 * right);
    expect(Number.isFinite(tl) && Number.isFinite(tr)).toBe(true);
    expect(tl).not.toBe(tr);
    expect(near.node).toBe(tl < tr ? left : right);
    expect(far.node).toBe(tl < tr ? right : left);
  });

  it('"skipped" is a subtree the ray cannot hit anything in, holding the triangles its label says', () => {
    const lesson = LESSONS.find((l) => l.id === 'pruning')!;
    const i = lesson.steps.findIndex((st) => st.highlight?.some((h) => h.label.startsWith('skipped')));
    const s = resolveStep(lesson, i);
    const f = factsFor(s, measuresOf(lesson.steps[i]));
    const [h] = resolveHighlights(lesson.steps[i], f, true);
    const bvh = caches.get(s.scene)!.get(s.strategy, s.bins, s.leafSize).bvh;
    // Triangles under the node, by walking its subtree.
    const count = (n: number): number => {
      const meta = bvh.u32[8 * n + 7];
      return meta >= 4 ? meta >>> 2 : count(n + 1) + count(bvh.u32[8 * n + 6]);
    };
    expect(h.label).toBe(`skipped: ${count(h.node).toLocaleString('en-US')} triangles`);
    expect(h.node).toBeGreaterThan(0);
    const t = entryT(s.ray!.origin, s.ray!.direction, bvh.f32, 8 * h.node);
    // Missed, or entered only beyond the closest hit.
    expect(t === Infinity || t > (f.hitT ?? Infinity)).toBe(true);
  });
});

describe('SAH vs median speed, both engines', () => {
  it('the WASM figures come with every WASM answer checked against the TS core, and a consistent spread', () => {
    const s = resolveStep(
      LESSONS.find((l) => l.id === 'numbers')!,
      0,
    );
    const f = measureFacts(
      caches.get(s.scene)!,
      { strategy: s.strategy, bins: s.bins, leafSize: s.leafSize, ray: null, measure: ['speed'] },
      { wasm },
    );
    expect(f.wasmMismatches).toBe(0);
    for (const k of ['speedRatio', 'wasmSpeedRatio'] as const) {
      const lo = k === 'speedRatio' ? f.speedRatioLo! : f.wasmSpeedRatioLo!;
      const hi = k === 'speedRatio' ? f.speedRatioHi! : f.wasmSpeedRatioHi!;
      expect(f[k]! > 0 && lo <= f[k]! && f[k]! <= hi, k).toBe(true);
    }
    expect(f.wasmSahMrays! > 0 && f.wasmMedianMrays! > 0).toBe(true);
    // Without the WASM core, no WASM figure is made up.
    const ts = measureFacts(caches.get(s.scene)!, {
      strategy: s.strategy,
      bins: s.bins,
      leafSize: s.leafSize,
      ray: null,
      measure: ['speed'],
    });
    expect(ts.wasmSpeedRatio).toBeUndefined();
    expect(ts.speedRatio! > 0).toBe(true);
  });
});
