/**
 * The first screen's way into the lessons, next to the free tool: "Start the lessons", "Take the 60-second tour",
 * and "Resume" when there is saved progress. Plain links (their href is the deep link), so they work without
 * script and open in a new tab; a click opens the lesson in place through the store.
 */
import type { StateStore } from '../../app/state';
import { stepHref } from '../engine';
import { findLesson, LESSONS, TOUR } from '../index';
import { loadProgress } from '../progress';

export function lessonEntry(store: StateStore): HTMLElement {
  const nav = document.createElement('nav');
  nav.className = 'lesson-entry';
  nav.setAttribute('aria-label', 'Learn');
  nav.setAttribute('data-testid', 'lesson-entry');
  const link = (text: string, lesson: string, step: number, testid: string, primary = false) => {
    const a = document.createElement('a');
    a.href = stepHref(lesson, step);
    a.textContent = text;
    a.className = primary ? 'entry primary' : 'entry';
    a.setAttribute('data-testid', testid);
    a.addEventListener('click', (e) => {
      if (e.button !== 0 || e.ctrlKey || e.metaKey || e.shiftKey) return;
      e.preventDefault();
      store.set({ lesson, lessonStep: step });
    });
    return a;
  };
  const render = () => {
    const p = loadProgress();
    const items: HTMLElement[] = [
      link('Start the lessons', LESSONS[0].id, 0, 'start-lessons', true),
      link('Take the 60-second tour', TOUR.id, 0, 'start-tour', true),
    ];
    const last = p.last ? findLesson(p.last) : undefined;
    if (last && !last.tour) {
      const step = p.lessons[last.id]?.step ?? 0;
      items.push(link(`Resume: ${last.title}, step ${step + 1}`, last.id, step, 'resume-lessons'));
    }
    const free = document.createElement('span');
    free.className = 'entry-note';
    free.textContent = 'or explore freely below.';
    items.push(free);
    nav.replaceChildren(...items);
  };
  render();
  store.subscribe((s, prev) => {
    nav.hidden = s.lesson !== null;
    if (prev.lesson !== s.lesson) render();
  });
  nav.hidden = store.get().lesson !== null;
  return nav;
}
