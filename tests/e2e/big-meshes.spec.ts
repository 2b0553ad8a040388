/**
 * Drawing and loading big meshes, checked by structure (never by timing): the instanced box lines draw, for a depth
 * range and for leaves only, exactly the nodes the filter asks for, and the load-stage line of the stats panel adds up
 * to the load's total. The oracle for the boxes is the bunny scene's tree built here in Node by the TS core (the page
 * builds it with ?engine=ts, the same builder on the same mesh) and walked recursively from the root.
 */
import { expect, test, type Page } from '@playwright/test';
import bunny from 'bunny';
import { buildBVH, isLeaf, rightChild, type BVH, type Mesh } from '../../src/core/index';
import { findScene } from '../../src/scenes/registry';

test.use({ reducedMotion: 'reduce' });

function bunnyTree(): BVH {
  const b = bunny as unknown as { positions: number[][]; cells: number[][] };
  const mesh: Mesh = { positions: new Float32Array(b.positions.flat()), indices: new Uint32Array(b.cells.flat()) };
  return buildBVH(mesh, findScene('bunny')!.build);
}

/** Node ids of the tree with depth in [min, max] (leaves only when asked), by recursion over the node format. */
function nodesAt(bvh: BVH, min: number, max: number, leavesOnly: boolean): number[] {
  const out: number[] = [];
  const visit = (node: number, d: number) => {
    const leaf = isLeaf(bvh.u32, node);
    if (d >= min && d <= max && (!leavesOnly || leaf)) out.push(node);
    if (!leaf) {
      visit(node + 1, d + 1);
      visit(rightChild(bvh.u32, node), d + 1);
    }
  };
  visit(0, 0);
  return out.sort((a, b) => a - b);
}

async function drawn(
  page: Page,
): Promise<{ nodes: number[]; ranges: { depth: number; start: number; count: number }[] }> {
  const d = await page.evaluate(() => window.__bvhlab!.drawnBoxes());
  return { nodes: [...d.nodes].sort((a, b) => a - b), ranges: d.ranges };
}

test('the box instance ranges drawn for a depth range, and for leaves only, hold exactly those nodes', async ({
  page,
}) => {
  await page.goto('/?scene=bunny&engine=ts');
  await page.waitForSelector('body[data-scene="bunny"][data-ready="true"]', { state: 'attached' });
  const bvh = bunnyTree();
  expect(Number((await page.getByTestId('stat-nodes').textContent())!.replace(/,/g, ''))).toBe(bvh.nodeCount);
  const max = Number(await page.getByTestId('depth-max').getAttribute('max'));

  for (const [a, b] of [
    [0, max],
    [0, 0],
    [2, 5],
    [max - 1, max],
  ]) {
    await page.getByTestId('depth-max').fill(String(b));
    await page.getByTestId('depth-min').fill(String(a));
    const all = await drawn(page);
    expect(all.nodes).toEqual(nodesAt(bvh, a, b, false));
    // One range per level, consecutive levels back to back: the depth range is one contiguous instance range.
    expect(all.ranges.map((r) => r.depth)).toEqual(Array.from({ length: b - a + 1 }, (_, k) => a + k));
    for (let k = 1; k < all.ranges.length; k++) {
      expect(all.ranges[k].start).toBe(all.ranges[k - 1].start + all.ranges[k - 1].count);
    }

    await page.getByTestId('boxes-leaves-only').check();
    const leaves = await drawn(page);
    expect(leaves.nodes).toEqual(nodesAt(bvh, a, b, true));
    await page.getByTestId('boxes-leaves-only').uncheck();
  }
  // Leaves only over the whole tree draws every leaf, and nothing else: the stats' leaf count.
  await page.getByTestId('depth-max').fill(String(max));
  await page.getByTestId('depth-min').fill('0');
  await page.getByTestId('boxes-leaves-only').check();
  const leaves = Number((await page.getByTestId('stat-leaves').textContent())!.replace(/,/g, ''));
  expect((await drawn(page)).nodes.length).toBe(leaves);
  expect(await page.evaluate(() => window.__bvhlab!.visibleBoxCount())).toBe(leaves);
});

test('the load stages shown add up to the load’s total', async ({ page }) => {
  await page.goto('/?scene=bunny');
  await page.waitForSelector('body[data-scene="bunny"][data-ready="true"]', { state: 'attached' });
  const cell = page.getByTestId('stat-loadStages');
  await expect(cell).toHaveText(/^Loaded in \d+\.\d\d s/);
  const total = Number(await cell.getAttribute('data-total-ms'));
  const parts = JSON.parse((await cell.getAttribute('data-stages'))!) as { name: string; ms: number }[];
  expect(parts.map((p) => p.name)).toEqual([
    'fetch',
    'decompress',
    'parse',
    'build',
    'prepare',
    'transfer',
    'upload',
    'first frame',
    'other',
  ]);
  expect(total).toBeGreaterThan(0);
  for (const p of parts) expect(p.ms).toBeGreaterThanOrEqual(0);
  expect(Math.abs(parts.reduce((s, p) => s + p.ms, 0) - total)).toBeLessThan(1e-6 * total + 1e-9);
  // The build ran, so it has a time; the text shows it in seconds with the total.
  expect(parts.find((p) => p.name === 'build')!.ms).toBeGreaterThan(0);
  const text = (await cell.textContent())!;
  expect(text).toContain(`Loaded in ${(total / 1000).toFixed(2)} s`);
  for (const p of parts) if (p.ms >= 5) expect(text).toContain(`${p.name} ${(p.ms / 1000).toFixed(2)}`);
});
