/**
 * No lesson question is judged on a timing (issue #23 follow-up). Timings move with the machine's load (this machine
 * runs at load 10-30), so a verdict read from one would flip between a quiet and a loaded run:
 *  - every question of every lesson: the facts its choices read (recorded through a proxy) include no timed fact,
 *    a fact being timed when its description in FACT_DOCS names ms, ns or rays per second, or names a timed fact;
 *  - the LBVH and refit + rebuild steps measured as the lessons worker measures them: the verdict stays the same
 *    when every timed fact is set to 0 and to 10^9, and exactly one choice is right;
 *  - their work counts against an independent count of the same work: the builds' own recorder events (each node's
 *    triangle count as the builder created it, and whether it split) instead of the tree's flat layout.
 */
import { beforeAll, describe, expect, it } from 'vitest';
import { buildBVH, type BuildRecorder, type BVH, type Mesh } from '../../src/core/index';
import { flattenInstances } from '../../src/core/instances';
import { tumbleBlases, tumbleMeshes, tumbleSceneAt } from '../../src/effects/instances/tumble-scene';
import { instanceFacts } from '../../src/lessons/measure-instances';
import { correctChoices, factsRequestOf, measuresOf, resolveStep } from '../../src/lessons/engine';
import { FACT_DOCS, FACT_NAMES, type FactName, type Facts } from '../../src/lessons/facts';
import { LESSONS, findLesson } from '../../src/lessons/index';
import { measureFacts, TreeCache } from '../../src/lessons/measure';
import { renderSentence } from '../../src/lessons/narrate';
import type { Lesson } from '../../src/lessons/types';
import { loadSceneMesh } from '../../src/scenes/load';
import { makeTwistBreathe, twistBreatheAt } from '../../src/effects/motion/deform';
import { FRAME_RATE } from '../../src/effects/types';
import { BREATHE, FRAMES } from '../../src/lessons/measure-motion';

/**
 * Facts measured as a time: by their description (ms, ns, nanoseconds, milliseconds, seconds of work, rays per
 * second, speed), the rounds' spread of such a fact (its name plus Lo or Hi), or a figure worked out from one.
 */
function timedFacts(): Set<FactName> {
  const timed = new Set<FactName>(
    FACT_NAMES.filter((k) =>
      /\bms\b|\bns\b|\(ms|nanoseconds|milliseconds|in seconds|rays per second|\bMrays\b|\bspeed\b/.test(FACT_DOCS[k]),
    ),
  );
  for (let grew = true; grew;) {
    grew = false;
    for (const k of FACT_NAMES) {
      if (timed.has(k)) continue;
      const words = FACT_DOCS[k].split(/[^A-Za-z0-9]+/);
      const spreadOf = k.replace(/(Lo|Hi)$/, '') as FactName;
      if ((spreadOf !== k && timed.has(spreadOf)) || words.some((w) => timed.has(w as FactName))) {
        timed.add(k);
        grew = true;
      }
    }
  }
  return timed;
}
const TIMED = timedFacts();

/** The facts a question's choices read, over several fact values (so no && chain hides a later read). */
function factsRead(lesson: Lesson): Map<string, Set<string>> {
  const out = new Map<string, Set<string>>();
  for (const step of lesson.steps) {
    const q = step.question;
    if (!q) continue;
    const read = new Set<string>();
    for (const v of [0, 1, 1e9, -1]) {
      const f = new Proxy({} as Facts, {
        get: (_t, k) => {
          if (typeof k === 'string') read.add(k);
          return v;
        },
      });
      for (const c of q.choices) {
        try {
          c.correct(f);
        } catch {
          /* a choice that throws on these values still recorded what it read */
        }
      }
    }
    out.set(step.title, read);
  }
  return out;
}

describe('no lesson question reads a timed fact', () => {
  it('the timed facts are the ones the lessons time (the classifier finds them)', () => {
    const timed = ['lbvhBuildMs', 'lbvhBuildSpeedup', 'rebuildOverRefit', 'refitMs', 'nsPerBoxTest', 'speedRatioLo'];
    for (const k of [...timed, 'nsPerTest', 'bruteFrameSeconds', 'bvhFrameMs', 'naiveOverSweep', 'flatOverTlas'])
      expect(TIMED.has(k as FactName), k).toBe(true);
    const counted = ['lbvhWorkRatio', 'rebuildOverRefitWork', 'lbvhTestsRatio', 'rebuildOverRefitVisits'];
    for (const k of [...counted, 'triangles', 'motionFrames', 'bruteFrameTests', 'boxesPerTriangleTest'])
      expect(TIMED.has(k as FactName), k).toBe(false);
  });

  for (const lesson of LESSONS) {
    it(lesson.id, () => {
      const timedReads = [...factsRead(lesson)].flatMap(([title, keys]) =>
        [...keys].filter((k) => TIMED.has(k as FactName)).map((k) => `${title}: ${k}`),
      );
      expect(timedReads).toEqual([]);
    });
  }
});

const meshes = new Map<string, Mesh>();
beforeAll(async () => {
  for (const id of ['bunny', 'bunny-breathing']) meshes.set(id, await loadSceneMesh(id));
});

function measured(lessonId: string, title: string): { f: Facts; mesh: Mesh; lesson: Lesson; n: number } {
  const lesson = findLesson(lessonId)!;
  const n = lesson.steps.findIndex((s) => s.title === title);
  expect(n, title).toBeGreaterThanOrEqual(0);
  const s = resolveStep(lesson, n);
  const mesh = meshes.get(s.scene)!;
  return { f: measureFacts(new TreeCache(mesh), factsRequestOf(s, measuresOf(lesson.steps[n]))), mesh, lesson, n };
}

function expectVerdictIgnoresTimings(lesson: Lesson, n: number, f: Facts): void {
  const right = correctChoices(lesson.steps[n], f);
  expect(right).toHaveLength(1);
  let timedSet = 0;
  for (const wild of [0, 1e9]) {
    const b: Facts = { ...f };
    for (const k of Object.keys(b))
      if (TIMED.has(k as FactName) && typeof b[k as FactName] === 'number') {
        (b as Record<string, number>)[k] = wild;
        timedSet++;
      }
    expect(correctChoices(lesson.steps[n], b)).toEqual(right);
  }
  // The step does measure timings (shown as context), so the check above moved something.
  expect(timedSet).toBeGreaterThan(0);
  // Both reveal sentences are shown (a sentence naming an absent fact would be dropped): the count and the timing.
  const reveal = lesson.steps[n].question!.reveal;
  expect(reveal.map((r) => renderSentence(r, f))).not.toContain(null);
}

/** Each node's triangle count and whether it split, as the builder reported them while building. */
function recordedNodes(mesh: Mesh, strategy: 'lbvh' | 'sah-binned'): { count: number; inner: boolean }[] {
  const nodes: { count: number; inner: boolean }[] = [];
  const rec: BuildRecorder = {
    nodeCreated: (node, _p, _d, _b, _first, count) => (nodes[node] = { count, inner: false }),
    splitCandidates: () => {},
    splitChosen: (node) => (nodes[node].inner = true),
    leafMade: () => {},
  };
  buildBVH(mesh, { strategy, bins: 16, maxLeafSize: 4, recorder: rec });
  return nodes;
}

describe('LBVH: how much less work, judged on the count', () => {
  it('the steps of both builds, counted from their recorded nodes; the verdict ignores the timings', () => {
    const { f, mesh, lesson, n } = measured('lbvh', 'Build time: LBVH against binned SAH');
    const tris = mesh.indices!.length / 3;
    // LBVH: 3 passes (bounds, centroid bounds, codes) + 3 radix scatters of n and 1024 buckets each; each leaf
    // reads its triangles for its box, each inner node its two children and its binary search.
    let lbvh = 3 * tris + 3 * (tris + 1024);
    for (const node of recordedNodes(mesh, 'lbvh'))
      lbvh += node.inner ? 2 + Math.ceil(Math.log2(Math.max(1, node.count - 1))) : node.count;
    // Binned: bounds and root scan; per node of 2+ triangles 3 bin drops each and 2 sweeps of B - 1 per axis; per
    // inner node a partition pass.
    let binned = 2 * tris;
    for (const node of recordedNodes(mesh, 'sah-binned'))
      if (node.count > 1) binned += 3 * node.count + 6 * (Math.min(16, node.count) - 1) + (node.inner ? node.count : 0);
    expect(f.lbvhBuildWork).toBe(lbvh);
    expect(f.binnedBuildWork).toBe(binned);
    expect(f.lbvhWorkRatio).toBe(binned / lbvh);
    // The sort is O(n), binned SAH O(n log n): LBVH does less, whatever the clock says.
    expect(binned).toBeGreaterThan(lbvh);
    expectVerdictIgnoresTimings(lesson, n, f);
  });
});

describe('refit + rebuild: how many times the work, judged on the count', () => {
  it('the steps of a refit and a rebuild, counted from the recorded nodes; the verdict ignores the timings', () => {
    const { f, mesh: rest, lesson, n } = measured('refit-rebuild', 'Refit: same tree, new boxes');
    const tris = rest.indices!.length / 3;
    // Counted on the last frame's tree (the one rebuilt and refitted side by side): the mesh moved FRAMES frames.
    const mesh: Mesh = { positions: rest.positions.slice(), indices: rest.indices };
    twistBreatheAt(makeTwistBreathe(rest.positions, ...BREATHE), FRAMES / FRAME_RATE, mesh.positions);
    const nodes = recordedNodes(mesh, 'sah-binned');
    // Refit: gather the triangles, each leaf's triangles or each inner node's two children, the SAH at every node.
    let refit = tris;
    for (const node of nodes) refit += (node.inner ? 2 : node.count) + 1;
    let rebuild = 2 * tris;
    for (const node of nodes)
      if (node.count > 1)
        rebuild += 3 * node.count + 6 * (Math.min(16, node.count) - 1) + (node.inner ? node.count : 0);
    expect(f.motionRefitWork).toBe(refit);
    expect(f.motionRebuildWork).toBe(rebuild);
    expect(f.rebuildOverRefitWork).toBe(rebuild / refit);
    expect(f.motionRebuildRounds).toBeGreaterThan(1);
    expectVerdictIgnoresTimings(lesson, n, f);
  });
});

/** Triangles (instances, for a TLAS) under each node, by a recursive walk of the tree's child links. */
function subtreeCounts(bvh: BVH): number[] {
  const counts: number[] = [];
  const u = bvh.u32;
  const walk = (i: number): number => {
    const meta = u[8 * i + 7];
    counts[i] = meta >= 4 ? meta >>> 2 : walk(i + 1) + walk(u[8 * i + 6]);
    return counts[i];
  };
  walk(0);
  return counts;
}

/** A binned build's steps, as build-work.ts documents them, from the walked counts. */
function binnedSteps(bvh: BVH): number {
  const counts = subtreeCounts(bvh);
  let w = 2 * bvh.triangleCount;
  counts.forEach((count, i) => {
    if (count > 1) w += 3 * count + 6 * (Math.min(16, count) - 1) + (bvh.u32[8 * i + 7] < 4 ? count : 0);
  });
  return w;
}

describe('two levels: how much cheaper the TLAS rebuild is, judged on the count', () => {
  it('the steps of a TLAS and a flat rebuild, counted from the walked trees; the verdict ignores the timings', async () => {
    const lesson = findLesson('two-level')!;
    const n = lesson.steps.findIndex((s) => s.question?.choices.some((c) => c.label.includes('1,000 times')));
    expect(n).toBeGreaterThanOrEqual(0);
    const meshes = await tumbleMeshes();
    const frame = 30;
    const f: Facts = {};
    instanceFacts(meshes, { frame, probe: null }, f);
    f.queryFrame = frame; // what measureFacts adds for a step at a frame (the reveal names it)
    // The same frame, placed again here: its TLAS and the flat tree over its world triangles.
    const { scene } = tumbleSceneAt(tumbleBlases(meshes), frame / FRAME_RATE);
    const flat = buildBVH(flattenInstances(scene), { strategy: 'sah-binned', maxLeafSize: 4 });
    const tlas = scene.count + binnedSteps(scene.tlas);
    const whole = flat.triangleCount + binnedSteps(flat);
    expect(f.tlasRebuildWork).toBe(tlas);
    expect(f.flatRebuildWork).toBe(whole);
    expect(f.flatOverTlasWork).toBe(whole / tlas);
    // Every world triangle against every instance: the flat rebuild is the dearer one, whatever the clock says.
    expect(whole).toBeGreaterThan(tlas);
    expectVerdictIgnoresTimings(lesson, n, f);
  }, 120_000);
});
