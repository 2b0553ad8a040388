import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { FrameRequests, type FrameRequest } from '../../src/effects/frame-requests';

/**
 * The runner's request ordering against a worker that answers in order. The oracle is what a learner sees: the
 * frame on screen never goes back while nothing asks for an earlier frame, and a query effect that settles paused
 * shows a recording of the frame on screen, made after the last pause or query change.
 */
class Harness {
  readonly r: FrameRequests;
  playing = true;
  out: FrameRequest | null = null;
  drawn: FrameRequest[] = [];
  /** Index in `drawn` up to which the answers predate the last pause or query change. */
  lastChange = 0;
  constructor(records: boolean, frame = 0) {
    this.r = new FrameRequests(records);
    this.r.frame = frame;
  }
  private send(q: FrameRequest | null) {
    if (q) {
      expect(this.out).toBeNull();
      this.out = q;
    }
  }
  tick() {
    if (this.playing) this.send(this.r.tick());
  }
  /** The pause button, a cast or a click: the query may change in the same state change. */
  pause(queryChanged: boolean) {
    if (queryChanged) this.r.recordHere();
    if (this.playing) this.r.recordHere();
    if (queryChanged || this.playing) this.lastChange = this.drawn.length + (this.out ? 1 : 0);
    this.playing = false;
    this.send(this.r.next(false));
  }
  play() {
    this.r.resumed();
    this.playing = true;
    this.send(this.r.next(true));
  }
  queryChanged() {
    if (!this.playing) {
      this.r.recordHere();
      this.lastChange = this.drawn.length + (this.out ? 1 : 0);
    }
    this.send(this.r.next(this.playing));
  }
  answer() {
    const q = this.out;
    if (!q) return;
    this.out = null;
    this.r.answered(q.frame);
    this.drawn.push(q);
    this.send(this.r.next(this.playing));
  }
}

describe('effect frame requests', () => {
  it('a step in flight at the pause lands, and the frame it drew is the one recorded (once)', () => {
    const h = new Harness(true, 41);
    h.tick();
    expect(h.out).toEqual({ type: 'step', frame: 42 });
    h.pause(false);
    expect(h.out).toEqual({ type: 'step', frame: 42 });
    h.answer();
    expect(h.out).toEqual({ type: 'record', frame: 42 });
    h.answer();
    expect(h.out).toBeNull();
    expect(h.drawn.map((d) => d.frame)).toEqual([42, 42]);
  });

  it('a cast (new query and pause in one change) records the frame on screen once, not a step before it', () => {
    const h = new Harness(true, 17);
    h.pause(true);
    expect(h.out).toEqual({ type: 'record', frame: 17 });
    h.answer();
    expect(h.out).toBeNull();
    expect(h.drawn).toEqual([{ type: 'record', frame: 17 }]);
  });

  it('a seek named with the pause records that frame only', () => {
    const r = new FrameRequests(true);
    r.frame = 30;
    r.seek(5);
    r.recordHere();
    expect(r.next(false)).toEqual({ type: 'record', frame: 5 });
    r.answered(5);
    expect(r.next(false)).toBeNull();
    expect(r.busy).toBe(false);
  });

  it('an effect that records nothing sends nothing on a pause', () => {
    const h = new Harness(false, 9);
    h.pause(true);
    expect(h.out).toBeNull();
    expect(h.r.busy).toBe(false);
  });

  it('any interleaving: one request out, the frame never goes back, and a paused query ends on a fresh recording', () => {
    const event = fc.constantFrom('tick', 'pause', 'cast', 'play', 'query', 'answer');
    fc.assert(
      fc.property(fc.boolean(), fc.array(event, { maxLength: 60 }), (records, events) => {
        const h = new Harness(records, 3);
        for (const e of events) {
          if (e === 'tick') h.tick();
          else if (e === 'pause') h.pause(false);
          else if (e === 'cast') h.pause(true);
          else if (e === 'play') h.play();
          else if (e === 'query') h.queryChanged();
          else h.answer();
        }
        // Settle: the worker answers everything, paused (the loop asks for nothing more).
        h.pause(false);
        for (let guard = 0; h.out && guard < 10; guard++) h.answer();
        expect(h.out).toBeNull();
        expect(h.r.busy).toBe(false);
        const frames = h.drawn.map((d) => d.frame);
        for (let i = 1; i < frames.length; i++) expect(frames[i]).toBeGreaterThanOrEqual(frames[i - 1]);
        const last = h.drawn[h.drawn.length - 1];
        if (records) {
          expect(last).toEqual({ type: 'record', frame: h.r.frame });
          // Made after the last pause or query change; a step after it would have moved the scene.
          expect(h.drawn.length - 1).toBeGreaterThanOrEqual(h.lastChange);
          expect(h.drawn.slice(h.lastChange).filter((d) => d.type === 'record')).toHaveLength(1);
        } else {
          expect(h.drawn.every((d) => d.type === 'step')).toBe(true);
        }
      }),
      { numRuns: 500 },
    );
  });
});
