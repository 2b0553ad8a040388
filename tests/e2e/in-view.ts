/**
 * The moving scenes' framing checks (motion.spec.ts, instances.spec.ts): boxes computed in Node from the motion
 * itself, their corners projected by the page. A box whose 8 corners project inside the canvas is inside the view's
 * frustum, which is convex.
 */
import type { Page } from '@playwright/test';

/** Pushes the 8 corners of box k of `lo`/`hi` (3 numbers per box) onto `out`. */
export function pushBoxCorners(out: number[][], lo: ArrayLike<number>, hi: ArrayLike<number>, k = 0): void {
  for (let m = 0; m < 8; m++) out.push([0, 1, 2].map((a) => (m & (1 << a) ? hi : lo)[3 * k + a]));
}

/** How many of the points project outside the canvas or behind the camera. */
export async function pointsOutsideView(page: Page, points: number[][]): Promise<number> {
  const box = (await page.getByTestId('view-canvas').boundingBox())!;
  const shown = await page.evaluate(
    (cs) => cs.map((c) => window.__bvhlab!.project(c as [number, number, number])),
    points,
  );
  let outside = 0;
  for (const p of shown) if (!p || p[0] < 0 || p[1] < 0 || p[0] > box.width || p[1] > box.height) outside++;
  return outside;
}
