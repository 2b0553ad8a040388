/**
 * The page for every reader (issue #20), in Chromium against the production build:
 * - layouts at 390 x 844, 768 x 1024, 1280 x 800 and a 700 x 500 frame: no horizontal scroll, the view and the
 *   mode's main control both in the first screen, every control at least 24 px;
 * - axe-core (with WCAG 2.2 AA and best-practice rules) finds no violation and leaves nothing for review in every
 *   mode and effect scene (a ray, the build, the heatmap, the comparison before and after a run, a lesson, the
 *   moving scene, the instances, the three query scenes, the embed) at the three widths;
 * - a keyboard-only walk of a ray and of a build; Space and the arrows do what the labels say; the "?" dialog;
 * - the scene picker loads nothing on arrow keys, only on Enter;
 * - the screen reader's live region during playback: at most one announcement a second, while the narration
 *   line changes on every step;
 * - the key to the 3D view against the pixels: the colour classes found on the canvas (each palette colour at the
 *   opacity it is drawn with, blended over the background) are exactly the key's entries.
 * Small scenes only (the bunny, flat-2d, the breathing bunny).
 */
import AxeBuilder from '@axe-core/playwright';
import bunny from 'bunny';
import { expect, test, type Page } from '@playwright/test';
import {
  BACKGROUND,
  BEYOND_COLOR,
  CLOSEST_HIT_COLOR,
  DEPTH_COLORS,
  DIMMED_BOX_COLOR,
  HIT_COLOR,
  MISS_COLOR,
  PRUNED_COLOR,
  SPLIT_PLANE_COLOR,
} from '../../src/view/palette';

test.use({ reducedMotion: 'reduce' });

const WIDTHS = [
  { width: 390, height: 844 },
  { width: 768, height: 1024 },
  { width: 1280, height: 800 },
] as const;

async function open(page: Page, query: string): Promise<void> {
  await page.goto(`./${query}`);
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true');
}

/** Every axe rule for WCAG 2.0-2.2 A and AA and best practice; returns violations and needs-review items. */
async function axe(page: Page): Promise<string[]> {
  const r = await new AxeBuilder({ page })
    .withTags(['wcag2a', 'wcag2aa', 'wcag21a', 'wcag21aa', 'wcag22aa', 'best-practice'])
    .analyze();
  const name = (kind: string, v: (typeof r.violations)[number]) =>
    `${kind} ${v.id}: ${v.nodes
      .slice(0, 3)
      .map((n) => `${n.target.join(' ')} (${[...n.any, ...n.all, ...n.none].map((c) => c.message).join('; ')})`)
      .join(' | ')}`;
  return [...r.violations.map((v) => name('violation', v)), ...r.incomplete.map((v) => name('review', v))];
}

/** Resizes the window and waits for the layout (and the page's media-query listeners) to follow. */
async function resize(page: Page, size: { width: number; height: number }): Promise<void> {
  await page.setViewportSize(size);
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
}

async function axeAtEveryWidth(page: Page, mode: string): Promise<void> {
  for (const size of WIDTHS) {
    await resize(page, size);
    expect(await axe(page), `${mode} at ${size.width} x ${size.height}`).toEqual([]);
  }
}

/** The rectangle of an element, and the window's size and scroll width. */
async function layoutOf(page: Page, testid: string) {
  return page.evaluate((id) => {
    const r = document.querySelector(`[data-testid="${id}"]`)!.getBoundingClientRect();
    return {
      rect: { left: r.left, top: r.top, right: r.right, bottom: r.bottom },
      width: innerWidth,
      height: innerHeight,
      scrollWidth: document.documentElement.scrollWidth,
    };
  }, testid);
}

/** Visible controls smaller than 24 x 24 CSS px (check boxes and radios are inside their labels' larger targets). */
async function smallTargets(page: Page): Promise<string[]> {
  return page.evaluate(() => {
    const out: string[] = [];
    for (const e of document.querySelectorAll<HTMLElement>('button, select, input, a[href], summary')) {
      const r = e.getBoundingClientRect();
      if (r.width === 0 || r.height === 0 || getComputedStyle(e).visibility === 'hidden') continue;
      const input = e as HTMLInputElement;
      if (e.tagName === 'INPUT' && (input.type === 'checkbox' || input.type === 'radio')) {
        const label = e.closest('label')?.getBoundingClientRect();
        if (label && label.height >= 24) continue;
      }
      if (r.height < 24 || r.width < 24)
        out.push(`${e.tagName} ${e.dataset.testid ?? e.textContent} ${r.width}x${r.height}`);
    }
    return out;
  });
}

test('at phone, tablet and desktop widths (and a 700 x 500 frame): no sideways scroll, the view and "Cast a ray" in the first screen, 24 px targets', async ({
  page,
}) => {
  await open(page, '?scene=bunny');
  for (const size of [...WIDTHS, { width: 700, height: 500 }]) {
    await resize(page, size);
    const view = await layoutOf(page, 'view');
    const cast = await layoutOf(page, 'ray-cast');
    const player = await layoutOf(page, 'player-play');
    const at = `${size.width} x ${size.height}`;
    expect(view.scrollWidth, at).toBeLessThanOrEqual(size.width);
    expect(view.rect.left, at).toBeGreaterThanOrEqual(0);
    expect(view.rect.right, at).toBeLessThanOrEqual(size.width);
    expect(view.rect.bottom - view.rect.top, at).toBeGreaterThanOrEqual(180);
    for (const r of [view.rect, cast.rect, player.rect]) {
      expect(r.top, at).toBeGreaterThanOrEqual(0);
      expect(r.bottom, at).toBeLessThanOrEqual(size.height);
      expect(r.right, at).toBeLessThanOrEqual(size.width);
    }
    expect(await smallTargets(page), at).toEqual([]);
    if (process.env.BVHLAB_SHOTS) {
      // The renderer (in its worker) has drawn the frame of this size.
      await expect.poll(() => page.evaluate(() => window.__bvhlab!.renderPending())).toBe(false);
      await page.screenshot({ path: `docs/images/a11y/bunny-${size.width}x${size.height}.png` });
    }
  }
});

test('the root box is in view at every layout: its 8 corners, from the mesh in Node, project inside the canvas', async ({
  page,
}) => {
  // Oracle: the bunny's bounding box from the npm package's vertices (what the page loads), not from the page.
  const { positions } = bunny as { positions: number[][] };
  const lo = [0, 1, 2].map((a) => Math.min(...positions.map((p) => p[a])));
  const hi = [0, 1, 2].map((a) => Math.max(...positions.map((p) => p[a])));
  const corners: [number, number, number][] = [];
  for (let k = 0; k < 8; k++) corners.push([k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]]);
  await open(page, '?scene=bunny');
  for (const size of [...WIDTHS, { width: 700, height: 500 }]) {
    await resize(page, size);
    const at = `${size.width} x ${size.height}`;
    await expect.poll(() => page.evaluate(() => window.__bvhlab!.renderPending()), { timeout: 30_000 }).toBe(false);
    const { w, h, points } = await page.evaluate((cs) => {
      const r = document.querySelector('[data-testid="view-canvas"]')!.getBoundingClientRect();
      return { w: r.width, h: r.height, points: cs.map((c) => window.__bvhlab!.project(c)) };
    }, corners);
    for (const p of points) {
      expect(p, at).not.toBeNull();
      expect(p![0], at).toBeGreaterThanOrEqual(0);
      expect(p![0], at).toBeLessThanOrEqual(w);
      expect(p![1], at).toBeGreaterThanOrEqual(0);
      expect(p![1], at).toBeLessThanOrEqual(h);
    }
  }
});

/** Reduced motion opens a moving scene paused: play until its chart is drawn, then pause (axe reads a still page). */
async function playUntilCharted(page: Page): Promise<void> {
  const playing = () => page.evaluate(() => window.__bvhlab!.state()!.motionPlaying);
  await expect.poll(playing).toBe(false);
  await expect(page.getByTestId('effect-play')).toBeEnabled();
  await page.getByTestId('effect-play').click();
  await expect.poll(playing).toBe(true);
  await expect(page.locator('.plot-words').first()).toBeVisible({ timeout: 60_000 });
  await page.getByTestId('effect-play').click();
  await expect.poll(playing).toBe(false);
}

/**
 * axe at the three widths, one test per mode and effect scene (a failure names the mode). No rule is disabled and
 * no needs-review item is filtered: text over the 3D view sits on opaque grounds, chart words are HTML
 * (src/ui/plot-words.ts), the comparison's table never scrolls sideways.
 */
test.describe('axe finds nothing to fix or review', () => {
  test.setTimeout(180_000);

  test('ray mode, a ray cast to its end', async ({ page }) => {
    await open(page, '?scene=bunny');
    await page.getByTestId('ray-cast').click();
    await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.recorded)).toBe(true);
    await page.keyboard.press('End');
    await expect(page.getByTestId('narration')).toContainText('Done:');
    await axeAtEveryWidth(page, 'ray');
  });

  test('build mode, with a split drawn in the chart', async ({ page }) => {
    await open(page, '?scene=bunny&mode=build');
    await page.getByTestId('build-record').click();
    await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.length)).toBeGreaterThan(0);
    const caption = page.getByTestId('build-chart-caption');
    for (let k = 0; k < 20 && !/is split/.test((await caption.textContent()) ?? ''); k++)
      await page.keyboard.press('ArrowRight');
    await expect(caption).toContainText('is split');
    await expect(page.getByTestId('build-median')).toHaveCount(1);
    await axeAtEveryWidth(page, 'build');
  });

  test('heatmap mode', async ({ page }) => {
    await open(page, '?scene=bunny&mode=heatmap');
    await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.heatmap !== null)).toBe(true);
    await axeAtEveryWidth(page, 'heatmap');
  });

  test('comparison mode, before a run and after a quick run (cards or table, both charts)', async ({ page }) => {
    await open(page, '?scene=bunny&mode=compare');
    // Before a run: a sentence, not a table of headers without data.
    await expect(page.getByTestId('compare-table-empty')).toBeVisible();
    await expect(page.getByTestId('compare-table')).toBeHidden();
    await axeAtEveryWidth(page, 'compare before a run');
    await page.getByTestId('compare-preset').selectOption('quick');
    await page.getByTestId('compare-run').click();
    await expect(page.getByTestId('compare')).toHaveAttribute('data-state', 'done', { timeout: 150_000 });
    await expect(page.getByTestId('compare')).not.toHaveAttribute('data-charted', '0');
    await expect(page.getByTestId('compare-table')).toBeVisible();
    await expect(page.getByTestId('compare-table-empty')).toBeHidden();
    // The charts' words, as drawn in HTML, are Plot's own SVG words (the oracle): nothing invented, some kept.
    const words = await page.getByTestId('compare-pareto').evaluate((fig) => ({
      svg: [...fig.querySelectorAll('svg text')].map((t) => (t.textContent ?? '').trim()),
      html: [...fig.querySelectorAll('.plot-words-layer span')].map((t) => t.textContent ?? ''),
      shown: [...fig.querySelectorAll('svg text')].filter((t) => getComputedStyle(t).visibility !== 'hidden').length,
    }));
    expect(words.html.length).toBeGreaterThan(3);
    for (const w of words.html) expect(words.svg).toContain(w);
    expect(words.shown).toBe(0);
    for (const size of WIDTHS) {
      await resize(page, size);
      const at = `${size.width} x ${size.height}`;
      // The results never scroll sideways, neither the page nor the table's own box.
      const fit = await page.getByTestId('compare-table').evaluate((t) => ({
        table: t.getBoundingClientRect().right,
        box: t.parentElement!.getBoundingClientRect().right,
        page: document.documentElement.scrollWidth,
      }));
      expect(fit.table, at).toBeLessThanOrEqual(fit.box + 0.5);
      expect(fit.page, at).toBeLessThanOrEqual(size.width);
      expect(await axe(page), `compare after a run at ${at}`).toEqual([]);
    }
  });

  test('a lesson', async ({ page }) => {
    await open(page, '?lesson=brute-force&step=0');
    await expect(page.getByTestId('lesson-steps')).toBeVisible();
    await axeAtEveryWidth(page, 'lesson');
  });

  test('the moving scene (refit or rebuild), its charts drawn', async ({ page }) => {
    await open(page, '?scene=bunny-breathing');
    await playUntilCharted(page);
    await axeAtEveryWidth(page, 'motion');
  });

  test('the instances scene (two-level BVH), its chart drawn', async ({ page }) => {
    await open(page, '?scene=instances-tumble');
    await playUntilCharted(page);
    await axeAtEveryWidth(page, 'instances');
  });

  for (const scene of ['collide-bunnies', 'cull-frustum', 'nearest-probe']) {
    test(`the query scene ${scene}, its steps recorded`, async ({ page }) => {
      await open(page, `?scene=${scene}`);
      await expect
        .poll(() => page.evaluate(() => window.__bvhlab!.app()!.length), { timeout: 60_000 })
        .toBeGreaterThan(0);
      await axeAtEveryWidth(page, scene);
    });
  }

  test('the embedded view (?embed=1), also at a 700 x 450 frame, its menu open', async ({ page }) => {
    await open(page, '?embed=1&scene=bunny');
    await axeAtEveryWidth(page, 'embed');
    await resize(page, { width: 700, height: 450 });
    expect(await axe(page), 'embed at 700 x 450').toEqual([]);
    // The open menu covers the view's corner and the player's end: those are inert meanwhile, Escape closes it.
    await page.getByTestId('embed-menu').click();
    await expect(page.locator('.player')).toHaveJSProperty('inert', true);
    expect(await axe(page), 'embed at 700 x 450, menu open').toEqual([]);
    await page.keyboard.press('Escape');
    await expect(page.getByTestId('stats')).toBeHidden();
    await expect(page.locator('.player')).toHaveJSProperty('inert', false);
    await expect(page.getByTestId('embed-menu')).toBeFocused();
  });
});

test('keyboard only: a ray cast, stepped and played; a build recorded and stepped; Space plays wherever focus is', async ({
  page,
}) => {
  await open(page, '?scene=bunny');
  const tabTo = async (testid: string) => {
    for (let i = 0; i < 60; i++) {
      if (await page.evaluate((id) => document.activeElement?.getAttribute('data-testid') === id, testid)) return;
      await page.keyboard.press('Tab');
    }
    throw new Error(`Tab never reached ${testid}`);
  };
  // The view takes the focus with a visible ring.
  await tabTo('view-canvas');
  const ring = await page.evaluate(() => {
    const s = getComputedStyle(document.activeElement!);
    return { style: s.outlineStyle, width: parseFloat(s.outlineWidth) };
  });
  expect(ring.style).not.toBe('none');
  expect(ring.width).toBeGreaterThanOrEqual(2);

  await tabTo('ray-cast');
  await page.keyboard.press('Enter');
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.recorded)).toBe(true);
  const ray = await page.evaluate(() => JSON.stringify(window.__bvhlab!.app()!.ray));
  // The focus is still on "Cast a ray": the arrows step, Space plays (and does not cast again).
  await page.keyboard.press('ArrowRight');
  await page.keyboard.press('ArrowRight');
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.cursor)).toBe(1);
  await page.keyboard.press('Space');
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.playing)).toBe(true);
  await page.keyboard.press('Space');
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.playing)).toBe(false);
  expect(await page.evaluate(() => JSON.stringify(window.__bvhlab!.app()!.ray))).toBe(ray);
  expect(await page.evaluate(() => window.__bvhlab!.app()!.cursor)).toBeGreaterThan(0);
  await page.keyboard.press('End');
  await expect(page.getByTestId('narration')).toContainText('Done:');
  await page.keyboard.press('Home');
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.cursor)).toBe(-1);

  // The mode switch is a radio group: the arrows move to "The build".
  await tabTo('mode-ray');
  await page.keyboard.press('ArrowRight');
  await expect(page.getByTestId('mode-build')).toBeChecked();
  await tabTo('build-record');
  await page.keyboard.press('Enter');
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.length)).toBeGreaterThan(0);
  await page.keyboard.press('ArrowRight');
  await expect(page.getByTestId('narration')).toContainText('Create node 0');
  // One node made: said in the singular (hand-written: the counts line is prose, not a number dump).
  await expect(page.getByTestId('build-counts')).toHaveText('1 node, 0 leaves so far');
  await page.keyboard.press('End');
  await expect(page.getByTestId('narration')).toContainText('Build done');
  // No raw strategy id in what is said, and no "Building BVH… 100%" left behind by the recording's build.
  await expect(page.getByTestId('mode-status')).toContainText('Recorded the Median split build');
  await expect(page.getByTestId('status')).toHaveText(/^Ready: 3,674 triangles\./);

  // "?" lists every key; Escape closes the list and gives the focus back.
  await page.keyboard.press('?');
  const dialog = page.getByTestId('keys-dialog');
  await expect(dialog).toBeVisible();
  for (const k of ['Space', 'Home / End', '+ / −', 'Enter', 'Escape']) await expect(dialog).toContainText(k);
  await page.keyboard.press('Escape');
  await expect(dialog).toBeHidden();
  await expect
    .poll(() => page.evaluate(() => document.activeElement?.getAttribute('data-testid')))
    .toBe('build-record');
});

test('the scene picker ignores the arrow keys until Enter', async ({ page }) => {
  await open(page, '?scene=flat-2d');
  const select = page.getByTestId('scene-select');
  await select.focus();
  await page.keyboard.press('ArrowDown');
  await expect(select).toHaveValue('scattered');
  await expect(page.getByTestId('scene-pending')).toContainText('Press Enter to load');
  await page.keyboard.press('ArrowDown');
  // Two arrows later the state still names the scene on screen, and nothing is loading.
  expect(await page.evaluate(() => window.__bvhlab!.state()!.scene)).toBe('flat-2d');
  await expect(page.getByTestId('status')).toHaveText(/^Ready/);
  await page.keyboard.press('ArrowUp');
  await page.keyboard.press('Enter');
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.state()!.scene)).toBe('scattered');
  await expect(page.getByTestId('scene-title')).not.toHaveText(/flat/i);
  // Escape after an arrow goes back to the scene on screen.
  await page.keyboard.press('ArrowDown');
  await page.keyboard.press('Escape');
  await expect(select).toHaveValue('scattered');
});

test('while a build plays, the screen reader hears at most one sentence a second; a step by hand is said at once', async ({
  page,
}) => {
  await open(page, '?scene=bunny&mode=build');
  await page.getByTestId('build-record').click();
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.length)).toBeGreaterThan(50);
  await page.getByTestId('player-speed').selectOption('32');
  // Count the live region's and the narration line's changes, timed in the page.
  await page.evaluate(() => {
    const w = window as unknown as { __said: [number, string][]; __narrated: number };
    w.__said = [];
    w.__narrated = 0;
    const live = document.querySelector('[data-testid="announcer"]')!;
    // Counted per record: each write of the text is one record, even when two land in one callback.
    new MutationObserver((records) => {
      for (const r of records) if (r.addedNodes.length > 0) w.__said.push([performance.now(), live.textContent ?? '']);
    }).observe(live, {
      childList: true,
      characterData: true,
      subtree: true,
    });
    new MutationObserver((records) => (w.__narrated += records.filter((r) => r.addedNodes.length > 0).length)).observe(
      document.querySelector('[data-testid="narration"]')!,
      {
        childList: true,
        characterData: true,
        subtree: true,
      },
    );
  });
  await page.getByTestId('player-play').click();
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.cursor), { timeout: 60_000 }).toBeGreaterThan(40);
  await page.getByTestId('player-play').click();
  const { said, narrated } = await page.evaluate(() => {
    const w = window as unknown as { __said: [number, string][]; __narrated: number };
    return { said: w.__said, narrated: w.__narrated };
  });
  // The last one is the pause ("Paused. ..."), said at once; before it, playback announcements 1 s apart at least.
  expect(said[said.length - 1][1]).toMatch(/^Paused\./);
  const playing = said.slice(0, -1);
  expect(playing.length).toBeGreaterThanOrEqual(1);
  for (let i = 1; i < playing.length; i++) expect(playing[i][0] - playing[i - 1][0]).toBeGreaterThanOrEqual(1000);
  // The narration line changed on every frame drawn, at least as often as the screen reader was told.
  expect(narrated).toBeGreaterThanOrEqual(playing.length);

  // A step by hand is said at once (its narration).
  await page.keyboard.press('ArrowRight');
  await expect(page.getByTestId('announcer')).toHaveText((await page.getByTestId('narration').textContent())!.trim());
  // "Describe" says the view's state in words, on demand.
  await page.getByTestId('describe-view').click();
  await expect(page.getByTestId('announcer')).toContainText('Mode: The build. Step');
});

/**
 * Colour classes: each palette colour at each opacity the view draws it with (src/view), blended over what lies
 * under it: the background, or (a highlighted box over its own dimmed tree line, during a ray) that dimmed line.
 */
function candidateClasses(): { key: string; rgb: [number, number, number][] }[] {
  const draws: [number, number][] = [
    ...DEPTH_COLORS.map((c) => [c, 0.9] as [number, number]),
    [DIMMED_BOX_COLOR, 0.45],
    [HIT_COLOR, 1],
    [HIT_COLOR, 0.35],
    [MISS_COLOR, 1],
    [MISS_COLOR, 0.9],
    [PRUNED_COLOR, 0.3],
    [BEYOND_COLOR, 0.3],
    [BEYOND_COLOR, 0.9],
    [0xffffff, 1],
    [0xffffff, 0.9],
    [CLOSEST_HIT_COLOR, 1],
    [SPLIT_PLANE_COLOR, 0.28],
  ];
  const ch = (c: number, s: number) => (c >> s) & 255;
  const over = (c: number, a: number, under: number[]) =>
    [16, 8, 0].map((s, i) => Math.round(a * ch(c, s) + (1 - a) * under[i])) as [number, number, number];
  const bg = [16, 8, 0].map((s) => ch(BACKGROUND, s));
  const dimmedLine = [16, 8, 0].map((s, i) => 0.45 * ch(DIMMED_BOX_COLOR, s) + 0.55 * bg[i]);
  const seen = new Set<string>();
  return draws
    .map(([c, a]) => ({
      key: `${c.toString(16).padStart(6, '0')}@${a}`,
      rgb: [over(c, a, bg), over(c, a, dimmedLine)],
    }))
    .filter((k) => !seen.has(k.key) && (seen.add(k.key), true));
}

/**
 * The classes with at least `min` pixels within 1 of their colour in every channel (a line's antialiased edge
 * passes through a few stray colours on its way: a class is present when a line's worth of pixels has it).
 */
async function census(page: Page, min = 25): Promise<string[]> {
  const classes = candidateClasses();
  const counts = await page.evaluate(async (classes) => {
    const { width, height, data } = await window.__bvhlab!.readPixels();
    const n = classes.map(() => 0);
    for (let i = 0; i < width * height; i++) {
      const r = data[4 * i];
      const g = data[4 * i + 1];
      const b = data[4 * i + 2];
      for (let k = 0; k < classes.length; k++) {
        for (const c of classes[k].rgb) {
          if (Math.abs(r - c[0]) <= 1 && Math.abs(g - c[1]) <= 1 && Math.abs(b - c[2]) <= 1) {
            n[k]++;
            break;
          }
        }
      }
    }
    return n;
  }, classes);
  return classes
    .filter((_, k) => counts[k] >= min)
    .map((c) => c.key)
    .sort();
}

/** The key's entries with their colour classes, as the page lists them (data-census on each entry). */
async function legendClasses(page: Page): Promise<{ id: string; classes: string[] }[]> {
  return page
    .getByTestId('view-legend')
    .locator('[data-census]')
    .evaluateAll((els) =>
      els.map((e) => ({
        id: e.getAttribute('data-legend') ?? '',
        classes: (e.getAttribute('data-census') ?? '').split(' ').filter(Boolean),
      })),
    );
}

/** Every entry of the key is on the canvas (one of its classes is), and every class on the canvas is in the key. */
async function expectKeyMatchesCanvas(page: Page, when: string): Promise<string[]> {
  const key = await legendClasses(page);
  const found = await census(page);
  for (const e of key)
    expect(
      e.classes.some((c) => found.includes(c)),
      `${when}: ${e.id} ${e.classes} drawn`,
    ).toBe(true);
  for (const c of found)
    expect(
      key.some((e) => e.classes.includes(c)),
      `${when}: ${c} is in the key`,
    ).toBe(true);
  return key.map((e) => e.id);
}

test('the key to the 3D view lists exactly the colour classes on the canvas: by depth before a ray, by state during one', async ({
  page,
}) => {
  await open(page, '?scene=bunny');
  const before = await expectKeyMatchesCanvas(page, 'before a ray');
  expect(before.filter((id) => id.startsWith('depth-')).length).toBeGreaterThanOrEqual(5);

  await page.getByTestId('ray-cast').click();
  await expect.poll(() => page.evaluate(() => window.__bvhlab!.app()!.recorded)).toBe(true);
  const stepTo = async (pattern: RegExp) => {
    for (let k = 0; k < 200; k++) {
      if (pattern.test((await page.getByTestId('narration').textContent()) ?? '')) return;
      await page.keyboard.press('ArrowRight');
    }
    throw new Error(`no step matches ${pattern}`);
  };
  // The first missed box: box hit and missed, the current node, the ray and its marks, the dimmed tree.
  await stepTo(/^Test box of node \d+: miss/);
  const miss = await expectKeyMatchesCanvas(page, 'at the first miss');
  expect(miss).toEqual(expect.arrayContaining(['dimmed', 'box-e69f00', 'box-ffffff', 'ray']));
  expect(miss.some((id) => id.startsWith('depth-'))).toBe(false);
  // The end: pruned (missed, beyond the closest hit), visited, the closest hit.
  await page.keyboard.press('End');
  await expect(page.getByTestId('narration')).toContainText('Done:');
  const done = await expectKeyMatchesCanvas(page, 'at the end');
  expect(done).toEqual(expect.arrayContaining(['box-8a8f99', 'box-cc79a7', 'box-56b4e9-faded', 'closest']));
});
