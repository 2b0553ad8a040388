// What the page's long main-thread tasks are: a CPU profile (Chrome DevTools Protocol, Profiler domain) of a page
// load and of the interactions of scripts/page-bench.mjs, in headless Chromium (software WebGL) against a build that
// is not minified (function names survive). A profiling tool, not a test: it prints, it asserts nothing.
//   node scripts/page-profile.mjs [--scene dragon-871k] [--port 4199] [--top 10] [--ui] [--drop FILE]
// For every long task (PerformanceObserver 'longtask', over 50 ms) it prints the task's start and duration and the
// functions the profiler's samples in it were in: self time (the innermost frame; "(program)" is native work outside
// JavaScript, such as the GPU command buffer or layout) and total time (any frame of the stack).
import { basename } from 'node:path';
import { chromium } from '@playwright/test';
import { buildAndServe, LAUNCH, LONGTASK_SCRIPT } from './page-server.mjs';

const argv = process.argv.slice(2);
const opt = (name, def) => {
  const i = argv.indexOf(`--${name}`);
  return i >= 0 ? argv[i + 1] : def;
};
const SCENE = opt('scene', 'dragon-871k');
const PORT = Number(opt('port', '4199'));
const TOP = Number(opt('top', '10'));
const UI = argv.includes('--ui');
const DROP = opt('drop', null);
const { base: BASE, server } = buildAndServe({ port: PORT, prefix: 'bvhlab-profile-', minify: false });

// Busy for 'ms' in a function the profile can find by name: ties the profile's clock to performance.now().
const MARKER_SCRIPT = `
  window.__profileMarker = function __profileMarker(ms) {
    const t = performance.now();
    while (performance.now() - t < ms) {}
    return t;
  };
`;

/** Sample times (ms, profile clock) and the node of each sample; node id -> node, and parents. */
function indexProfile(profile) {
  const nodes = new Map(profile.nodes.map((n) => [n.id, n]));
  const parent = new Map();
  for (const n of profile.nodes) for (const c of n.children ?? []) parent.set(c, n.id);
  const times = [];
  let t = profile.startTime;
  for (const d of profile.timeDeltas) {
    t += d;
    times.push(t / 1000);
  }
  return { nodes, parent, times, samples: profile.samples };
}

const label = (n) => {
  const f = n.callFrame;
  const where = f.url ? ` ${basename(f.url.split('?')[0])}:${f.lineNumber + 1}` : '';
  return `${f.functionName || '(anonymous)'}${where}`;
};

function stackOf(ix, id) {
  const out = [];
  for (let k = id; k !== undefined; k = ix.parent.get(k)) out.push(ix.nodes.get(k));
  return out;
}

/** Offset to add to a profile time to get performance.now(): from the marker's first sample. */
function markerOffset(ix, markerStart) {
  for (let i = 0; i < ix.samples.length; i++) {
    if (stackOf(ix, ix.samples[i]).some((n) => n.callFrame.functionName === '__profileMarker')) {
      return markerStart - ix.times[i];
    }
  }
  throw new Error(`marker not found in the profile (${ix.samples.length} samples)`);
}

function report(ix, offset, tasks, title) {
  console.log(`\n== ${title}: ${tasks.length} long tasks`);
  const dt = (i) => (i + 1 < ix.times.length ? ix.times[i + 1] - ix.times[i] : 0);
  for (const [start, dur] of tasks) {
    const self = new Map();
    const total = new Map();
    for (let i = 0; i < ix.samples.length; i++) {
      const t = ix.times[i] + offset;
      if (t < start || t > start + dur) continue;
      const stack = stackOf(ix, ix.samples[i]);
      const w = dt(i);
      const top = label(stack[0]);
      self.set(top, (self.get(top) ?? 0) + w);
      for (const l of new Set(stack.map(label))) total.set(l, (total.get(l) ?? 0) + w);
    }
    const fmt = (m) =>
      [...m]
        .filter(([l]) => l !== '(root)')
        .sort((a, b) => b[1] - a[1])
        .slice(0, TOP)
        .map(([l, ms]) => `      ${ms.toFixed(0).padStart(6)} ms  ${l}`)
        .join('\n');
    console.log(
      `  task at ${start.toFixed(0)} ms, ${dur.toFixed(0)} ms\n    self:\n${fmt(self)}\n    total:\n${fmt(total)}`,
    );
  }
}

async function profiled(page, cdp, title, act) {
  await page.evaluate(() => (window.__longTasks.length = 0));
  await cdp.send('Profiler.start');
  const from = await page.evaluate(() => performance.now());
  await act();
  await page.waitForTimeout(1500);
  const markerStart = await page.evaluate(() => window.__profileMarker(100));
  const { profile } = await cdp.send('Profiler.stop');
  const tasks = (await page.evaluate(() => window.__longTasks)).filter(([s]) => s >= from - 1);
  const ix = indexProfile(profile);
  report(ix, markerOffset(ix, markerStart), tasks, title);
}

try {
  await new Promise((r) => setTimeout(r, 2000));
  const browser = await chromium.launch(LAUNCH);
  const page = await browser.newPage({ viewport: { width: 1100, height: 760 }, reducedMotion: 'reduce' });
  page.setDefaultTimeout(300_000);
  await page.addInitScript(LONGTASK_SCRIPT + MARKER_SCRIPT);
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Profiler.enable');
  await cdp.send('Profiler.setSamplingInterval', { interval: 250 });
  const ready = (id) => page.waitForSelector(`body[data-scene="${id}"][data-ready="true"]`, { state: 'attached' });
  // The profiler stays on across the navigation (same CDP session); long tasks are read from the new document.
  await cdp.send('Profiler.start');
  await page.goto(`${BASE}/?scene=${DROP ? 'flat-2d' : SCENE}`);
  await ready(DROP ? 'flat-2d' : SCENE);
  await page.waitForTimeout(3000);
  {
    const markerStart = await page.evaluate(() => window.__profileMarker(100));
    const { profile } = await cdp.send('Profiler.stop');
    const tasks = await page.evaluate(() => window.__longTasks);
    const ix = indexProfile(profile);
    report(ix, markerOffset(ix, markerStart), tasks, `load of ?scene=${DROP ? 'flat-2d' : SCENE}`);
  }
  if (DROP) {
    await profiled(page, cdp, `drop of ${DROP}`, async () => {
      await page.getByTestId('file-input').setInputFiles(DROP);
      await ready(`file:${basename(DROP)}`);
    });
  }
  if (UI) {
    const setSlider = (v) =>
      page.getByTestId('depth-max').evaluate((el, x) => {
        el.value = String(x);
        el.dispatchEvent(new Event('input', { bubbles: true }));
      }, v);
    await profiled(page, cdp, 'depth slider to 9', () => setSlider(9));
    await profiled(page, cdp, 'leaves-only toggle', () => page.getByTestId('boxes-leaves-only').click());
    await profiled(page, cdp, 'mode switch to build', () => page.getByTestId('mode-build').click());
    await profiled(page, cdp, 'mode switch to ray', () => page.getByTestId('mode-ray').click());
  }
  await browser.close();
} finally {
  server.kill();
}
