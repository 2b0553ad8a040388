/**
 * The screen reader's live region is written sparingly: a step by hand or a pause at once, at most once a second
 * while playing, the latest sentence winning. Checked on a fake clock against the rule itself (the gaps between
 * the writes, counted here), for a playback of 60 steps a second.
 */
import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import { Announcer, PLAYING_GAP_MS } from '../../src/ui/announcer';

describe('announcer', () => {
  beforeEach(() => vi.useFakeTimers());
  afterEach(() => vi.useRealTimers());

  /** An announcer on the fake clock, and the log of its writes: [time, text]. */
  function setup() {
    const writes: [number, string][] = [];
    let text: string | null = '';
    const sink = {
      get textContent() {
        return text;
      },
      set textContent(v: string | null) {
        text = v;
        writes.push([Date.now(), v ?? '']);
      },
    };
    return { a: new Announcer(sink, () => Date.now()), writes };
  }

  it('says a sentence at once when nothing was said lately', () => {
    const { a, writes } = setup();
    a.soon('Step 1', PLAYING_GAP_MS);
    expect(writes.map((w) => w[1])).toEqual(['Step 1']);
  });

  it('while playing at 60 steps a second, writes at most once a second, and the last step is said', () => {
    const { a, writes } = setup();
    const t0 = Date.now();
    for (let k = 0; k < 300; k++) {
      a.soon(`Step ${k}`, PLAYING_GAP_MS);
      vi.advanceTimersByTime(1000 / 60);
    }
    vi.advanceTimersByTime(2000);
    const elapsed = 300 * (1000 / 60);
    // One at the start, then one per second at most: 5 s of playback gives at most 6 writes.
    expect(writes.length).toBeLessThanOrEqual(Math.floor(elapsed / PLAYING_GAP_MS) + 1);
    expect(writes.length).toBeGreaterThanOrEqual(4);
    for (let i = 1; i < writes.length; i++) expect(writes[i][0] - writes[i - 1][0]).toBeGreaterThanOrEqual(1000);
    expect(writes[0]).toEqual([t0, 'Step 0']);
    // Nothing queued up behind the playback: the last write is the last step.
    expect(writes[writes.length - 1][1]).toBe('Step 299');
  });

  it('a pause is said at once and drops what was waiting', () => {
    const { a, writes } = setup();
    a.soon('Step 1', PLAYING_GAP_MS);
    vi.advanceTimersByTime(100);
    a.soon('Step 7', PLAYING_GAP_MS);
    a.say('Paused. Step 7');
    vi.advanceTimersByTime(3000);
    expect(writes.map((w) => w[1])).toEqual(['Step 1', 'Paused. Step 7']);
  });

  it('the same sentence twice is still a change (so it is read again)', () => {
    const { a, writes } = setup();
    a.say('Describe');
    a.say('Describe');
    expect(writes.length).toBe(2);
    expect(writes[0][1]).not.toBe(writes[1][1]);
  });
});
