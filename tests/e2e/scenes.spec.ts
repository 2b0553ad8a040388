/**
 * Scenes and the user's own files, in Chromium against the production build: the gallery lists the scenes and
 * switching updates the URL (and Back goes back); a linked dragon loads its real triangle count; a scale scene's
 * count is clamped with a message; a file opened with the picker or dropped on the drop zone shows its stats; a
 * broken file gets a message naming it while the previous scene stays loaded and drawn.
 */
import { expect, test, type Page } from '@playwright/test';
import { readFileSync } from 'node:fs';
import { BACKGROUND } from '../../src/view/palette';

const FIXTURES = new URL('./fixtures/', import.meta.url);

async function open(page: Page, path: string, sceneId: string) {
  await page.goto(path);
  await expect(page.locator('body')).toHaveAttribute('data-scene', sceneId);
}

/** Pixels that differ from the background colour in a freshly rendered frame. */
async function drawnPixels(page: Page): Promise<number> {
  return page.evaluate(async (background) => {
    const { data } = await window.__bvhlab!.readPixels();
    const bg = [(background >> 16) & 255, (background >> 8) & 255, background & 255];
    let n = 0;
    for (let k = 0; k < data.length; k += 4) {
      if (Math.abs(data[k] - bg[0]) + Math.abs(data[k + 1] - bg[1]) + Math.abs(data[k + 2] - bg[2]) >= 6) n++;
    }
    return n;
  }, BACKGROUND);
}

async function statsText(page: Page): Promise<string> {
  return (await page.getByTestId('stats').textContent()) ?? '';
}

test('the gallery lists the scenes, and choosing one loads it and updates the URL', async ({ page }) => {
  await open(page, './', 'bunny');
  const select = page.getByTestId('scene-select');
  const ids = await select.locator('option').evaluateAll((os) => os.map((o) => (o as HTMLOptionElement).value));
  for (const id of ['bunny', 'dragon-11k', 'dragon-871k', 'flat-2d', 'cluster-outlier', 'torus-knot-1m', 'teapot-1k']) {
    expect(ids).toContain(id);
  }
  await expect(select).toHaveValue('bunny');

  await select.selectOption('flat-2d');
  await expect(page.locator('body')).toHaveAttribute('data-scene', 'flat-2d');
  expect(new URL(page.url()).searchParams.get('scene')).toBe('flat-2d');
  await expect(page.getByTestId('scene-title')).toHaveText('Flat triangles (2D)');
  await expect(page.getByTestId('scene-purpose')).toContainText('slab test');
  await expect(page.getByTestId('stat-triangles')).toHaveText('24');

  // Back returns to the bunny, through the URL.
  await page.goBack();
  await expect(page.locator('body')).toHaveAttribute('data-scene', 'bunny');
  await expect(page.getByTestId('stat-triangles')).toHaveText('3,674');
  await expect(select).toHaveValue('bunny');
});

test('?scene=dragon-11k loads the dragon with 11,102 triangles', async ({ page }) => {
  await open(page, './?scene=dragon-11k', 'dragon-11k');
  await expect(page.getByTestId('stat-triangles')).toHaveText('11,102');
  await expect(page.getByTestId('scene-select')).toHaveValue('dragon-11k');
  expect(await drawnPixels(page)).toBeGreaterThan(1000);
});

test('a scale scene count out of range is clamped, with a message, and the URL shows what is loaded', async ({
  page,
}) => {
  await open(page, './?scene=torus-knot&triangles=12', 'torus-knot-1k');
  await expect(page.getByTestId('notices')).toContainText('below the minimum of 1,000');
  await expect(page.getByTestId('stat-triangles')).toHaveText('1,000');
  expect(new URL(page.url()).search).toBe('?scene=torus-knot-1k');
  await expect(page.getByTestId('scene-triangles')).toHaveValue('1000');

  // Choosing a count in the field loads that tessellation and names it in the URL.
  await page.getByTestId('scene-triangles').fill('2000');
  await page.getByTestId('scene-triangles').press('Enter');
  await expect(page.locator('body')).toHaveAttribute('data-scene', 'torus-knot-2k');
  await expect(page.getByTestId('stat-triangles')).toHaveText('2,000');
  expect(new URL(page.url()).search).toBe('?scene=torus-knot&triangles=2000');
});

test('a file chosen with the picker is parsed in the page and its stats shown; the page says files stay local', async ({
  page,
}) => {
  await open(page, './', 'bunny');
  await expect(page.getByTestId('drop-zone')).toContainText('never leave your browser');
  await page.getByTestId('file-input').setInputFiles(new URL('tetrahedron.obj', FIXTURES).pathname);
  await expect(page.locator('body')).toHaveAttribute('data-scene', 'file:tetrahedron.obj');
  await expect(page.getByTestId('scene-title')).toHaveText('tetrahedron.obj');
  await expect(page.getByTestId('stat-triangles')).toHaveText('4');
  await expect(page.getByTestId('error')).toBeEmpty();
  expect(await drawnPixels(page)).toBeGreaterThan(1000);
});

/** Dispatches a real drop event carrying one file on the drop zone (what a drag from the desktop does). */
async function dropFile(page: Page, name: string, content: string) {
  await page.getByTestId('drop-zone').evaluate(
    (zone, { name, content }) => {
      const dt = new DataTransfer();
      dt.items.add(new File([content], name));
      zone.dispatchEvent(new DragEvent('dragenter', { dataTransfer: dt, bubbles: true, cancelable: true }));
      zone.dispatchEvent(new DragEvent('dragover', { dataTransfer: dt, bubbles: true, cancelable: true }));
      zone.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
    },
    { name, content },
  );
}

test('a file dropped on the drop zone is loaded', async ({ page }) => {
  await open(page, './?scene=flat-2d', 'flat-2d');
  // An ASCII STL with two triangles.
  const stl = [
    'solid two',
    'facet normal 0 0 1',
    'outer loop',
    'vertex 0 0 0',
    'vertex 1 0 0',
    'vertex 0 1 0',
    'endloop',
    'endfacet',
    'facet normal 0 0 1',
    'outer loop',
    'vertex 1 0 0',
    'vertex 1 1 0',
    'vertex 0 1 0',
    'endloop',
    'endfacet',
    'endsolid two',
    '',
  ].join('\n');
  await dropFile(page, 'square.stl', stl);
  await expect(page.locator('body')).toHaveAttribute('data-scene', 'file:square.stl');
  await expect(page.getByTestId('stat-triangles')).toHaveText('2');
  await expect(page.getByTestId('scene-select')).toHaveValue('__file__');
});

test('a broken file gets a message naming it, and the previous scene stays loaded and drawn', async ({ page }) => {
  await open(page, './', 'bunny');
  // The load's stage timings fill their row after the first frame: wait for it, so `before` is the whole panel.
  await expect(page.getByTestId('stat-loadStages')).toContainText('Loaded in');
  const before = await statsText(page);
  const pixelsBefore = await drawnPixels(page);
  expect(pixelsBefore).toBeGreaterThan(1000);

  await page.getByTestId('file-input').setInputFiles(new URL('truncated.ply', FIXTURES).pathname);
  await expect(page.getByTestId('error')).toContainText('truncated.ply');
  await expect(page.getByTestId('error')).toContainText(/line \d+/);

  // Garbage dropped on the zone: also named, also harmless.
  await dropFile(page, 'noise.obj', String.fromCharCode(...Array.from({ length: 600 }, (_, i) => (i * 37) % 256)));
  await expect(page.getByTestId('error')).toContainText('noise.obj');
  // An empty file is refused before it is read.
  await dropFile(page, 'empty.stl', '');
  await expect(page.getByTestId('error')).toHaveText('empty.stl: the file is empty (0 bytes).');

  await expect(page.locator('body')).toHaveAttribute('data-scene', 'bunny');
  await expect(page.getByTestId('scene-title')).toHaveText('Stanford bunny');
  await expect(page.getByTestId('status')).toHaveText('Ready: 3,674 triangles.');
  expect(await statsText(page)).toBe(before);
  const pixelsAfter = await drawnPixels(page);
  expect(Math.abs(pixelsAfter - pixelsBefore)).toBeLessThan(pixelsBefore * 0.01);

  // The worker still works: the next scene loads.
  await page.getByTestId('scene-select').selectOption('scattered');
  await expect(page.locator('body')).toHaveAttribute('data-scene', 'scattered');
  await expect(page.getByTestId('stat-triangles')).toHaveText('80');
});

test('the fixture files are what the tests say', () => {
  // Guards the fixtures themselves: a tetrahedron has 4 faces; the PLY declares more vertices than it holds.
  const obj = readFileSync(new URL('tetrahedron.obj', FIXTURES), 'utf8');
  expect(obj.split('\n').filter((l) => l.startsWith('f ')).length).toBe(4);
  const ply = readFileSync(new URL('truncated.ply', FIXTURES), 'utf8');
  const body = ply.split('end_header\n')[1].trim().split('\n');
  expect(body.length).toBeLessThan(4);
});
