/**
 * What a screen reader hears: one polite live region, written sparingly. The narration line under the view changes
 * on every step (34 times in 3 s of build playback), so it is not live itself; the page announces through this
 * instead, only when it matters: at once for a step taken by hand or a pause, at most once a second while playing
 * (the latest sentence wins; nothing is queued up behind the playback).
 */
/** Where announcements are written: the live region (a plain object in the unit tests). */
export interface AnnouncerSink {
  textContent: string | null;
}

/** The least time between two announcements while a timeline plays. */
export const PLAYING_GAP_MS = 1000;
/** A key held down repeats every ~30 ms: steps by hand are announced at most this often (the last one always). */
export const HAND_GAP_MS = 250;

export class Announcer<Sink extends AnnouncerSink = AnnouncerSink> {
  private lastAt = -Infinity;
  private pending: string | null = null;
  private timer: ReturnType<typeof setTimeout> | 0 = 0;

  /** `root`: the live region (the page makes it: app.ts); `now`: the clock (performance.now by default). */
  constructor(
    readonly root: Sink,
    private readonly now: () => number = () => performance.now(),
  ) {}

  /** Announces `text` now (a pause, an answer to a request), dropping anything still waiting. */
  say(text: string): void {
    this.cancel();
    this.write(text);
  }

  /** Announces `text` once at least `gapMs` have passed since the last announcement (at once if they have). */
  soon(text: string, gapMs: number): void {
    const wait = this.lastAt + gapMs - this.now();
    if (wait <= 0 && this.timer === 0) {
      this.write(text);
      return;
    }
    this.pending = text;
    if (this.timer === 0) this.schedule(gapMs);
  }

  /** Drops a waiting announcement (the timeline it was about is gone). */
  cancel(): void {
    if (this.timer !== 0) clearTimeout(this.timer);
    this.timer = 0;
    this.pending = null;
  }

  private schedule(gapMs: number): void {
    const wait = Math.max(0, this.lastAt + gapMs - this.now());
    this.timer = setTimeout(() => {
      this.timer = 0;
      // A timer can fire a fraction of a millisecond early by performance.now(): wait out the rest.
      if (this.now() - this.lastAt < gapMs) {
        this.schedule(gapMs);
        return;
      }
      const text = this.pending;
      this.pending = null;
      if (text !== null) this.write(text);
    }, wait);
  }

  private write(text: string): void {
    this.lastAt = this.now();
    // The same sentence twice would not be read again: a trailing no-break space makes it a change.
    this.root.textContent = this.root.textContent === text ? `${text}\u00a0` : text;
  }
}
