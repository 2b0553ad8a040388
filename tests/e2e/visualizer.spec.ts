/**
 * The visualizer end to end, in Chromium against the production build: a ray placed with the numeric inputs is
 * recorded by the worker and stepped through with the player; every step's readouts, every prune and the final hit
 * are checked against the core run here in Node on the same mesh, tree and ray, and that replay against oracles
 * of its own (brute force for the closest hit, a slab test written in the spec for every box tested or pruned).
 * Also: stepping back, scrubbing, the tree view's hover link to the 3D view, the heatmap and its legend (its totals checked against the core for
 * the same camera rays), render-on-demand, and a few golden screenshots of the view.
 *
 * Runs with prefers-reduced-motion: reduce, so nothing autoplays and every frame is the result of a step we asked for.
 */
import { expect, test, type Page } from '@playwright/test';
import bunny from 'bunny';
import { bruteForceClosestHit, buildBVH, type BVH, type Mesh } from '../../src/core/index';
import type { TraversalRecorder } from '../../src/core/record/recorder';
import { recordTraversal } from '../../src/core/record/traverse';
import { computeHeatmap, type HeatmapRequest } from '../../src/core/heatmap';
import { BACKGROUND, CLOSEST_HIT_COLOR } from '../../src/view/palette';

test.use({ reducedMotion: 'reduce' });

const RAY = { ox: -8, oy: 1, oz: 6, dx: 0.8, dy: 0, dz: -0.6 };

interface Expected {
  events: number;
  /** Box tests after each event (index = event). */
  boxTestsAfter: number[];
  triangleTestsAfter: number[];
  prunes: { node: number; reason: number; skipped: number; at: number }[];
  boxTests: number;
  triangleTests: number;
  hit: { prim: number; t: number };
  /** Every box test of the recorded traversal: node, and whether the traversal found the ray in the box. */
  boxResults: { node: number; hit: boolean }[];
}

let cachedMesh: { mesh: Mesh; bvh: BVH } | null = null;
/** The bunny scene's mesh and tree, built in Node exactly as the worker builds it (median split, 4 per leaf). */
function bunnyTree(): { mesh: Mesh; bvh: BVH } {
  if (cachedMesh) return cachedMesh;
  const b = bunny as unknown as { positions: number[][]; cells: number[][] };
  const mesh: Mesh = { positions: new Float32Array(b.positions.flat()), indices: new Uint32Array(b.cells.flat()) };
  cachedMesh = { mesh, bvh: buildBVH(mesh, { strategy: 'median', maxLeafSize: 4 }) };
  return cachedMesh;
}

function expectedTraversal(): Expected {
  const { mesh, bvh } = bunnyTree();
  let events = 0;
  let box = 0;
  let tri = 0;
  const boxTestsAfter: number[] = [];
  const triangleTestsAfter: number[] = [];
  const prunes: Expected['prunes'] = [];
  const step = () => {
    boxTestsAfter.push(box);
    triangleTestsAfter.push(tri);
    events++;
  };
  const boxResults: Expected['boxResults'] = [];
  const rec: TraversalRecorder = {
    boxTested: (node, _parent, hit) => {
      boxResults.push({ node, hit });
      box++;
      step();
    },
    childOrder: step,
    pushed: step,
    popped: step,
    pruned: (node, reason, skipped) => {
      prunes.push({ node, reason, skipped, at: events });
      step();
    },
    nodeEntered: step,
    leafEntered: step,
    triangleTested: () => {
      tri++;
      step();
    },
    closestHitImproved: step,
    done: step,
  };
  const hit = { t: Infinity, prim: -1, u: 0, v: 0 };
  recordTraversal(bvh, mesh, { ...RAY, tMin: 0, tMax: Infinity }, hit, rec);
  return { events, boxTestsAfter, triangleTestsAfter, prunes, boxTests: box, triangleTests: tri, hit, boxResults };
}

/**
 * Where the ray enters a node's box (Infinity if it misses it), the box grown (grow > 0) or shrunk (grow < 0) by |grow| of its size plus magnitude:
 * the slab test written out here in f64, independent of the core's (its padding lies well within 2^-20).
 */
function entryT(f32: Float32Array, node: number, grow: number): number {
  const o = [RAY.ox, RAY.oy, RAY.oz];
  const d = [RAY.dx, RAY.dy, RAY.dz];
  let t0 = 0;
  let t1 = Infinity;
  for (let k = 0; k < 3; k++) {
    const lo0 = f32[node * 8 + k];
    const hi0 = f32[node * 8 + 3 + k];
    const pad = grow * (hi0 - lo0 + Math.abs(lo0) + Math.abs(hi0));
    const lo = lo0 - pad;
    const hi = hi0 + pad;
    if (d[k] === 0) {
      if (o[k] < lo || o[k] > hi) return Infinity;
      continue;
    }
    const a = (lo - o[k]) / d[k];
    const b = (hi - o[k]) / d[k];
    t0 = Math.max(t0, Math.min(a, b));
    t1 = Math.min(t1, Math.max(a, b));
  }
  return t0 <= t1 ? t0 : Infinity;
}
const pierces = (f32: Float32Array, node: number, grow: number) => entryT(f32, node, grow) < Infinity;

async function open(page: Page) {
  const errors: string[] = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(m.text());
  });
  await page.goto('./');
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true');
  return errors;
}

/** Types the ray into the numeric inputs (the non-pointer way) and casts it. */
async function castRay(page: Page) {
  await page.locator('details.ray-exact summary').click();
  for (const [k, v] of Object.entries(RAY)) await page.getByTestId(`ray-${k}`).fill(String(v));
  await page.getByTestId('ray-apply').click();
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.recorded)).toBe(true);
}

const count = (text: string | null) => Number((text ?? '').split(' of ')[0].replace(/,/g, ''));

/** Pixels near canvas point (x, y) (CSS px, device scale 1) within `tol` of an RGB colour. */
async function pixelsNear(page: Page, x: number, y: number, radius: number, color: number, tol = 40) {
  return page.evaluate(
    async ({ x, y, radius, color, tol }) => {
      const { width, height, data } = await window.__bvhlab!.readPixels();
      const c = [(color >> 16) & 255, (color >> 8) & 255, color & 255];
      let n = 0;
      for (let py = Math.max(0, Math.floor(y - radius)); py <= Math.min(height - 1, y + radius); py++) {
        for (let px = Math.max(0, Math.floor(x - radius)); px <= Math.min(width - 1, x + radius); px++) {
          const k = ((height - 1 - py) * width + px) * 4;
          if (
            Math.abs(data[k] - c[0]) < tol &&
            Math.abs(data[k + 1] - c[1]) < tol &&
            Math.abs(data[k + 2] - c[2]) < tol
          )
            n++;
        }
      }
      return n;
    },
    { x, y, radius, color, tol },
  );
}

test('a ray typed into the inputs is traversed step by step exactly as the core does it', async ({ page }) => {
  const exp = expectedTraversal();
  // The replay is judged by oracles of its own: brute force over every triangle finds the same closest hit, and
  // each box test agrees with a slab test written here (a box the ray surely crosses is a hit, one it surely
  // misses is a miss; every box the ray crosses before the hit is tested unless an ancestor was pruned).
  const { mesh, bvh } = bunnyTree();
  const brute = { t: Infinity, prim: -1, u: 0, v: 0 };
  bruteForceClosestHit(mesh, { ...RAY, tMin: 0, tMax: Infinity }, brute);
  expect(exp.hit.prim).toBe(brute.prim);
  expect(exp.hit.t).toBe(brute.t);
  for (const b of exp.boxResults) {
    if (pierces(bvh.f32, b.node, -(2 ** -20))) expect(b.hit, `box of node ${b.node} is crossed`).toBe(true);
    if (!pierces(bvh.f32, b.node, 2 ** -20)) expect(b.hit, `box of node ${b.node} is missed`).toBe(false);
  }
  // A box entered before the closest hit has all its ancestors entered before it too, so none can be pruned
  // as beyond the hit: the traversal must have tested it.
  const tested = new Set(exp.boxResults.map((b) => b.node));
  let before = 0;
  for (let node = 0; node < bvh.nodeCount; node++) {
    if (entryT(bvh.f32, node, -(2 ** -20)) >= brute.t * (1 - 2 ** -20)) continue;
    before++;
    expect(tested.has(node), `node ${node} is entered before the hit but was never tested`).toBe(true);
  }
  expect(before).toBeGreaterThan(3);
  const missedPrunes = exp.prunes.filter((p) => p.reason === 0).map((p) => p.node);
  for (const node of missedPrunes) expect(pierces(bvh.f32, node, 2 ** -20), `pruned node ${node}`).toBe(false);
  expect(exp.prunes.some((p) => p.reason === 0)).toBe(true);
  expect(exp.prunes.some((p) => p.reason === 1)).toBe(true);
  const errors = await open(page);
  await castRay(page);
  const n = exp.events;
  await expect(page.getByTestId('player-step')).toHaveText(`Step 0 / ${n}`);
  expect(await page.evaluate(() => window.__bvhlab!.app()!.playing)).toBe(false);

  // Step forward with the Right key through every event; the readouts follow the core's counters step by step.
  await page.locator('body').click({ position: { x: 5, y: 5 } });
  const seenPrunes: { text: string; skipped: number }[] = [];
  for (let k = 0; k < n; k++) {
    await page.keyboard.press('ArrowRight');
    const r = await page.evaluate(() => ({
      step: document.querySelector('[data-testid=player-step]')!.textContent,
      box: document.querySelector('[data-testid=ray-box-tests]')!.textContent,
      tri: document.querySelector('[data-testid=ray-triangle-tests]')!.textContent,
      narration: document.querySelector('[data-testid=narration]')!.textContent!,
      labels: [...document.querySelectorAll('.view-label')].map((e) => e.textContent!),
    }));
    expect(r.step).toBe(`Step ${k + 1} / ${n}`);
    expect(count(r.box), `box tests after step ${k}`).toBe(exp.boxTestsAfter[k]);
    expect(count(r.tri), `triangle tests after step ${k}`).toBe(exp.triangleTestsAfter[k]);
    const prune = exp.prunes.find((p) => p.at === k);
    if (prune) {
      expect(r.narration).toContain(`Skip node ${prune.node}`);
      const label = r.labels.find((l) => l.startsWith('pruned:'));
      expect(label).toBe(
        `pruned: ${prune.skipped.toLocaleString('en-US')} triangle${prune.skipped === 1 ? '' : 's'} skipped (${
          prune.reason === 0 ? 'missed' : 'beyond closest hit'
        })`,
      );
      seenPrunes.push({ text: r.narration, skipped: prune.skipped });
    } else {
      expect(r.narration.startsWith('Skip node')).toBe(false);
    }
  }
  expect(seenPrunes.length).toBe(exp.prunes.length);

  // The end: totals, the closest hit, and the hit marker drawn where the core says the ray hits.
  await expect(page.getByTestId('ray-box-tests')).toHaveText(`${exp.boxTests} of ${exp.boxTests}`);
  await expect(page.getByTestId('ray-triangle-tests')).toHaveText(`${exp.triangleTests} of ${exp.triangleTests}`);
  await expect(page.getByTestId('ray-hit')).toHaveText(`triangle ${exp.hit.prim}, t = ${exp.hit.t.toFixed(3)}`);
  const skipped = exp.prunes.reduce((s, p) => s + p.skipped, 0);
  await expect(page.getByTestId('ray-skipped')).toHaveText(skipped.toLocaleString('en-US'));
  await expect(page.getByTestId('ray-brute-force')).toHaveText('3,674 triangle tests');
  await expect(page.getByTestId('narration')).toContainText(`closest hit is triangle ${exp.hit.prim}`);
  const p = [RAY.ox + RAY.dx * exp.hit.t, RAY.oy + RAY.dy * exp.hit.t, RAY.oz + RAY.dz * exp.hit.t];
  const at = (await page.evaluate((q) => window.__bvhlab!.project(q as [number, number, number]), p))!;
  expect(await pixelsNear(page, at[0], at[1], 6, CLOSEST_HIT_COLOR)).toBeGreaterThan(8);

  // Stepping back is instant and undoes everything: at the start nothing is tested and there is no hit marker.
  await page.keyboard.press('ArrowLeft');
  await expect(page.getByTestId('player-step')).toHaveText(`Step ${n - 1} / ${n}`);
  await page.keyboard.press('Home');
  await expect(page.getByTestId('player-step')).toHaveText(`Step 0 / ${n}`);
  await expect(page.getByTestId('ray-box-tests')).toHaveText(`0 of ${exp.boxTests}`);
  await expect(page.getByTestId('ray-hit')).toHaveText('none yet');
  expect(await pixelsNear(page, at[0], at[1], 6, CLOSEST_HIT_COLOR)).toBe(0);

  // Space plays and pauses (reduced motion only stops the automatic start).
  await page.keyboard.press('Space');
  expect(await page.evaluate(() => window.__bvhlab!.app()!.playing)).toBe(true);
  await page.keyboard.press('Space');
  expect(await page.evaluate(() => window.__bvhlab!.app()!.playing)).toBe(false);

  // Scrub to the end.
  await page.getByTestId('player-scrubber').fill(String(n - 1));
  await expect(page.getByTestId('player-step')).toHaveText(`Step ${n} / ${n}`);
  await expect(page.getByTestId('ray-box-tests')).toHaveText(`${exp.boxTests} of ${exp.boxTests}`);
  await expect(page.getByTestId('ray-hit')).toHaveText(`triangle ${exp.hit.prim}, t = ${exp.hit.t.toFixed(3)}`);
  expect(errors).toEqual([]);
});

test('a click on the mesh aims the ray there, and dragging the origin keeps it aimed', async ({ page }) => {
  await open(page);
  const canvas = (await page.getByTestId('view-canvas').boundingBox())!;
  // The middle of the view is the bunny's body.
  await page.mouse.click(canvas.x + canvas.width * 0.5, canvas.y + canvas.height * 0.55);
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.recorded)).toBe(true);
  const first = (await page.evaluate(() => window.__bvhlab!.app()!.ray))!;
  await page.keyboard.press('End');
  await expect(page.getByTestId('ray-hit')).toHaveText(/^triangle \d+, t = /);
  const hitText = await page.getByTestId('ray-hit').textContent();

  // Drag the origin handle 60 px down and right: the origin moves, the ray is re-aimed and recorded again.
  const o = (await page.evaluate((r) => window.__bvhlab!.project([r.ox, r.oy, r.oz]), first))!;
  await page.mouse.move(canvas.x + o[0], canvas.y + o[1]);
  await page.mouse.down();
  await page.mouse.move(canvas.x + o[0] + 60, canvas.y + o[1] + 60, { steps: 6 });
  await page.mouse.up();
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.ray!.ox)).not.toBe(first.ox);
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.recorded)).toBe(true);
  const moved = (await page.evaluate(() => window.__bvhlab!.app()!.ray))!;
  expect(Math.hypot(moved.dx, moved.dy, moved.dz)).toBeCloseTo(1, 6);
  await page.keyboard.press('End');
  // Still aimed at the same surface point, so the same triangle is hit, from a new distance.
  const prim = hitText!.split(',')[0];
  await expect(page.getByTestId('ray-hit')).toContainText(prim);
  await expect(page.getByTestId('ray-hit')).not.toHaveText(hitText!);
});

test('without reduced motion a cast ray plays by itself and stops at the end', async ({ browser }) => {
  const context = await browser.newContext({ reducedMotion: 'no-preference' });
  const page = await context.newPage();
  await open(page);
  await page.getByTestId('ray-cast').click();
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.recorded)).toBe(true);
  expect(await page.evaluate(() => window.__bvhlab!.app()!.playing)).toBe(true);
  await page.getByTestId('player-speed').selectOption('256');
  await expect
    .poll(() => page.evaluate(() => window.__bvhlab!.app()!))
    .toMatchObject({ playing: false, cursor: expect.any(Number) });
  const s = (await page.evaluate(() => window.__bvhlab!.app()))!;
  expect(s.cursor).toBe(s.length - 1);
  await context.close();
});

test('hovering a node in the tree view highlights its box in the 3D view', async ({ page }) => {
  await open(page);
  const node = 1;
  const rect = (await page.evaluate((k) => window.__bvhlab!.boxScreenRect(k), node))!;
  const white = () =>
    page.evaluate(async (r) => {
      const { width, height, data } = await window.__bvhlab!.readPixels();
      let n = 0;
      for (let y = Math.max(0, Math.floor(r[1])); y <= Math.min(height - 1, Math.ceil(r[3])); y++) {
        for (let x = Math.max(0, Math.floor(r[0])); x <= Math.min(width - 1, Math.ceil(r[2])); x++) {
          const k = ((height - 1 - y) * width + x) * 4;
          if (data[k] > 245 && data[k + 1] > 245 && data[k + 2] > 245) n++;
        }
      }
      return n;
    }, rect);
  const before = await white();
  await page.locator(`#tree-node-${node}`).hover();
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.hoveredNode)).toBe(node);
  await expect(page.locator(`#tree-node-${node}`)).toHaveClass(/hovered/);
  await expect(page.locator('.view-label', { hasText: `node ${node}` })).toBeVisible();
  expect((await white()) - before).toBeGreaterThan(200);

  // The keyboard reaches the same link: focus the tree, go down to the left child of the root.
  await page.getByTestId('tree-svg').focus();
  await page.keyboard.press('Home');
  await page.keyboard.press('ArrowDown');
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.hoveredNode)).toBe(1);
  await page.keyboard.press('Enter');
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.selectedNode)).toBe(1);
  await expect(page.getByTestId('selection-info')).toContainText('Selected: node 1, depth 1');
});

test('the cost heatmap renders in false colour with a legend, and its totals are the core’s', async ({ page }) => {
  await open(page);
  await page.getByTestId('mode-heatmap').check();
  await expect(page.locator('body')).toHaveAttribute('data-heatmap', 'ready');
  const snap = (await page.evaluate(() => window.__bvhlab!.app()!.heatmap))!;
  await expect(page.getByTestId('heatmap-legend')).toBeVisible();
  expect(Number((await page.getByTestId('heatmap-max').textContent())!.replace(/,/g, ''))).toBe(snap.max);

  // The same camera rays traced by the core in Node give the same per-frame totals.
  const { mesh, bvh } = bunnyTree();
  const req: HeatmapRequest = snap.request;
  const exp = computeHeatmap(bvh, mesh, req);
  const totals = page.getByTestId('heatmap-totals');
  await expect(totals).toContainText(`Box tests${exp.totals.boxTests.toLocaleString('en-US')}`);
  await expect(totals).toContainText(`Triangle tests${exp.totals.triangleTests.toLocaleString('en-US')}`);
  await expect(totals).toContainText(`Brute force${(exp.totals.rays * 3674).toLocaleString('en-US')}`);
  let max = 0;
  for (const c of exp.boxTests) max = Math.max(max, c);
  expect(snap.max).toBe(max);

  // Most pixels over the mesh are now false-coloured (saturated), not the grey mesh or the background.
  const saturated = await page.evaluate(async (bg) => {
    const { width, height, data } = await window.__bvhlab!.readPixels();
    let n = 0;
    for (let k = 0; k < width * height * 4; k += 4) {
      const r = data[k],
        g = data[k + 1],
        b = data[k + 2];
      const isBg = Math.abs(r - ((bg >> 16) & 255)) + Math.abs(g - ((bg >> 8) & 255)) + Math.abs(b - (bg & 255)) < 6;
      if (!isBg && Math.max(r, g, b) - Math.min(r, g, b) > 60) n++;
    }
    return n / (width * height);
  }, BACKGROUND);
  expect(saturated).toBeGreaterThan(0.2);
});

test('a still scene with a ray on screen draws no frames for 2 s', async ({ page }) => {
  await open(page);
  await castRay(page);
  await page.locator('body').click({ position: { x: 5, y: 5 } });
  await page.keyboard.press('ArrowRight');
  await page.keyboard.press('ArrowRight');
  // Let the frames those steps asked for land (software rendering on a busy machine can take a while: a frame
  // asked for can wait a second or more behind the one before), then watch.
  const frames = () => page.evaluate(() => window.__bvhlab!.renderCount());
  await expect
    .poll(async () => {
      const a = await frames();
      await page.waitForTimeout(300);
      const pending = await page.evaluate(() => window.__bvhlab!.renderPending());
      return pending ? -1 : (await frames()) - a;
    })
    .toBe(0);
  const before = await frames();
  await page.waitForTimeout(2000);
  expect(await frames()).toBe(before);
});

test.describe('golden screenshots of the view', () => {
  const shot = { maxDiffPixelRatio: 0.02, animations: 'disabled' as const, caret: 'hide' as const };
  /** The frames asked for are drawn (the renderer runs in its own worker: it reports each frame it drew). */
  const drawn = (page: Page) => expect.poll(() => page.evaluate(() => window.__bvhlab!.renderPending())).toBe(false);

  test('the bunny and its first levels', async ({ page }) => {
    await open(page);
    await drawn(page);
    await expect(page.getByTestId('view')).toHaveScreenshot('view-boxes.png', shot);
  });

  test('a ray at the end of its traversal', async ({ page }) => {
    await open(page);
    await castRay(page);
    await page.locator('body').click({ position: { x: 5, y: 5 } });
    await page.keyboard.press('End');
    await drawn(page);
    await expect(page.getByTestId('view')).toHaveScreenshot('view-ray-end.png', shot);
    await expect(page.getByTestId('tree-svg')).toHaveScreenshot('tree-ray-end.png', shot);
  });

  test('the SAH build a few splits in, with its candidate chart', async ({ page }) => {
    await open(page);
    await page.getByTestId('mode-build').check();
    await page.getByTestId('build-strategy').selectOption('sah-binned');
    await page.getByTestId('build-record').click();
    await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.length)).toBeGreaterThan(0);
    await page.locator('body').click({ position: { x: 5, y: 5 } });
    for (let i = 0; i < 5; i++) await page.keyboard.press('ArrowRight');
    await expect(page.getByTestId('build-chosen')).toBeVisible();
    await drawn(page);
    await expect(page.getByTestId('view')).toHaveScreenshot('view-build-sah.png', shot);
    await expect(page.getByTestId('build-chart')).toHaveScreenshot('chart-build-sah.png', shot);
  });

  test('the cost heatmap', async ({ page }) => {
    await open(page);
    await page.getByTestId('mode-heatmap').check();
    await expect(page.locator('body')).toHaveAttribute('data-heatmap', 'ready');
    await drawn(page);
    await expect(page.getByTestId('view')).toHaveScreenshot('view-heatmap.png', shot);
  });
});
