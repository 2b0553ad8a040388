/**
 * Lesson mode end to end (Chromium, production build):
 *  - every step of every lesson (and the tour) opened by its deep link shows its narration, has the scene it names
 *    drawn in the 3D view (and its 2D picture when it has one), and logs no console error;
 *  - the first screen offers the lessons and the tour; the lesson list links are deep links;
 *  - one lesson walked end to end by keyboard alone;
 *  - a prediction answered wrong, then right, judged against the app's own stats panel (the page's BVH worker,
 *    not the lessons worker that judges the answer);
 *  - a task done by hand (typing a ray in the 2D view) and by "show me";
 *  - the traversal toggles re-record the ray in the 3D view and the player; highlights in the 3D and tree views;
 *  - a task's hint after its timer (the page clock fast-forwarded); read-aloud (a stubbed speechSynthesis);
 *    reduced motion (the tour waits for Play);
 *  - progress resumes after a reload;
 *  - the tour plays to its end in at most 60 s of lesson time (its clock sped up 10x).
 */
import { expect, test } from '@playwright/test';
import { stepShown, watchErrors } from './lesson-helpers';
import { LESSONS, TOUR } from '../../src/lessons/index';
import { resolveStep } from '../../src/lessons/engine';

/**
 * Every step of every lesson by its deep link, one test per lesson. The first step is a fresh page load; the others
 * are read from their link by the page's own URL reader (history.pushState, then popstate: what Back and Forward
 * do), which costs no reload, no new workers and no new scene when the scene stays. Lessons alternate between
 * the full page and the embed page (?embed=1), so both are covered without loading every step twice.
 */
for (const [index, lesson] of [...LESSONS, TOUR].entries()) {
  const embed = index % 2 === 1;
  test(`every step of ${lesson.id} opens by its deep link${embed ? ' in the embed page' : ''}, narrated and drawn, without console errors`, async ({
    page,
  }) => {
    test.setTimeout(60_000 + 20_000 * lesson.steps.length);
    const errors = watchErrors(page);
    const extra = embed ? '&embed=1' : '';
    for (let n = 0; n < lesson.steps.length; n++) {
      const where = `${lesson.id} step ${n}`;
      const link = `?lesson=${lesson.id}&step=${n}${extra}${lesson.tour ? '&tourRate=0.001' : ''}`;
      if (n === 0) await page.goto(`./${link}`);
      else
        await page.evaluate((href) => {
          history.pushState(null, '', href);
          dispatchEvent(new PopStateEvent('popstate'));
        }, link);
      await stepShown(page, lesson.id, n, resolveStep(lesson, n).scene);
      const narration = page.getByTestId('lesson-narration');
      await expect(narration, where).not.toHaveText(/^$|Measuring/);
      expect(await narration.textContent(), where).not.toMatch(/[{}]|NaN|undefined/);
      // Trace speed is measured in both engines of the page, the WASM one in the lessons worker too.
      if (lesson.id === 'numbers' && lesson.steps[n].measure?.includes('speed'))
        await expect(narration, where).toContainText(/WASM engine.*: \d+\.\d\dx/);
      await expect(page.getByTestId('lesson-step-title'), where).toContainText(lesson.steps[n].title);
      // The 3D view drew frames of the scene (the renderer, in its worker, reports each frame once drawn).
      await expect
        .poll(() => page.evaluate(() => window.__bvhlab!.renderCount()), { message: where })
        .toBeGreaterThan(0);
      if (lesson.steps[n].panel && !lesson.steps[n].question?.hidesPanel) {
        const drawn = Number(await page.getByTestId('lesson-2d').getAttribute('data-drawn'));
        expect(drawn, `${where}: 2D picture`).toBeGreaterThan(3);
      }
      expect(page.url(), where).toContain(`lesson=${lesson.id}&step=${n}`);
      if (embed) expect(page.url(), where).toContain('embed=1');
    }
    expect(errors).toEqual([]);
  });
}

test('the first screen offers the lessons and the tour; the lesson list links are deep links', async ({ page }) => {
  const errors = watchErrors(page);
  await page.goto('./');
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true');
  await expect(page.getByTestId('start-lessons')).toHaveAttribute('href', `?lesson=${LESSONS[0].id}&step=0`);
  await expect(page.getByTestId('start-tour')).toHaveAttribute('href', `?lesson=${TOUR.id}&step=0`);
  await page.getByTestId('start-lessons').click();
  await stepShown(page, LESSONS[0].id, 0, resolveStep(LESSONS[0], 0).scene);
  const links = page.getByTestId('lesson-list').locator('a');
  await expect(links).toHaveCount(LESSONS.length + 1);
  for (const [i, l] of [...LESSONS, TOUR].entries()) {
    await expect(links.nth(i)).toHaveAttribute('href', `?lesson=${l.id}&step=0`);
  }
  expect(await page.getByTestId('lesson-list').evaluate((e) => e.tagName)).toBe('NAV');
  expect(errors).toEqual([]);
});

test('a lesson walked end to end by keyboard alone', async ({ page }) => {
  const lesson = LESSONS.find((l) => l.id === 'slab-test')!;
  await page.goto(`./?lesson=${lesson.id}&step=0`);
  await stepShown(page, lesson.id, 0, 'flat-2d');
  const narration = page.getByTestId('lesson-narration');
  let previous = await narration.textContent();
  // Next by the N key, then by Tab-ing to the Next button and pressing Enter, alternately.
  for (let n = 1; n < lesson.steps.length; n++) {
    if (n % 2 === 1) {
      await page.locator('body').click({ position: { x: 2, y: 2 } }); // focus the page itself, not a control
      await page.keyboard.press('n');
    } else {
      await page.getByTestId('lesson-prev').focus();
      await page.keyboard.press('Tab'); // prev -> position text is not focusable -> next
      await expect(page.getByTestId('lesson-next')).toBeFocused();
      await page.keyboard.press('Enter');
    }
    await stepShown(page, lesson.id, n, resolveStep(lesson, n).scene);
    await expect(narration).not.toHaveText(previous ?? '');
    previous = await narration.textContent();
    await expect(page.getByTestId('lesson-steps').locator('[aria-current="step"]')).toHaveText(lesson.steps[n].title);
  }
  // The slab code can be walked by keyboard too: the executing line moves.
  await page.goto(`./?lesson=${lesson.id}&step=1`);
  await stepShown(page, lesson.id, 1, 'flat-2d');
  const executing = page.locator('.slab-code code.executing');
  const last = await executing.textContent();
  await page.getByTestId('slab-prev').focus();
  await page.keyboard.press('Enter');
  await expect(executing).not.toHaveText(last ?? '');
  await expect(page.getByTestId('slab-prev')).toBeFocused();
  // Back by P.
  await page.locator('body').click({ position: { x: 2, y: 2 } });
  await page.keyboard.press('p');
  await stepShown(page, lesson.id, 0, 'flat-2d');
  // The narration is announced without taking focus.
  await expect(narration).toHaveAttribute('role', 'status');
});

test('a prediction answered wrong, then right, judged against the stats panel', async ({ page }) => {
  const lesson = LESSONS.find((l) => l.id === 'numbers')!;
  await page.goto(`./?lesson=numbers&step=0`);
  await stepShown(page, 'numbers', 0, resolveStep(lesson, 0).scene);
  await expect(page.getByTestId('stat-nodes')).not.toHaveText('');
  const nodes = (await page.getByTestId('stat-nodes').textContent())!.trim();
  const choices = page.getByTestId('lesson-question').getByRole('button');
  const labels = await choices.allTextContents();
  const right = labels.findIndex((t) => t.trim() === nodes);
  const wrong = labels.findIndex((t) => t.trim() !== nodes);
  expect(right).toBeGreaterThanOrEqual(0);
  await choices.nth(wrong).click();
  await expect(page.getByTestId('lesson-reveal')).toHaveAttribute('data-verdict', 'wrong');
  await expect(page.getByTestId('lesson-reveal')).toContainText(`${nodes} nodes`);
  // Not a dead end: another answer can be given, and Next works either way.
  await choices.nth(right).click();
  await expect(page.getByTestId('lesson-reveal')).toHaveAttribute('data-verdict', 'right');
  await expect(page.getByTestId('lesson-next')).toBeEnabled();
});

test('a prediction answered by clicking a box in the 2D view', async ({ page }) => {
  await page.goto('./?lesson=traversal&step=0');
  await stepShown(page, 'traversal', 0, 'flat-2d');
  // The right child of the root is the box drawn at depth 1 that is not node 1.
  const boxes = page.locator('.lesson-2d .node-box');
  await expect(boxes).toHaveCount(3);
  const ids = await boxes.evaluateAll((els) => els.map((e) => Number(e.getAttribute('data-node'))));
  const right = ids.filter((n) => n !== 0 && n !== 1)[0];
  await page.locator(`.lesson-2d .node-box[data-node="${right}"]`).click();
  await expect(page.getByTestId('lesson-reveal')).toHaveAttribute('data-verdict', /right|wrong/);
  await expect(page.getByTestId('lesson-choice-1')).toHaveAttribute('aria-pressed', 'true');
});

test('the traversal toggles re-record the ray in the 3D view and the player: the extra boxes are drawn', async ({
  page,
}) => {
  const errors = watchErrors(page);
  const lesson = LESSONS.find((l) => l.id === 'traversal')!;
  const n = lesson.steps.findIndex((s) => s.toggles?.length);
  await page.goto(`./?lesson=traversal&step=${n}`);
  await stepShown(page, 'traversal', n, resolveStep(lesson, n).scene);
  const narration = page.getByTestId('lesson-narration');
  // The lessons worker's counts (in the narration) and the page's recording (trace panel) are two pipelines.
  const said = (await narration.textContent())!;
  const m = said.match(/This ray: ([\d,]+) box tests done right, ([\d,]+) with the far child first, ([\d,]+) without/);
  expect(m, said).not.toBeNull();
  const [right, farFirst, noPrune] = m!.slice(1, 4);
  const recorded = () => page.evaluate(() => window.__bvhlab!.app()!);
  // The trace panel at the end of the recording: "<n> of <n>".
  const all = (k: string) => `${k} of ${k}`;
  await expect(page.getByTestId('ray-box-tests')).toHaveText(all(right));
  const base = await recorded();
  expect(base.cursor).toBe(base.length - 1);
  const overlays = () => page.evaluate(() => window.__bvhlab!.overlayCount());
  const baseOverlays = await overlays();
  await page.getByTestId('lesson-toggle-noClosestHitPruning').check();
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.state()!.noClosestHitPruning)).toBe(true);
  await expect(page.getByTestId('ray-box-tests')).toHaveText(all(noPrune));
  await expect(page.getByTestId('ray-agreement')).toContainText('Recorded with no closest-hit pruning');
  const unpruned = await recorded();
  expect(unpruned.length).toBeGreaterThan(base.length);
  expect(unpruned.cursor).toBe(unpruned.length - 1);
  expect(await overlays()).toBeGreaterThan(baseOverlays);
  // Far first only: the other count, and the player steps through that recording.
  await page.getByTestId('lesson-toggle-noClosestHitPruning').uncheck();
  await page.getByTestId('lesson-toggle-farFirst').check();
  await expect(page.getByTestId('ray-box-tests')).toHaveText(all(farFirst));
  await expect(page.getByTestId('narration')).toContainText('Recorded with the far child first');
  // Back to the real traversal.
  await page.getByTestId('lesson-toggle-farFirst').uncheck();
  await expect(page.getByTestId('ray-box-tests')).toHaveText(all(right));
  expect(errors).toEqual([]);
});

test('a step highlights the boxes it talks about, in the 3D view and the tree view', async ({ page }) => {
  await page.goto('./?lesson=pruning&step=0');
  await stepShown(page, 'pruning', 0, 'bunny');
  await expect
    .poll(() => page.evaluate(() => window.__bvhlab!.state()!.highlight))
    .toEqual([{ node: 0, label: 'root box: all 3,674 triangles' }]);
  await expect(page.locator('.view-label--highlight')).toHaveText('root box: all 3,674 triangles');
  await expect(page.locator('.tree-view rect.highlighted')).toHaveAttribute('data-node', '0');
  // A highlight that would give the answer away waits for it: the skipped subtree of "A hit: what was skipped".
  const lesson = LESSONS.find((l) => l.id === 'pruning')!;
  const n = lesson.steps.findIndex((s) => s.highlight?.some((h) => h.afterAnswer));
  await page.goto(`./?lesson=pruning&step=${n}`);
  await stepShown(page, 'pruning', n, 'bunny');
  await expect(page.locator('.view-label--highlight')).toHaveCount(0);
  await page.getByTestId('lesson-choice-0').click();
  await expect(page.locator('.view-label--highlight')).toHaveText(/^skipped: [\d,]+ triangles$/);
  const hl = await page.evaluate(() => window.__bvhlab!.state()!.highlight);
  expect(hl).toHaveLength(1);
  // The page's own recorded traversal (its BVH worker, not the lessons worker) pruned that very node.
  await expect(page.locator(`.tree-view rect[data-node="${hl[0].node}"]`)).toHaveClass(/m-pruned-(missed|beyond)/);
  await expect(page.locator(`.tree-view rect[data-node="${hl[0].node}"]`)).toHaveClass(/highlighted/);
  // Leaving the lessons drops the highlights.
  await page.getByTestId('lesson-leave').click();
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.state()!.highlight)).toEqual([]);
  await expect(page.locator('.view-label--highlight')).toHaveCount(0);
});

test('a lesson step link works in the embed page too', async ({ page }) => {
  const errors = watchErrors(page);
  await page.goto('./?lesson=slab-test&step=3&embed=1');
  await stepShown(page, 'slab-test', 3, 'flat-2d');
  await expect(page.getByTestId('lesson-narration')).toContainText('swaps');
  expect(errors).toEqual([]);
});

test('a task done by hand and by "show me"', async ({ page }) => {
  const lesson = LESSONS.find((l) => l.id === 'slab-test')!;
  const n = lesson.steps.findIndex((s) => s.task);
  await page.goto(`./?lesson=slab-test&step=${n}`);
  await stepShown(page, 'slab-test', n, 'flat-2d');
  const task = page.getByTestId('lesson-task');
  await expect(task).toHaveAttribute('data-done', 'false');
  // By hand: a ray from beside the box, going away from it (typed, no drag needed).
  await page.getByTestId('lesson-ray-x').fill('-1.6');
  await page.getByTestId('lesson-ray-z').fill('1.3');
  await page.getByTestId('lesson-ray-angle').fill('150');
  await page.getByTestId('lesson-ray-apply').click();
  await expect(task).toHaveAttribute('data-done', 'true');
  await expect(page.getByTestId('lesson-task-done')).toContainText('Missed');
  // By "show me", on a fresh visit of the step.
  await page.goto(`./?lesson=pruning&step=0`);
  await stepShown(page, 'pruning', 0, 'bunny');
  await expect(page.getByTestId('lesson-task')).toHaveAttribute('data-done', 'false');
  await page.getByTestId('lesson-show-me').click();
  await expect(page.getByTestId('lesson-task')).toHaveAttribute('data-done', 'true');
  await expect(page.getByTestId('lesson-task-done')).toContainText('3,674');
});

test('progress resumes after a reload', async ({ page }) => {
  await page.goto('./?lesson=pruning&step=0');
  await stepShown(page, 'pruning', 0, 'bunny');
  await page.getByTestId('lesson-next').click();
  await stepShown(page, 'pruning', 1, 'bunny');
  await page.getByTestId('lesson-next').click();
  await stepShown(page, 'pruning', 2, 'bunny');
  // The URL follows the state within a quarter second (src/app/url-sync.ts); a reload reads the URL it has then.
  await expect(page).toHaveURL(/[?&]lesson=pruning&step=2(&|$)/);
  await page.reload();
  await stepShown(page, 'pruning', 2, 'bunny');
  // A link without a step resumes too, and the first screen offers to resume.
  await page.goto('./?lesson=pruning');
  await stepShown(page, 'pruning', 2, 'bunny');
  await page.goto('./');
  await expect(page.getByTestId('resume-lessons')).toHaveAttribute('href', '?lesson=pruning&step=2');
});

test('the tour plays to its end within 60 s of lesson time', async ({ page }) => {
  test.setTimeout(180_000);
  const errors = watchErrors(page);
  await page.goto('./?lesson=tour&step=0&tourRate=10');
  await stepShown(page, 'tour', 0, resolveStep(TOUR, 0).scene);
  const controls = page.getByTestId('tour-controls');
  await expect(controls).toHaveAttribute('data-state', 'playing');
  const seen = new Set<string>();
  for (;;) {
    seen.add((await page.locator('body').getAttribute('data-lesson-step')) ?? '');
    if ((await controls.getAttribute('data-state')) === 'ended') break;
    await page.waitForTimeout(100);
  }
  expect(seen.size).toBeGreaterThanOrEqual(TOUR.steps.length - 1);
  await expect(page.locator('body')).toHaveAttribute('data-lesson-step', String(TOUR.steps.length - 1));
  const ms = Number(await controls.getAttribute('data-lesson-ms'));
  expect(ms).toBeGreaterThan(0);
  expect(ms).toBeLessThanOrEqual(60_000);
  // Pause and scrub: K pauses, the scrubber moves back to an earlier step.
  await page.getByTestId('tour-play').click();
  await expect(controls).toHaveAttribute('data-state', 'playing');
  await page.locator('body').click({ position: { x: 2, y: 2 } });
  await page.keyboard.press('k');
  await expect(controls).toHaveAttribute('data-state', 'paused');
  await page.getByTestId('tour-scrub').fill('15');
  await expect(page.locator('body')).toHaveAttribute('data-lesson-step', '2');
  await expect(page.getByTestId('tour-speak')).not.toBeChecked();
  expect(errors).toEqual([]);
});

test('a task hint appears after its timer (the page clock fast-forwarded, no waiting)', async ({ page }) => {
  const lesson = LESSONS.find((l) => l.id === 'pruning')!;
  const n = lesson.steps.findIndex((s) => s.task);
  const after = lesson.steps[n].task!.hintAfter * 1000;
  await page.clock.install();
  // Open the next step, stop the page's clock, then go back: the task's timer starts on the stopped clock.
  await page.goto(`./?lesson=pruning&step=${n + 1}`);
  await stepShown(page, 'pruning', n + 1, 'bunny');
  await page.clock.pauseAt((await page.evaluate(() => Date.now())) + 1000);
  await page.getByTestId('lesson-prev').click();
  await stepShown(page, 'pruning', n, 'bunny');
  const hint = page.getByTestId('lesson-hint');
  await page.clock.fastForward(after - 2000);
  await expect(page.getByTestId('lesson-task')).toHaveAttribute('data-done', 'false');
  await expect(hint).toHaveCount(0);
  await page.clock.fastForward(2500);
  await expect(hint).toContainText('Hint:');
  // Not done yet: the hint helps, "Show me" is still there.
  await expect(page.getByTestId('lesson-show-me')).toBeVisible();
});

test('read-aloud is off by default, and speaks each caption once when turned on', async ({ page }) => {
  // A stand-in for the browser's speech synthesis that notes what it is asked to say, and the caption on screen then.
  await page.addInitScript(() => {
    const said: { text: string; shown: string; step: string }[] = [];
    (window as unknown as { __said: typeof said }).__said = said;
    class Utterance {
      constructor(readonly text: string) {}
    }
    const speak = (u: Utterance) =>
      said.push({
        text: u.text,
        shown: document.querySelector('[data-testid="lesson-narration"]')?.textContent ?? '',
        step: document.body.dataset.lessonStep ?? '',
      });
    Object.defineProperty(window, 'SpeechSynthesisUtterance', { value: Utterance, configurable: true });
    Object.defineProperty(window, 'speechSynthesis', {
      value: { speak, cancel: () => {}, pause: () => {}, resume: () => {} },
      configurable: true,
    });
  });
  const said = () =>
    page.evaluate(() => (window as unknown as { __said: { text: string; shown: string; step: string }[] }).__said);
  await page.goto('./?lesson=tour&step=0&tourRate=4');
  await stepShown(page, 'tour', 0, resolveStep(TOUR, 0).scene);
  const speak = page.getByTestId('tour-speak');
  await expect(speak).toBeEnabled();
  await expect(speak).not.toBeChecked();
  const controls = page.getByTestId('tour-controls');
  // Off: the tour moves on, nothing is spoken.
  await expect.poll(async () => Number(await controls.getAttribute('data-lesson-time'))).toBeGreaterThan(3000);
  expect(await said()).toEqual([]);
  // On: the caption on screen is spoken at once, then each new step's caption, each once.
  await speak.check();
  await expect.poll(async () => (await said()).length).toBeGreaterThanOrEqual(1);
  await expect(controls).toHaveAttribute('data-state', 'ended');
  const spoken = await said();
  for (const u of spoken) expect(u.text).toBe(u.shown);
  const steps = spoken.map((u) => u.step);
  expect(new Set(steps).size).toBe(steps.length);
  expect(steps[steps.length - 1]).toBe(String(TOUR.steps.length - 1));
  expect(steps.length).toBeGreaterThanOrEqual(2);
});

test('under reduced motion the tour waits for Play', async ({ page }) => {
  await page.emulateMedia({ reducedMotion: 'reduce' });
  await page.clock.install();
  await page.goto('./?lesson=tour&step=0&tourRate=10');
  await stepShown(page, 'tour', 0, resolveStep(TOUR, 0).scene);
  const controls = page.getByTestId('tour-controls');
  await expect(controls).toHaveAttribute('data-state', 'ready');
  // Ten seconds on (a running tour would have ticked at least once): still the first step, the clock at 0.
  await page.clock.fastForward(10_000);
  await expect(controls).toHaveAttribute('data-lesson-time', '0');
  await expect(page.locator('body')).toHaveAttribute('data-lesson-step', '0');
  await page.getByTestId('tour-play').click();
  await expect(controls).toHaveAttribute('data-state', 'playing');
  await expect(page.locator('body')).toHaveAttribute('data-lesson-step', '1');
});
