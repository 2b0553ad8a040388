/**
 * The second half's lessons end to end (Chromium, production build); every step's deep link is checked with the
 * others in lessons.spec.ts. Here: the wide-BVH lesson walked by keyboard alone, its predictions answered by
 * keyboard, the revealed depth checked against the app's own stats panel (the page's BVH worker, not the lessons
 * worker that measured it); the overlap of the median split's children shaded in the 2D picture; and the LBVH and
 * refit + rebuild questions judged in the page on the work the page's run counted, the same counts as in Node.
 */
import { expect, test, type Page } from '@playwright/test';
import { stepShown, watchErrors } from './lesson-helpers';
import { LESSONS } from '../../src/lessons/index';
import { factsRequestOf, measuresOf, resolveStep } from '../../src/lessons/engine';
import bunny from 'bunny';
import { measureFacts, TreeCache } from '../../src/lessons/measure';
import { formatFact } from '../../src/lessons/narrate';
import { meshFromNested } from '../../src/scenes/registry';

/**
 * From the lesson's "Leave" link (the last focusable element before the question), presses Tab until the focused
 * element is the right choice of the question (at most `limit` presses).
 */
async function tabToRightChoice(page: Page, limit = 12): Promise<void> {
  await page.getByTestId('lesson-leave').focus();
  for (let i = 0; i < limit; i++) {
    await page.keyboard.press('Tab');
    const right = await page.evaluate(() => {
      const a = document.activeElement as HTMLElement | null;
      return !!a && /^lesson-choice-/.test(a.dataset.testid ?? '') && a.dataset.correct === 'true';
    });
    if (right) return;
  }
  throw new Error('no right choice reached by Tab');
}

test('the wide-BVH lesson walked by keyboard alone, predictions answered by keyboard', async ({ page }) => {
  const errors = watchErrors(page);
  const lesson = LESSONS.find((l) => l.id === 'wide-bvh')!;
  await page.goto(`./?lesson=${lesson.id}&step=0`);
  await stepShown(page, lesson.id, 0, 'bunny');
  const narration = page.getByTestId('lesson-narration');
  for (let n = 0; n < lesson.steps.length; n++) {
    if (n > 0) {
      await page.locator('body').click({ position: { x: 2, y: 2 } }); // the page itself, not a control
      await page.keyboard.press('n');
      await stepShown(page, lesson.id, n, resolveStep(lesson, n).scene);
    }
    await expect(page.getByTestId('lesson-step-title')).toContainText(lesson.steps[n].title);
    expect(await narration.textContent()).not.toMatch(/[{}]|NaN|undefined/);
    if (lesson.steps[n].question) {
      await tabToRightChoice(page);
      await page.keyboard.press('Enter');
      const reveal = page.getByTestId('lesson-reveal');
      await expect(reveal).toHaveAttribute('data-verdict', 'right');
      if (n === 0) {
        // The binary depth the lesson measured is the depth the page's own worker reports for its tree.
        const depth = (await page.getByTestId('stat-maxDepth').textContent())!.trim();
        expect(depth).toMatch(/^\d+$/);
        await expect(reveal).toContainText(`against ${depth}.`);
      }
    }
    // The bars picture is drawn (after the answer when it was held back).
    const drawn = Number(await page.getByTestId('lesson-2d').getAttribute('data-drawn'));
    expect(drawn, `step ${n}: 2D picture`).toBeGreaterThan(3);
  }
  // Back by P.
  await page.locator('body').click({ position: { x: 2, y: 2 } });
  await page.keyboard.press('p');
  await stepShown(page, lesson.id, lesson.steps.length - 2, 'bunny');
  expect(errors).toEqual([]);
});

test("the overlap of the median split's children is shaded; the SAH split has none", async ({ page }) => {
  const lesson = LESSONS.find((l) => l.id === 'pitfalls')!;
  const failing = lesson.steps.findIndex((s) => s.title === 'Overlapping siblings');
  await page.goto(`./?lesson=pitfalls&step=${failing}`);
  await stepShown(page, 'pitfalls', failing, 'overlap-bars');
  await expect(page.getByTestId('lesson-overlap')).toHaveCount(1);
  await page.getByTestId('lesson-next').click();
  await stepShown(page, 'pitfalls', failing + 1, 'overlap-bars');
  await expect(page.getByTestId('lesson-narration')).toContainText('share 0.0% of it');
  await expect(page.getByTestId('lesson-overlap')).toHaveCount(0);
});

test('refitting forever: the quality the lesson measured is the one the moving scene shows', async ({ page }) => {
  const lesson = LESSONS.find((l) => l.id === 'pitfalls')!;
  const n = lesson.steps.findIndex((s) => s.title === 'Refitting forever');
  await page.goto(`./?lesson=pitfalls&step=${n}`);
  await stepShown(page, 'pitfalls', n, 'drift-apart');
  // The page's effect worker replayed the frames under "always refit" and drew frame 150, paused.
  const effect = () => page.evaluate(() => (window.__bvhlab!.app() as { effect?: Record<string, unknown> }).effect);
  await expect.poll(async () => (await effect())?.frame, { timeout: 60_000 }).toBe(150);
  const snap = (await effect())!;
  expect(snap.policy).toBe('refit');
  expect(snap.playing).toBe(false);
  // Answer, then read the revealed quality ratio: the same to two decimals as the effect's own.
  const right = page.locator('[data-testid^="lesson-choice-"][data-correct="true"]');
  await right.click();
  await expect(page.getByTestId('lesson-reveal')).toContainText(
    `quality ratio (SAH cost against the last build) is ${(snap.quality as number).toFixed(2)}`,
  );
});

for (const [id, title, facts] of [
  ['lbvh', 'Build time: LBVH against binned SAH', ['lbvhBuildWork', 'binnedBuildWork']],
  ['refit-rebuild', 'Refit: same tree, new boxes', ['motionRefitWork', 'motionRebuildWork']],
] as const) {
  test(`${id}: "how much faster" judged on the work the page counted, the counts Node makes`, async ({ page }) => {
    const errors = watchErrors(page);
    const lesson = LESSONS.find((l) => l.id === id)!;
    const n = lesson.steps.findIndex((s) => s.title === title);
    const s = resolveStep(lesson, n);
    // The step's scene is the npm bunny (bunny, bunny-breathing): its facts measured here as the lessons worker does.
    const b = bunny as unknown as { positions: number[][]; cells: number[][] };
    const f = measureFacts(
      new TreeCache(meshFromNested(b.positions, b.cells)),
      factsRequestOf(s, measuresOf(lesson.steps[n])),
    );
    await page.goto(`./?lesson=${id}&step=${n}`);
    await stepShown(page, id, n, s.scene);
    const right = page.locator('[data-testid^="lesson-choice-"][data-correct="true"]');
    await expect(right).toHaveCount(1);
    await right.click();
    const reveal = page.getByTestId('lesson-reveal');
    // Counts are the same on every run: the page's equal Node's, digit for digit, and the timings are beside them.
    for (const k of facts) await expect(reveal).toContainText(formatFact(f[k]!, undefined));
    await expect(reveal).toContainText(/Timed as context.* ms \(median/);
    expect(errors).toEqual([]);
  });
}
