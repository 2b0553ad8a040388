/**
 * Step events end to end, in Chromium against the production build: the worker records a build and a ray, the
 * batches stream into the page's timelines (decoded there), the recorded ray equals the fast path, and the page
 * stays responsive (animation frames keep coming, the timeline grows frame after frame, no task anywhere near a
 * synchronous replay) while the worker builds and streams the full 871k-triangle dragon. The streaming figures
 * (events per second, long tasks over 50 ms) are printed for the report, never asserted as speeds.
 */
import { expect, test, type Page } from '@playwright/test';
import type { Session } from '../../src/app/session';
import bunny from 'bunny';
import { bruteForceClosestHit } from '../../src/core/index';

declare global {
  interface Window {
    __bvhlabSession?: Session;
    __longTasks?: number[];
  }
}

async function openDefault(page: Page) {
  await page.goto('./');
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true');
  await page.waitForFunction(() => !!window.__bvhlabSession);
  // Long tasks of the main thread, from now on.
  await page.evaluate(() => {
    window.__longTasks = [];
    new PerformanceObserver((list) => {
      for (const e of list.getEntries()) window.__longTasks!.push(e.duration);
    }).observe({ type: 'longtask' });
  });
}

test('a recorded build streams into the page timeline and ends with the tree the worker built', async ({ page }) => {
  await openDefault(page);
  const r = await page.evaluate(async () => {
    const s = window.__bvhlabSession!;
    const rec = s.recordBuild({ strategy: 'sah-binned', maxLeafSize: 1 }, { maxBatch: 1024, commit: true });
    const done = await rec.done;
    const tl = rec.timeline;
    const fin = tl.seek(tl.length - 1);
    const mid = tl.seek(Math.floor(tl.length / 2));
    const midCreated = mid.nodesCreated;
    let back = 0;
    while (tl.cursor > -1 && back < 100) {
      tl.step(-1);
      back++;
    }
    const first = tl.event(0);
    const split = tl.lastSplitOf(tl.seek(tl.length - 1));
    return {
      events: tl.length,
      eventCount: done.eventCount,
      batches: rec.stream.batches,
      nodes: done.stats.nodes,
      finNodes: fin.nodesCreated,
      finLeaves: fin.leaves,
      leaves: done.stats.leaves,
      midCreated,
      first,
      splitKind: split?.kind,
      boxes: done.boxes?.nodeIds.length ?? 0,
    };
  });
  expect(r.events).toBe(r.eventCount);
  expect(r.batches).toBeGreaterThan(3);
  expect(r.finNodes).toBe(r.nodes);
  expect(r.finLeaves).toBe(r.leaves);
  expect(r.nodes).toBe(2 * 3674 - 1); // leaf size 1: a full binary tree over the bunny's triangles
  expect(r.midCreated).toBeGreaterThan(0);
  expect(r.midCreated).toBeLessThan(r.nodes);
  expect(r.first).toMatchObject({ kind: 'node-created', node: 0, parent: -1, depth: 0, count: 3674 });
  expect(r.splitKind).toBe('split-chosen');
  expect(r.boxes).toBe(r.nodes);
});

test('a recorded ray in the page equals the fast path, and its timeline shows the stack', async ({ page }) => {
  await openDefault(page);
  // Aimed by the npm bunny's bounds (about [-5, 5] x [0, 9.7] x [-3.7, 3.8]): through its middle, from in front.
  const b = bunny as unknown as { positions: number[][]; cells: number[][] };
  const mesh = { positions: new Float32Array(b.positions.flat()), indices: new Uint32Array(b.cells.flat()) };
  const lo = [0, 1, 2].map((k) => Math.min(...b.positions.map((p) => p[k])));
  const hi = [0, 1, 2].map((k) => Math.max(...b.positions.map((p) => p[k])));
  const ray = {
    ox: (lo[0] + hi[0]) / 2,
    oy: (lo[1] + hi[1]) / 2,
    oz: hi[2] + 1,
    dx: 0.001,
    dy: -0.002,
    dz: -1,
    tMin: 0,
    tMax: Infinity,
  };
  const want = { t: Infinity, prim: -1, u: 0, v: 0 };
  bruteForceClosestHit(mesh, ray, want);
  expect(want.prim).toBeGreaterThanOrEqual(0);
  const r = await page.evaluate(async (ray) => {
    const s = window.__bvhlabSession!;
    const tl = await s.recordRay(ray);
    let maxStack = 0;
    for (let k = 0; k < tl.length; k++) maxStack = Math.max(maxStack, tl.step(1).stack.length);
    const fin = tl.state();
    return {
      result: tl.result,
      maxStack,
      done: fin.done,
      best: fin.best,
      visited: fin.visited.length,
      pruned: fin.pruned.length,
    };
  }, ray);
  expect(r.result.fast.prim).toBe(want.prim);
  expect(r.result.fast.t).toBe(want.t);
  expect(r.result.fast.hit).toBe(true);
  expect(r.result.recorded).toEqual(r.result.fast);
  expect(r.done).toBe(true);
  expect(r.best?.prim).toBe(r.result.fast.prim);
  expect(r.visited).toBe(r.result.fast.nodesVisited);
  expect(r.pruned).toBeGreaterThan(0);
  expect(r.maxStack).toBeGreaterThan(0);
});

test('the page stays responsive while the worker builds and streams the 871k dragon', async ({ page }) => {
  test.setTimeout(240_000);
  await openDefault(page);
  const r = await page.evaluate(async () => {
    const s = window.__bvhlabSession!;
    let frames = 0;
    let running = true;
    const tick = () => {
      frames++;
      if (running) requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
    // 1. The worker loads and builds the full dragon (the fast path, as the gallery does).
    window.__longTasks = [];
    const t0 = performance.now();
    const ready = await s.loadScene('dragon-871k', { strategy: 'sah-binned', maxLeafSize: 4 });
    const loadMs = performance.now() - t0;
    const framesDuringLoad = frames;
    const longDuringLoad = window.__longTasks.slice();
    // 2. The worker rebuilds it recording every step; the events stream into the page's timeline live.
    window.__longTasks = [];
    const f1 = frames;
    const rec = s.recordBuild({ strategy: 'sah-binned', maxLeafSize: 4 });
    const lengthsSeen = new Set<number>();
    let lagSeen = false;
    const watch = () => {
      lengthsSeen.add(rec.timeline.length);
      if (rec.timeline.indexed < rec.timeline.length) lagSeen = true;
      if (!rec.timeline.complete) requestAnimationFrame(watch);
    };
    requestAnimationFrame(watch);
    const done = await rec.done;
    const live = { ...rec.stream };
    const framesDuringRecord = frames - f1;
    const longDuringRecord = window.__longTasks.slice();
    const fin = rec.timeline.seek(rec.timeline.length - 1);
    const nodesMatch = fin.nodesCreated === ready.stats.nodes && done.stats.nodes === ready.stats.nodes;
    running = false;
    return {
      triangles: ready.stats.triangles,
      loadMs,
      buildMs: ready.stats.buildMs,
      framesDuringLoad,
      longDuringLoad,
      events: done.eventCount,
      recordBuildMs: done.stats.buildMs,
      live,
      framesDuringRecord,
      longDuringRecord,
      distinctLengths: lengthsSeen.size,
      lagSeen,
      nodesMatch,
    };
  });
  console.log(
    `[streaming] dragon ${r.triangles} tris: load+build ${r.loadMs.toFixed(0)} ms (build ${r.buildMs.toFixed(0)} ms), ` +
      `frames ${r.framesDuringLoad}, long tasks ${JSON.stringify(r.longDuringLoad.map(Math.round))}`,
  );
  console.log(
    `[streaming] recorded build: ${r.events} events in ${r.live.batches} batches, worker build ${r.recordBuildMs.toFixed(0)} ms, ` +
      `longest append ${r.live.maxAppendMs.toFixed(1)} ms, frames ${r.framesDuringRecord}, ` +
      `long tasks ${JSON.stringify(r.longDuringRecord.map(Math.round))}, timeline lengths seen ${r.distinctLengths}`,
  );
  expect(r.triangles).toBe(871414);
  expect(r.nodesMatch).toBe(true);
  expect(r.live.events).toBe(r.events);
  // Streaming: the player saw the timeline at many different lengths while the build ran.
  expect(r.distinctLengths).toBeGreaterThan(5);
  expect(r.framesDuringRecord).toBeGreaterThan(5);
  expect(r.framesDuringLoad).toBeGreaterThan(5);
  // Responsive. The goal (no main-thread task over 50 ms) is a timing figure: it is printed above and reported,
  // not asserted, because on the shared 2-core machine other processes stretch any task. What is asserted is the
  // structure that makes it hold: the page never does the work in one piece (appending a batch only stores it; the
  // timeline indexes in short background slices), so no task comes near the second a synchronous replay of ~4
  // million events would take.
  expect(r.lagSeen).toBe(true); // events were received before they were indexed: appending does not do the work
  expect(Math.max(0, ...r.longDuringLoad, ...r.longDuringRecord)).toBeLessThan(1000);
});

test('stream throughput: batches sent back to back reach the page timeline (figure printed)', async ({ page }) => {
  test.setTimeout(180_000);
  await openDefault(page);
  const r = await page.evaluate(async () => {
    const s = window.__bvhlabSession!;
    await s.loadScene('dragon-203k', { strategy: 'sah-binned', maxLeafSize: 4 });
    const rec = s.recordBuild({ strategy: 'sah-binned', maxLeafSize: 4 }, { deliver: 'after' });
    const done = await rec.done;
    const st = rec.stream;
    // Indexing (checkpoints, per-node facts) normally runs in background slices; time it in one go here.
    const left = done.eventCount - rec.timeline.indexed;
    const i0 = performance.now();
    rec.timeline.indexAll();
    const indexMs = performance.now() - i0;
    return {
      indexRate: left > 0 ? left / indexMs / 1000 : NaN,
      events: done.eventCount,
      batches: st.batches,
      receiveMs: st.lastAt - st.firstAt,
      endToEndMs: st.lastAt - st.firstSentAt,
      maxAppendMs: st.maxAppendMs,
      complete: rec.timeline.complete && rec.timeline.length === done.eventCount,
    };
  });
  const perSec = (n: number, ms: number) => (((n / ms) * 1000) / 1e6).toFixed(2);
  console.log(
    `[streaming] throughput: ${r.events} events, ${r.batches} batches; worker post -> page timeline ${r.endToEndMs.toFixed(0)} ms ` +
      `= ${perSec(r.events, r.endToEndMs)} M events/s; page receive+decode ${perSec(r.events, r.receiveMs)} M events/s; ` +
      `longest append ${r.maxAppendMs.toFixed(1)} ms; timeline indexing ${r.indexRate.toFixed(2)} M events/s`,
  );
  expect(r.complete).toBe(true);
  expect(r.batches).toBeGreaterThan(1);
});

test('a worker that throws is reported in words and restarted; recording keeps working', async ({ page }) => {
  await openDefault(page);
  await page.evaluate(() => window.__bvhlabSession!.client.debugCrash('throw'));
  await expect(page.getByTestId('error')).toContainText('stopped unexpectedly');
  const r = await page.evaluate(async () => {
    const s = window.__bvhlabSession!;
    const tl = await s.recordRay({
      ox: -0.02,
      oy: 0.11,
      oz: 1,
      dx: 0.001,
      dy: -0.002,
      dz: -1,
      tMin: 0,
      tMax: Infinity,
    });
    return { restarts: s.restarts, result: tl.result };
  });
  expect(r.restarts).toBe(1);
  expect(r.result.fast.hit).toBe(true);
  expect(r.result.recorded).toEqual(r.result.fast);
});
