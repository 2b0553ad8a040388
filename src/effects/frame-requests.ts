/**
 * Which frame the effect runner asks its worker for next: one request in flight at a time, each answer drawn. Kept
 * apart from the runner (no DOM, no worker) so the ordering of a pause against a step in flight is unit-tested.
 *
 * A query effect records the frame it pauses on. That frame is the one on screen when the record is SENT, not when
 * the pause happened: a step asked for before the pause still lands and is drawn, and recording the frame before it
 * would move the scene back a frame under the learner. A pause that comes in the same state change as the query (a
 * cast pauses) cannot name the frame either: the state's motionFrame is not written while playing.
 */
export interface FrameRequest {
  type: 'step' | 'record';
  frame: number;
}

export class FrameRequests {
  private inFlight = false;
  /** A frame asked for out of sequence (a link, a lesson, the embed API), sent when none is in flight. */
  private seekTo = -1;
  /** Query effects, paused: the frame on screen is to be recorded once nothing is in flight. */
  private recordOnScreen = false;
  /** The frame on screen (the last one answered). */
  frame = 0;

  constructor(private readonly records: boolean) {}

  /** A frame is asked for and not drawn yet. */
  get busy(): boolean {
    return this.inFlight || this.seekTo >= 0 || this.recordOnScreen;
  }

  /** Go to frame k (recorded if paused, for a query effect). */
  seek(k: number): void {
    this.seekTo = k;
  }

  /** A query effect paused, or its query changed while paused: record the frame on screen (unless a seek names one). */
  recordHere(): void {
    if (this.records && this.seekTo < 0) this.recordOnScreen = true;
  }

  /** Playing again: a pending record of a paused frame is moot (every played frame carries its query). */
  resumed(): void {
    this.recordOnScreen = false;
  }

  /** The request to send now, if any (nothing while one is in flight). */
  next(playing: boolean): FrameRequest | null {
    if (this.inFlight) return null;
    const record = this.records && !playing;
    let frame: number;
    if (this.seekTo >= 0) {
      frame = this.seekTo;
      this.seekTo = -1;
    } else if (this.recordOnScreen && record) frame = this.frame;
    else return null;
    // A recorded seek records the frame it lands on: no second record after it.
    if (record) this.recordOnScreen = false;
    this.inFlight = true;
    return { type: record ? 'record' : 'step', frame };
  }

  /** The frame loop's tick: a pending seek first, else the next frame. */
  tick(): FrameRequest | null {
    if (this.inFlight) return null;
    if (this.seekTo >= 0) return this.next(true);
    this.inFlight = true;
    return { type: 'step', frame: this.frame + 1 };
  }

  /** The frame on screen drawn again live (a dragged point), unless a request is out. */
  again(): FrameRequest | null {
    if (this.inFlight) return null;
    this.inFlight = true;
    return { type: 'step', frame: this.frame };
  }

  /** An answer arrived: frame k is on screen (or, k < 0, the request was refused and the last frame stays). */
  answered(k: number): void {
    this.inFlight = false;
    if (k >= 0) this.frame = k;
  }
}
