/**
 * Lesson progress in localStorage ("resume where you left off"): the last step opened in each lesson, the steps
 * seen, and the last lesson opened. A storage that refuses (private mode, quota) only loses the progress.
 */
const KEY = 'bvhlab.lessons.v1';

export interface Progress {
  last: string | null;
  lessons: Record<string, { step: number; seen: number[] }>;
}

export function loadProgress(storage: Storage | null = safeStorage()): Progress {
  try {
    const raw = storage?.getItem(KEY);
    if (raw) {
      const p = JSON.parse(raw) as Progress;
      if (p && typeof p === 'object' && p.lessons && typeof p.lessons === 'object') return p;
    }
  } catch {
    /* unreadable progress starts afresh */
  }
  return { last: null, lessons: {} };
}

export function saveStep(lesson: string, step: number, storage: Storage | null = safeStorage()): Progress {
  const p = loadProgress(storage);
  const entry = p.lessons[lesson] ?? { step: 0, seen: [] };
  entry.step = step;
  if (!entry.seen.includes(step)) entry.seen.push(step);
  p.lessons[lesson] = entry;
  p.last = lesson;
  try {
    storage?.setItem(KEY, JSON.stringify(p));
  } catch {
    /* progress is a convenience */
  }
  return p;
}

function safeStorage(): Storage | null {
  try {
    return typeof localStorage === 'undefined' ? null : localStorage;
  } catch {
    return null;
  }
}
