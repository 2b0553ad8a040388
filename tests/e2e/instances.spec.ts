/**
 * The instance scene (instances-tumble): 1,000 tumbling instances drawn as instanced meshes, only the TLAS rebuilt per
 * frame in the effect worker, with the one-off flat BVH figure beside it; a ray cast through the moving scene pauses
 * it and its recorded steps play in the player, stepping from the TLAS into an instance's BLAS (the step names the
 * instance and its transform); the heatmap of the moving scene; a paused scene draws nothing. A click on the view
 * casts the ray through the clicked pixel (oracle: the closest hit over every world triangle, brute force in Node).
 */
import { expect, test, type Page } from '@playwright/test';
import { FRAME_RATE } from '../../src/effects/types';
import { pointsOutsideView, pushBoxCorners } from './in-view';
import { tumbleAt } from '../../src/effects/instances/tumble';
import {
  tumbleBlasOf,
  tumbleBlases,
  tumbleMeshes,
  tumbleMotion,
  tumbleSceneAt,
} from '../../src/effects/instances/tumble-scene';
import { oracleClosest } from '../unit/instance-helpers';

interface InstSnap {
  playing: boolean;
  inFlight: boolean;
  frame: number;
  error: string | null;
  instances: number;
  tlasMs: number;
  flatMs: number;
  meshesDrawn: number;
  raySteps: number;
  firstEnterStep: number;
  rayHit: { instance: number; prim: number; t: number } | null;
  heatmap: { width: number; height: number; max: number } | null;
}

const effect = (page: Page) =>
  page.evaluate(() => (window.__bvhlab!.app() as unknown as { effect?: InstSnap }).effect ?? null);
const app = (page: Page) =>
  page.evaluate(() => window.__bvhlab!.app() as unknown as { mode: string; cursor: number; length: number });

test('instances: the TLAS is rebuilt per frame; a cast ray steps into a BLAS; the heatmap follows the scene', async ({
  page,
}) => {
  test.setTimeout(180_000);
  const urls: string[] = [];
  page.on('request', (r) => urls.push(r.url()));
  await page.goto('./?scene=instances-tumble');
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true');
  await expect(page.getByTestId('mode-instances')).toBeChecked();
  await expect.poll(async () => (await effect(page))?.frame ?? 0, { timeout: 60_000 }).toBeGreaterThanOrEqual(3);
  const s = (await effect(page))!;
  expect(s.error).toBeNull();
  expect(s.instances).toBe(1000);
  expect(s.meshesDrawn).toBe(3);
  expect(s.tlasMs).toBeGreaterThan(0);
  expect(s.flatMs).toBeGreaterThan(0);
  expect(urls.some((u) => /instances-effect-/.test(u))).toBe(true);
  expect(urls.some((u) => /motion-effect-/.test(u))).toBe(false);

  // Cast: the scene pauses on the frame on screen and the ray's steps come to the player. A step asked for before
  // the pause still lands; the ray is recorded once, at the frame on screen after it (never an earlier one: the
  // state's motionFrame is not written while playing, so a pause that took it went back to frame 0).
  const before = (await effect(page))!.frame;
  await page.getByTestId('instances-cast').click();
  await expect.poll(async () => (await effect(page))?.inFlight, { timeout: 30_000 }).toBe(false);
  const cast = (await effect(page))!;
  expect(cast.playing).toBe(false);
  expect(cast.raySteps).toBeGreaterThan(0);
  expect(cast.frame).toBeGreaterThanOrEqual(before);
  expect(await page.evaluate(() => window.__bvhlab!.state()!.motionFrame)).toBe(cast.frame);
  expect(cast.rayHit!.instance).toBeGreaterThanOrEqual(0);
  await expect.poll(async () => (await app(page)).length, { timeout: 30_000 }).toBe(cast.raySteps);
  // The step where the walk enters its first instance: the narration names the instance and its transform.
  const enter = cast.firstEnterStep;
  expect(enter).toBeGreaterThan(0);
  const scrub = async (k: number) =>
    page.getByTestId('player-scrubber').evaluate((el, v) => {
      (el as HTMLInputElement).value = String(v);
      el.dispatchEvent(new Event('input', { bubbles: true }));
    }, k);
  // The cast plays its steps: the first scrub pauses the player (which puts the scrubber back at its cursor), the
  // second seeks.
  await scrub(enter - 1);
  await scrub(enter - 1);
  const narration = page.getByTestId('narration');
  await expect(narration).toHaveText(/^TLAS /);
  await page.getByTestId('player-forward').click();
  await expect(narration).toHaveText(/^enters instance \d+ .*transform \[/);
  // The next step is inside that instance's BLAS.
  await page.getByTestId('player-forward').click();
  await expect(narration).toHaveText(/^BLAS /);
  await expect(page.getByTestId('player-scrubber')).toHaveAttribute('aria-valuetext', /^step \d+ of \d+: BLAS /);
  expect((await app(page)).cursor).toBe(enter + 1);
  // Paused: the frame number stays.
  const paused = (await effect(page))!.frame;
  await page.waitForTimeout(1000);
  expect((await effect(page))!.frame).toBe(paused);

  // The heatmap of the frame on screen (paused: drawn once for the camera), then it follows the motion.
  await page.getByTestId('instances-heatmap').check();
  await expect.poll(async () => (await effect(page))?.heatmap?.max ?? 0, { timeout: 30_000 }).toBeGreaterThan(1);
  await page.getByTestId('effect-play').click();
  await expect.poll(async () => (await effect(page))!.frame, { timeout: 30_000 }).toBeGreaterThan(paused + 2);
  expect((await effect(page))!.heatmap).not.toBeNull();
});

test('instances: a click on the view casts the ray through that pixel; its hit is the closest over every world triangle', async ({
  page,
}) => {
  test.setTimeout(180_000);
  await page.goto('./?scene=instances-tumble');
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true');
  await expect(page.getByTestId('mode-instances')).toBeChecked();
  await expect.poll(async () => (await effect(page))?.frame ?? 0, { timeout: 60_000 }).toBeGreaterThanOrEqual(3);
  // Pause, and wait for the frame on screen to be the state's.
  await page.getByTestId('effect-play').click();
  await expect.poll(async () => (await effect(page))?.playing).toBe(false);
  await expect.poll(async () => (await effect(page))?.inFlight).toBe(false);
  const frame = (await effect(page))!.frame;
  expect(await page.evaluate(() => window.__bvhlab!.state()!.motionFrame)).toBe(frame);
  expect((await effect(page))!.raySteps).toBe(0);
  // The stats name what the TLAS on screen counts: its 1,000 instances, not triangles.
  const count = page.getByTestId('stat-triangles');
  await expect(count).toHaveText('1,000');
  await expect(page.getByTestId('stats').locator('dt', { hasText: /\(n\)$/ })).toHaveText('Instances (n)');

  // The oracle's scene at that frame (the scene's own definition, built in Node): click the instance whose centre
  // is drawn nearest the middle of the view.
  const { scene, transforms } = tumbleSceneAt(tumbleBlases(await tumbleMeshes()), frame / FRAME_RATE);
  const centres = Array.from({ length: scene.count }, (_, i) => [
    transforms[12 * i + 3],
    transforms[12 * i + 7],
    transforms[12 * i + 11],
  ]);
  const canvas = page.getByTestId('view-canvas');
  const box = (await canvas.boundingBox())!;
  const shown = await page.evaluate(
    (cs) => cs.map((c) => window.__bvhlab!.project(c as [number, number, number])),
    centres,
  );
  let pick: [number, number] | null = null;
  for (const p of shown) {
    if (!p || p[0] < 20 || p[1] < 20 || p[0] > box.width - 20 || p[1] > box.height - 20) continue;
    const off = Math.hypot(p[0] - box.width / 2, p[1] - box.height / 2);
    if (!pick || off < Math.hypot(pick[0] - box.width / 2, pick[1] - box.height / 2)) pick = [p[0], p[1]];
  }
  expect(pick).not.toBeNull();
  const [px, py] = [Math.round(pick![0]), Math.round(pick![1])];
  await canvas.click({ position: { x: px, y: py } });

  await expect.poll(async () => (await effect(page))?.raySteps ?? 0, { timeout: 30_000 }).toBeGreaterThan(0);
  await expect.poll(async () => (await effect(page))?.inFlight).toBe(false);
  const s = await page.evaluate(() => window.__bvhlab!.state()!);
  expect(s.mode).toBe('instances');
  expect(s.motionFrame).toBe(frame);
  const ray = s.ray!;
  // The ray goes through the clicked pixel: a point along it is drawn there (half a pixel for the click's rounding).
  const along = ray.origin.map((o, k) => o + 5 * ray.direction[k]) as [number, number, number];
  const at = (await page.evaluate((p) => window.__bvhlab!.project(p), along))!;
  expect(Math.hypot(at[0] - px, at[1] - py)).toBeLessThan(1);
  // Its recorded hit is the brute-force closest hit over the flattened world triangles.
  const want = oracleClosest(scene, {
    ox: ray.origin[0],
    oy: ray.origin[1],
    oz: ray.origin[2],
    dx: ray.direction[0],
    dy: ray.direction[1],
    dz: ray.direction[2],
    tMin: 0,
    tMax: Infinity,
  });
  expect(want.instance).toBeGreaterThanOrEqual(0);
  expect(want.ambiguous).toBe(false);
  const hit = (await effect(page))!.rayHit!;
  expect(hit.instance).toBe(want.instance);
  expect(hit.prim).toBe(want.prim);
  expect(Math.abs(hit.t - want.t)).toBeLessThan(1e-5 * want.t);
  await expect(page.getByTestId('instances-ray')).toContainText(`instance ${want.instance}`);
});

test('instances: the camera frames the tumble; every instance stays in view at every sampled time of two minutes', async ({
  page,
}) => {
  test.setTimeout(180_000);
  await page.goto('./?scene=instances-tumble&play=0');
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true');
  await expect.poll(async () => (await effect(page))?.frame ?? -1, { timeout: 60_000 }).toBeGreaterThanOrEqual(0);
  // The oracle: the motion's own transforms (Node) every half second for two minutes (the orbits never line up
  // again), each instance's world box from every vertex of its mesh; per instance the box holding all of them. Its
  // corners in view put every one of its boxes in view (the view's frustum is convex).
  const meshes = await tumbleMeshes();
  const motion = tumbleMotion();
  const blasOf = tumbleBlasOf(motion.count);
  const xf = new Float64Array(12 * motion.count);
  const lo = new Float64Array(3 * motion.count).fill(Infinity);
  const hi = new Float64Array(3 * motion.count).fill(-Infinity);
  for (let t = 0; t <= 120; t += 0.5) {
    tumbleAt(motion, t, xf);
    for (let i = 0; i < motion.count; i++) {
      const p = meshes[blasOf[i]].positions;
      for (let v = 0; v < p.length; v += 3) {
        for (let a = 0; a < 3; a++) {
          const o = 12 * i + 4 * a;
          const x = xf[o] * p[v] + xf[o + 1] * p[v + 1] + xf[o + 2] * p[v + 2] + xf[o + 3];
          lo[3 * i + a] = Math.min(lo[3 * i + a], x);
          hi[3 * i + a] = Math.max(hi[3 * i + a], x);
        }
      }
    }
  }
  const corners: number[][] = [];
  for (let i = 0; i < motion.count; i++) pushBoxCorners(corners, lo, hi, i);
  expect(await pointsOutsideView(page, corners)).toBe(0);
});
