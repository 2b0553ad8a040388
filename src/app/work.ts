/**
 * Pending asynchronous work of the page (a scene load, a ray or build recording, a heatmap), so an embed command
 * can answer only once its effect is on screen: the command changes the state, then waits for idle(). A failure
 * that is not a cancellation is kept with its sequence number, so the command can tell its own failure from an
 * older one.
 */
import { CANCELLED, SUPERSEDED } from '../worker/client';

export class WorkTracker {
  private pending = 0;
  private waiters: (() => void)[] = [];
  private seq = 0;
  private readonly failures: { seq: number; message: string }[] = [];

  /** Counts `promise` as pending until it settles; its failure (not a cancellation) is recorded. */
  track<T>(promise: Promise<T>): Promise<T> {
    this.pending++;
    const done = () => {
      this.pending--;
      if (this.pending === 0) this.wake();
    };
    promise.then(done, (err: unknown) => {
      const message = err instanceof Error ? err.message : String(err);
      if (message !== SUPERSEDED && message !== CANCELLED) this.fail(message);
      done();
    });
    return promise;
  }

  /** Records a failure that did not come from a tracked promise (a refused step, a mode a scene does not allow). */
  fail(message: string): void {
    this.failures.push({ seq: ++this.seq, message });
    if (this.failures.length > 20) this.failures.shift();
  }

  /** A mark to pass to failuresSince(). */
  mark(): number {
    return this.seq;
  }

  failuresSince(mark: number): string[] {
    return this.failures.filter((f) => f.seq > mark).map((f) => f.message);
  }

  get busy(): boolean {
    return this.pending > 0;
  }

  /** Resolves once nothing is pending (work started by the caller's state change is already counted). */
  idle(): Promise<void> {
    // A macrotask first: state listeners may start work from a microtask (a settled promise's continuation).
    return new Promise<void>((resolve) => {
      setTimeout(() => {
        if (this.pending === 0) resolve();
        else this.waiters.push(resolve);
      }, 0);
    }).then(() => (this.pending === 0 ? undefined : this.idle()));
  }

  private wake(): void {
    const w = this.waiters;
    this.waiters = [];
    for (const fn of w) fn();
  }
}
