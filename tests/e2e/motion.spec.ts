/**
 * The effects framework in the page (src/effects): a still scene fetches no effect code and spawns no effect worker;
 * a moving scene (the breathing bunny) loads its effect, draws frames while playing, none while paused and none
 * while the page is hidden; the refit / rebuild policy decides when rebuilds happen (frames are fixed time steps, so
 * the counts are deterministic: always refit never rebuilds, always rebuild rebuilds every frame, and a low threshold
 * rebuilds more often than a high one). The drifting scene's camera frames its whole cycle: every part's box,
 * from the motion's own positions at every frame, projects inside the view.
 */
import { expect, test, type Page } from '@playwright/test';
import {
  driftApartAt,
  DRIFT_PERIOD_S,
  makeDriftApart,
  sceneTwistBreathe,
  twistBreatheAt,
} from '../../src/effects/motion/deform';
import { DRIFT_PARTS, DRIFT_SEED } from '../../src/effects/motion/motion-sim';
import { FRAME_RATE } from '../../src/effects/types';
import { pointsOutsideView, pushBoxCorners } from './in-view';
import { movingMesh } from '../../src/scenes/moving';
import { meshFromNested } from '../../src/scenes/registry';

/** Effect chunks: the framework's, the motion effect's and the query effects' (collision, culling, nearest). */
const EFFECT_CODE =
  /(runner|effect\.worker|motion-effect|motion-sim|(collision|culling|nearest)-(effect|sim)|query-view|sim-common)-[\w-]+\.js/;

interface EffectSnap {
  playing: boolean;
  inFlight: boolean;
  started: boolean;
  frame: number;
  framesDrawn: number;
  rebuilds: number;
  policy: string;
  error: string | null;
  chartFrames: number;
  threshold: number;
  quality: number;
}

const effect = (page: Page) =>
  page.evaluate(() => (window.__bvhlab!.app() as unknown as { effect: EffectSnap | null }).effect);

/**
 * Waits until the frame asked for before a pause has landed (on a loaded machine the worker may answer late), then
 * until nothing is drawn for half a second; returns the render count.
 */
async function settledRenders(page: Page): Promise<number> {
  await expect.poll(async () => (await effect(page))?.inFlight ?? false, { timeout: 30_000 }).toBe(false);
  // Software WebGL on a loaded machine can take seconds per frame: wait until the frame asked for is drawn.
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.renderPending()), { timeout: 30_000 }).toBe(false);
  let last = -1;
  await expect
    .poll(
      async () => {
        const before = await page.evaluate(() => window.__bvhlab!.renderCount());
        await page.waitForTimeout(500);
        if (await page.evaluate(() => window.__bvhlab!.renderPending())) return -1;
        last = await page.evaluate(() => window.__bvhlab!.renderCount());
        return last - before;
      },
      { timeout: 20_000 },
    )
    .toBe(0);
  return last;
}

async function waitForFrames(page: Page, atLeast: number): Promise<EffectSnap> {
  await expect.poll(async () => (await effect(page))?.frame ?? 0, { timeout: 30_000 }).toBeGreaterThanOrEqual(atLeast);
  return (await effect(page))!;
}

test('the bunny page fetches no effect module and runs no frame loop', async ({ page }) => {
  const urls: string[] = [];
  page.on('request', (r) => urls.push(r.url()));
  await page.goto('./?scene=bunny');
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true');
  await expect(page.getByTestId('mode-motion')).toBeHidden();
  await page.waitForTimeout(500);
  expect(urls.filter((u) => EFFECT_CODE.test(u))).toEqual([]);
  expect(
    page
      .workers()
      .map((w) => w.url())
      .filter((u) => /effect/.test(u)),
  ).toEqual([]);
  // The last frame the load asked for may still be waiting for a slow software GPU: count from when it is drawn.
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.renderPending()), { timeout: 30_000 }).toBe(false);
  const before = await page.evaluate(() => window.__bvhlab!.renderCount());
  await page.waitForTimeout(1000);
  expect(await page.evaluate(() => window.__bvhlab!.renderCount())).toBe(before);
});

test('a moving scene draws frames while playing, none paused, none hidden', async ({ page }) => {
  const urls: string[] = [];
  page.on('request', (r) => urls.push(r.url()));
  await page.goto('./?scene=bunny-breathing');
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true');
  await expect(page.getByTestId('mode-motion')).toBeChecked();
  const first = await waitForFrames(page, 5);
  expect(first.error).toBeNull();
  expect(urls.some((u) => /motion-effect-/.test(u))).toBe(true);
  // Playing: frames keep coming and each is drawn.
  const r0 = await page.evaluate(() => window.__bvhlab!.renderCount());
  await waitForFrames(page, first.frame + 5);
  // The renderer draws in its own worker and reports each frame: its first frames may come after the effect's.
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.renderCount())).toBeGreaterThan(r0);

  // Paused: no frames and no rendering.
  await page.getByTestId('effect-play').click();
  await expect(page.getByTestId('effect-play')).toHaveText('Play');
  const pausedRenders = await settledRenders(page);
  const paused = await effect(page);
  await page.waitForTimeout(1200);
  expect((await effect(page))!.frame).toBe(paused!.frame);
  expect(await page.evaluate(() => window.__bvhlab!.renderCount())).toBe(pausedRenders);

  // Playing again, then the page hidden: the loop stops until it is visible again.
  await page.getByTestId('effect-play').click();
  await waitForFrames(page, paused!.frame + 3);
  await page.evaluate(() => {
    Object.defineProperty(document, 'visibilityState', { configurable: true, get: () => 'hidden' });
    document.dispatchEvent(new Event('visibilitychange'));
  });
  const hiddenRenders = await settledRenders(page);
  const hidden = await effect(page);
  await page.waitForTimeout(1200);
  expect((await effect(page))!.frame).toBe(hidden!.frame);
  expect(await page.evaluate(() => window.__bvhlab!.renderCount())).toBe(hiddenRenders);
  expect((await effect(page))!.playing).toBe(true);
  await page.evaluate(() => {
    Object.defineProperty(document, 'visibilityState', { configurable: true, get: () => 'visible' });
    document.dispatchEvent(new Event('visibilitychange'));
  });
  await waitForFrames(page, hidden!.frame + 3);
});

test('the policy decides when the tree is rebuilt', async ({ page }) => {
  test.setTimeout(240_000);
  await page.goto('./?scene=bunny-breathing');
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true');
  await waitForFrames(page, 1);
  const play = page.getByTestId('effect-play');
  const runFor = async (policy: string, threshold: string | null, frames: number): Promise<number> => {
    if ((await play.textContent()) === 'Pause') await play.click();
    await settledRenders(page);
    await page.getByTestId('motion-policy').selectOption(policy);
    if (threshold !== null) {
      // The slider as a keyboard or pointer would leave it: value set, 'input' fired.
      await page.getByTestId('motion-threshold').evaluate((el, v) => {
        (el as HTMLInputElement).value = v;
        el.dispatchEvent(new Event('input', { bubbles: true }));
      }, threshold);
      expect((await effect(page))!.threshold).toBe(Number(threshold));
    }
    const start = (await effect(page))!;
    await play.click();
    const end = await waitForFrames(page, start.frame + frames);
    await play.click();
    await settledRenders(page);
    const after = (await effect(page))!;
    // Rebuilds per frame over the frames this policy ran for.
    return (after.rebuilds - start.rebuilds) / Math.max(1, after.frame - start.frame) + 0 * end.frame;
  };
  // The slider: at 3 the refitted tree never drifts that far (no rebuild); at 1.01 it soon does.
  expect(await runFor('threshold', '3', 6)).toBe(0);
  expect(await runFor('threshold', '1.01', 8)).toBeGreaterThan(0);
  expect(await runFor('rebuild', null, 3)).toBe(1);
  expect(await runFor('refit', null, 4)).toBe(0);
  const snap = (await effect(page))!;
  expect(snap.chartFrames).toBeGreaterThan(20);
  await expect(page.getByTestId('motion-chart').locator('svg')).toHaveCount(3);
});

test('drift-apart: a link sets the policy and the frame; refitting forever degrades, the threshold rebuilds', async ({
  page,
}) => {
  // A paused link to frame 150 (5 s in): the simulation replays frames 1..150 under the link's policy.
  await page.goto('./?scene=drift-apart&policy=refit&frame=150&play=0');
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true');
  await expect.poll(async () => (await effect(page))?.frame ?? 0, { timeout: 30_000 }).toBe(150);
  const refit = (await effect(page))!;
  expect(refit.playing).toBe(false);
  expect(refit.rebuilds).toBe(0);
  expect(refit.quality).toBeGreaterThan(1.3);
  await expect(page.getByTestId('motion-policy')).toHaveValue('refit');
  // The threshold policy from here: the next frame's refit passes 1.3, so it rebuilds at once; the URL follows.
  await page.getByTestId('motion-policy').selectOption('threshold');
  await expect(page).not.toHaveURL(/policy=/);
  await page.getByTestId('effect-play').click();
  await expect.poll(async () => (await effect(page))!.rebuilds, { timeout: 30_000 }).toBeGreaterThan(0);
  const after = (await effect(page))!;
  expect(after.policy).toBe('threshold');
  expect(after.frame).toBeGreaterThan(150);
});

test('drift-apart: the camera frames the whole cycle; every part stays in view at every frame', async ({ page }) => {
  await page.goto('./?scene=drift-apart&play=0');
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true');
  await expect.poll(async () => (await effect(page))?.started ?? false, { timeout: 30_000 }).toBe(true);
  // The oracle: the motion's own positions at every frame of its 12 s cycle, each part's box from them (Node).
  const mesh = await movingMesh('drift-apart');
  const motion = makeDriftApart(mesh, DRIFT_SEED, DRIFT_PARTS);
  const out = new Float32Array(motion.rest.length);
  const corners: number[][] = [];
  for (let frame = 0; frame <= DRIFT_PERIOD_S * FRAME_RATE; frame++) {
    expect(driftApartAt(motion, frame / FRAME_RATE, out)).toBe(-1);
    const lo = new Float64Array(3 * DRIFT_PARTS).fill(Infinity);
    const hi = new Float64Array(3 * DRIFT_PARTS).fill(-Infinity);
    for (let t = 0; t < motion.clusterOf.length; t++) {
      const c = 3 * motion.clusterOf[t];
      for (let k = 9 * t; k < 9 * t + 9; k++) {
        const a = c + (k % 3);
        lo[a] = Math.min(lo[a], out[k]);
        hi[a] = Math.max(hi[a], out[k]);
      }
    }
    for (let p = 0; p < DRIFT_PARTS; p++) pushBoxCorners(corners, lo, hi, p);
  }
  expect(await pointsOutsideView(page, corners)).toBe(0);
});

test('bunny-breathing: the camera frames the motion; the mesh stays in view at every frame of a minute', async ({
  page,
}) => {
  await page.goto('./?scene=bunny-breathing&play=0');
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true');
  await expect.poll(async () => (await effect(page))?.started ?? false, { timeout: 30_000 }).toBe(true);
  // The oracle: the motion's own positions of the bunny (from the package, in Node) at every frame of a minute (it
  // never repeats exactly), the mesh's box at each. Each box's corners in view put the whole box in view (the view's
  // frustum is convex).
  const bunny = (await import('bunny')) as unknown as { positions: number[][]; cells: number[][] };
  const rest = meshFromNested(bunny.positions, bunny.cells).positions;
  const motion = sceneTwistBreathe(rest);
  const out = new Float32Array(rest.length);
  const corners: number[][] = [];
  for (let frame = 0; frame <= 60 * FRAME_RATE; frame++) {
    expect(twistBreatheAt(motion, frame / FRAME_RATE, out)).toBe(-1);
    const lo = [Infinity, Infinity, Infinity];
    const hi = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < out.length; i++) {
      lo[i % 3] = Math.min(lo[i % 3], out[i]);
      hi[i % 3] = Math.max(hi[i % 3], out[i]);
    }
    pushBoxCorners(corners, lo, hi);
  }
  expect(await pointsOutsideView(page, corners)).toBe(0);
});
