/**
 * Mounts lesson mode on a page built around the one StateStore (the full page and the embed page alike):
 * the lesson column, the first screen's entry links, and "resume where you left off" for a link that names a
 * lesson without a step. Page option ?tourRate=<n> speeds up the tour's clock (tests).
 */
import { registerPageParam, type StateStore } from '../../app/state';
import { parseLessonQuery } from '../engine';
import { findLesson } from '../index';
import { loadProgress } from '../progress';
import { lessonEntry } from './entry';
import { LessonMode } from './lesson-mode';
import './lessons.css';

registerPageParam('tourRate');

export interface LessonMount {
  mode: LessonMode;
  entry: HTMLElement;
}

/** `entrySlot`: where the first screen's entry links go (prepended: the top of the side panel). */
export function mountLessons(store: StateStore, container: HTMLElement, entrySlot: HTMLElement | null): LessonMount {
  const q = parseLessonQuery(location.search);
  const lesson = findLesson(q.lesson);
  if (lesson && q.step === null && !lesson.tour) {
    const saved = loadProgress().lessons[lesson.id]?.step;
    if (saved !== undefined && saved > 0) store.set({ lessonStep: Math.min(saved, lesson.steps.length - 1) });
  }
  const rate = Number(new URLSearchParams(location.search).get('tourRate'));
  const mode = new LessonMode({ store, container, tourRate: Number.isFinite(rate) && rate > 0 ? rate : 1 });
  const entry = lessonEntry(store);
  entrySlot?.prepend(entry);
  return { mode, entry };
}
