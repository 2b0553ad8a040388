/** Helpers shared by the lesson e2e specs (lessons.spec.ts, lessons2.spec.ts). */
import { expect, type Page } from '@playwright/test';

export function watchErrors(page: Page): string[] {
  const errors: string[] = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(m.text());
  });
  page.on('pageerror', (e) => errors.push(e.message));
  return errors;
}

export async function stepShown(page: Page, lesson: string, step: number, scene: string): Promise<void> {
  await expect(page.locator('body')).toHaveAttribute('data-lesson', lesson);
  await expect(page.locator('body')).toHaveAttribute('data-lesson-step', String(step));
  await expect(page.getByTestId('lesson-panel')).toHaveAttribute('data-facts', 'ready', { timeout: 60_000 });
  await expect(page.locator('body')).toHaveAttribute('data-scene', scene, { timeout: 60_000 });
  await expect(page.locator('body')).toHaveAttribute('data-ready', 'true');
}
