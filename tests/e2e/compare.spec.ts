/**
 * The comparison mode end to end on the bunny (production build, Chromium): the quick preset runs to the end with
 * the progress bar moving; the table, the Pareto chart, the total-time chart and the tables behind the charts show
 * every configuration; the JSON export parses and matches the table, the CSV starts with the fields;
 * clicking a chart point opens that tree in the ray mode; while a comparison runs the page answers input (a mode
 * switch and a click on the player); cancel is acknowledged by the worker (it stops at its next checkpoint, within
 * the 1 s limit after which the page would restart it instead). No timings are asserted.
 */
import { readFileSync } from 'node:fs';
import { expect, test, type Page } from '@playwright/test';
import bunny from 'bunny';
import { bruteForceClosestHit } from '../../src/core/query/brute';
import { EXPORT_FIELDS } from '../../src/core/measure/export';
import type { MeasureRow } from '../../src/core/measure/types';
import type { Hit } from '../../src/core/query/traverse';
import type { Mesh, TriangleTest } from '../../src/core/types';

test.use({ reducedMotion: 'reduce' });

/** Configurations of a full comparison with both engines: 8 strategies, 4 more leaf sizes, Moller, the other engine, refit and rebuild. */
const CONFIGS = 16;
const BUILD_CONFIGS = 14;

async function openBunny(page: Page, mode: string) {
  await page.goto(`/?scene=bunny&mode=${mode}`);
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true', { timeout: 60_000 });
}

async function runQuick(page: Page): Promise<number[]> {
  await page.selectOption('[data-testid="compare-preset"]', 'quick');
  await page.click('[data-testid="compare-run"]');
  const seen: number[] = [];
  const root = page.locator('[data-testid="compare"]');
  // Sample the progress bar until the run ends.
  for (let i = 0; i < 2000; i++) {
    const f = await page.locator('[data-testid="compare-progress"]').getAttribute('data-fraction');
    if (f !== null && seen.at(-1) !== Number(f)) seen.push(Number(f));
    if ((await root.getAttribute('data-state')) !== 'running') break;
    await page.waitForTimeout(50);
  }
  await expect(root).toHaveAttribute('data-state', 'done', { timeout: 120_000 });
  return seen;
}

test('the bunny comparison runs to the end; charts, tables and exports show every configuration', async ({ page }) => {
  await openBunny(page, 'compare');
  const seen = await runQuick(page);
  // The bar moved: several distinct fractions strictly between 0 and 1 were shown, in increasing order.
  const inner = seen.filter((f) => f > 0 && f < 1);
  expect(inner.length).toBeGreaterThan(2);
  for (let i = 1; i < seen.length; i++) expect(seen[i]).toBeGreaterThanOrEqual(seen[i - 1]);
  await expect(page.locator('[data-testid="compare-progress"]')).toHaveJSProperty('value', 1);

  const rows = page.locator('[data-testid="compare-row"]');
  await expect(rows).toHaveCount(CONFIGS);
  await expect(page.locator('[data-testid="compare"]')).toHaveAttribute('data-charted', String(CONFIGS));
  await expect(page.locator('[data-testid="compare-pareto"] g[aria-label="dot"] circle')).toHaveCount(BUILD_CONFIGS);
  await expect(page.locator('[data-testid="compare-pareto-table"] tbody tr')).toHaveCount(BUILD_CONFIGS);
  await expect(page.locator('[data-testid="compare-total-table"] tbody tr')).toHaveCount(8);
  await expect(page.locator('[data-testid="compare-claim"]')).toContainText('Measured here');

  const dl = page.waitForEvent('download');
  await page.click('[data-testid="compare-export-json"]');
  const json = JSON.parse(readFileSync((await (await dl).path())!, 'utf8')) as { rows: MeasureRow[]; mesh: string };
  expect(json.mesh).toBe('bunny');
  expect(json.rows).toHaveLength(CONFIGS);
  const ids = await rows.evaluateAll((trs) => trs.map((tr) => (tr as HTMLElement).dataset.id));
  expect(json.rows.map((r) => r.id)).toEqual(ids);
  for (const [i, r] of json.rows.entries()) {
    for (const f of EXPORT_FIELDS) expect(r, `${r.id} has ${f}`).toHaveProperty(f);
    const cells = await rows.nth(i).locator('th, td').allTextContents();
    expect(cells[0]).toContain(r.label);
    expect(cells[4]).toBe(r.sahCost.toLocaleString('en-US', { minimumFractionDigits: 2, maximumFractionDigits: 2 }));
    expect(cells[5]).toBe(r.nodes.toLocaleString('en-US'));
    expect(cells[6]).toBe(r.bytes.toLocaleString('en-US'));
    await expect(page.locator('[data-testid="compare-pareto-table"]')).toContainText(
      r.kind === 'build' ? r.label : 'Configuration',
    );
  }
  const engineRow = json.rows.find((r) => r.knobs.includes('engine'))!;
  expect(engineRow.answersMatch).toBe(true);
  const dl2 = page.waitForEvent('download');
  await page.click('[data-testid="compare-export-csv"]');
  const csv = readFileSync((await (await dl2).path())!, 'utf8')
    .trim()
    .split('\n');
  expect(csv[0].split(',').slice(0, EXPORT_FIELDS.length)).toEqual([...EXPORT_FIELDS]);
  expect(csv).toHaveLength(1 + CONFIGS);

  // Clicking a point opens its tree in the ray mode: take the point farthest from its neighbours (no overlap).
  const circles = page.locator('[data-testid="compare-pareto"] g[aria-label="dot"] circle');
  const pick = await circles.evaluateAll((cs) => {
    const p = cs.map((c) => c.getBoundingClientRect()).map((r) => [r.x + r.width / 2, r.y + r.height / 2]);
    let best = 0;
    let bestD = -1;
    p.forEach((a, i) => {
      const d = Math.min(...p.filter((_, j) => j !== i).map((b) => Math.hypot(a[0] - b[0], a[1] - b[1])));
      if (d > bestD) [best, bestD] = [i, d];
    });
    return best;
  });
  const expected = json.rows.filter((r) => r.kind === 'build')[pick];
  await circles.nth(pick).click();
  await expect
    .poll(() =>
      page.evaluate(() => {
        const s = window.__bvhlab!.state()!;
        return { mode: s.mode, strategy: s.strategy, leafSize: s.leafSize, triangle: s.triangle };
      }),
    )
    .toEqual({ mode: 'ray', strategy: expected.strategy, leafSize: expected.leafSize, triangle: expected.triangle });
  if (expected.bins !== null) expect(await page.evaluate(() => window.__bvhlab!.state()!.bins)).toBe(expected.bins);
  await expect.poll(() => page.evaluate(() => window.__bvhlab?.app()?.mode)).toBe('ray');
  // The tree on screen is that configuration's: its node count is the measured one.
  await expect(page.locator('[data-testid="stat-nodes"]')).toHaveText(expected.nodes.toLocaleString('en-US'), {
    timeout: 60_000,
  });

  // "Show me a leak": back in the comparison (same mesh: the rows stayed), the Moller row's button casts its leak
  // ray in the ray mode with the Moller test, and the page shows the miss. Oracle: the TS core in Node, brute force
  // over every bunny triangle (no tree): Moller misses the ray, watertight hits it where it was aimed (t = 1).
  const moller = json.rows.find((r) => r.triangle === 'moller' && r.leakExample)!;
  expect(moller.leaksPerMillion).toBeGreaterThan(0);
  const leak = moller.leakExample!;
  const mesh = bunnyMesh();
  const oracle = (triangle: TriangleTest) => {
    const hit: Hit = { t: 0, prim: -1, u: 0, v: 0 };
    const [ox, oy, oz] = leak.origin;
    const [dx, dy, dz] = leak.direction;
    bruteForceClosestHit(mesh, { ox, oy, oz, dx, dy, dz, tMin: 0, tMax: Infinity }, hit, triangle);
    return hit;
  };
  expect(oracle('moller').prim).toBe(-1);
  const sure = oracle('watertight');
  expect(sure.prim).toBeGreaterThanOrEqual(0);
  expect(Math.abs(sure.t - 1)).toBeLessThan(1e-4);
  await page.click('[data-testid="mode-compare"]');
  await expect(page.locator('[data-testid="compare-row"]')).toHaveCount(CONFIGS);
  await page.locator(`[data-testid="compare-row"][data-id="${moller.id}"] [data-testid="compare-show-leak"]`).click();
  await expect
    .poll(() =>
      page.evaluate(() => {
        const s = window.__bvhlab!.state()!;
        return { mode: s.mode, triangle: s.triangle, ray: s.ray };
      }),
    )
    .toEqual({ mode: 'ray', triangle: 'moller', ray: leak });
  await expect(page.locator('[data-testid="ray-agreement"]')).toContainText('the ray hits nothing', {
    timeout: 60_000,
  });
});

/** The bunny as the page loads it (the `bunny` package's vertices and faces, as f32). */
function bunnyMesh(): Mesh {
  const b = bunny as { positions: number[][]; cells: number[][] };
  return { positions: new Float32Array(b.positions.flat()), indices: new Uint32Array(b.cells.flat()) };
}

test('a dropped file gets the whole comparison; a moving scene says why the mode is not offered', async ({ page }) => {
  // A closed, subdivided octahedron as OBJ: 128 triangles with shared edges (leak rays have something to aim at).
  const obj = octahedronObj(2);
  await page.goto('/?scene=flat-2d');
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true', { timeout: 60_000 });
  await page
    .getByTestId('file-input')
    .setInputFiles({ name: 'gem.obj', mimeType: 'text/plain', buffer: Buffer.from(obj.text) });
  await expect(page.locator('body')).toHaveAttribute('data-scene', 'file:gem.obj', { timeout: 60_000 });
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true');
  await page.click('[data-testid="mode-compare"]');
  await page.selectOption('[data-testid="compare-preset"]', 'quick');
  await page.click('[data-testid="compare-run"]');
  await expect(page.locator('[data-testid="compare"]')).toHaveAttribute('data-state', 'done', { timeout: 120_000 });
  await expect(page.locator('[data-testid="compare-row"]')).toHaveCount(CONFIGS);
  await expect(page.locator('[data-testid="compare-status"]')).toContainText(`Measured ${CONFIGS} configurations`);
  const dl = page.waitForEvent('download');
  await page.click('[data-testid="compare-export-json"]');
  const json = JSON.parse(readFileSync((await (await dl).path())!, 'utf8')) as {
    mesh: string;
    summary: { triangles: number };
    rows: MeasureRow[];
  };
  expect(json.mesh).toBe('file:gem.obj');
  expect(json.summary.triangles).toBe(obj.triangles);
  const watertight = json.rows.find((r) => r.knobs.includes('triangle') && r.triangle === 'watertight')!;
  expect(watertight.leakRays).toBeGreaterThan(0);
  expect(watertight.leaksPerMillion).toBe(0);

  // The breathing bunny moves: the mode is not offered, the page says why and links the bunny at rest.
  await page.goto('/?scene=bunny-breathing&mode=compare');
  const why = page.getByTestId('modes-unavailable');
  await expect(why).toContainText('Compare knobs is not offered here: this scene moves', { timeout: 60_000 });
  await expect(why.locator('a')).toHaveAttribute('href', '?scene=bunny&mode=compare');
  await expect(page.getByTestId('mode-compare')).toBeHidden();
});

/** An octahedron with every face split `levels` times into four: 8 * 4^levels triangles, closed, shared vertices. */
function octahedronObj(levels: number): { text: string; triangles: number } {
  const verts: number[][] = [];
  const index = new Map<string, number>();
  const vid = (p: number[]) => {
    const k = p.join(',');
    if (!index.has(k)) {
      index.set(k, verts.length);
      verts.push(p);
    }
    return index.get(k)! + 1;
  };
  const mid = (a: number[], b: number[]) => a.map((x, i) => (x + b[i]) / 2);
  let faces: number[][][] = [];
  for (const sx of [1, -1])
    for (const sy of [1, -1])
      for (const sz of [1, -1]) {
        const f = [
          [sx, 0, 0],
          [0, sy, 0],
          [0, 0, sz],
        ];
        faces.push(sx * sy * sz > 0 ? f : [f[0], f[2], f[1]]);
      }
  for (let l = 0; l < levels; l++)
    faces = faces.flatMap(([a, b, c]) => {
      const ab = mid(a, b),
        bc = mid(b, c),
        ca = mid(c, a);
      return [
        [a, ab, ca],
        [ab, b, bc],
        [ca, bc, c],
        [ab, bc, ca],
      ];
    });
  const lines = faces.map((f) => `f ${f.map(vid).join(' ')}`);
  return { text: [...verts.map((v) => `v ${v.join(' ')}`), ...lines].join('\n') + '\n', triangles: faces.length };
}

test('while the comparison runs the page answers input; cancel is acknowledged by the worker', async ({ page }) => {
  await openBunny(page, 'ray');
  await page.click('[data-testid="ray-cast"]');
  await expect.poll(() => page.evaluate(() => window.__bvhlab?.app()?.recorded)).toBe(true);
  await page.click('[data-testid="mode-compare"]');
  await page.click('[data-testid="compare-run"]');
  await expect(page.locator('[data-testid="compare-row"]').first()).toBeVisible({ timeout: 60_000 });
  await expect(page.locator('[data-testid="compare"]')).toHaveAttribute('data-state', 'running');
  // Input while it runs, in one task (so the run cannot end in between): to the ray mode, one step forward with the
  // player, back to the comparison, cancel.
  const during = await page.evaluate(() => {
    const q = (id: string) => document.querySelector<HTMLElement>(`[data-testid="${id}"]`)!;
    const running = q('compare').dataset.state === 'running';
    q('mode-ray').click();
    const before = window.__bvhlab!.app()!.cursor;
    q('player-forward').click();
    const after = window.__bvhlab!.app()!.cursor;
    q('mode-compare').click();
    q('compare-cancel').click();
    return { running, before, after };
  });
  expect(during.running).toBe(true);
  expect(during.after).toBe(during.before + 1);
  await expect(page.locator('[data-testid="compare"]')).toHaveAttribute('data-stopped', 'acknowledged');
  await expect(page.locator('[data-testid="compare"]')).toHaveAttribute('data-state', 'stopped');
  const count = await page.locator('[data-testid="compare-row"]').count();
  expect(count).toBeLessThan(CONFIGS);
  await expect(page.locator('[data-testid="compare-status"]')).toContainText(`Stopped after ${count}`);
  // The worker is free again: the ray mode records a new ray.
  await page.click('[data-testid="mode-ray"]');
  await page.click('[data-testid="ray-reset"]');
  await expect.poll(() => page.evaluate(() => window.__bvhlab?.app()?.recorded)).toBe(true);
  await expect(page.locator('[data-testid="compare-row"]')).toHaveCount(count);
});
