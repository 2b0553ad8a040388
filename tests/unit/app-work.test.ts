/**
 * The pending-work tracker the embed API waits on (src/app/work.ts): idle() resolves only once every tracked
 * promise, including work started by a settling one, has settled; failures are kept by sequence, cancellations
 * are not failures. Oracle: the order of events written down by hand.
 */
import { describe, expect, it } from 'vitest';
import { WorkTracker } from '../../src/app/work';
import { CANCELLED, SUPERSEDED } from '../../src/worker/client';

const later = <T>(ms: number, v: T) => new Promise<T>((r) => setTimeout(() => r(v), ms));
const failLater = (ms: number, m: string) => new Promise((_, rej) => setTimeout(() => rej(new Error(m)), ms));

describe('WorkTracker', () => {
  it('idle() waits for every tracked promise, and for work a settling one starts', async () => {
    const work = new WorkTracker();
    const log: string[] = [];
    work.track(
      later(20, 'a').then(() => {
        log.push('a');
        work.track(later(20, 'b').then(() => log.push('b')));
      }),
    );
    await work.idle();
    log.push('idle');
    expect(log).toEqual(['a', 'b', 'idle']);
    expect(work.busy).toBe(false);
  });

  it('idle() with nothing pending resolves at once (after the current task)', async () => {
    const work = new WorkTracker();
    await expect(work.idle()).resolves.toBeUndefined();
  });

  it('records failures after a mark, but not cancellations or replacements', async () => {
    const work = new WorkTracker();
    work.fail('old');
    const mark = work.mark();
    work.track(failLater(5, 'the file is broken')).catch(() => undefined);
    work.track(failLater(5, CANCELLED)).catch(() => undefined);
    work.track(failLater(5, SUPERSEDED)).catch(() => undefined);
    await work.idle();
    expect(work.failuresSince(mark)).toEqual(['the file is broken']);
    expect(work.failuresSince(0)).toEqual(['old', 'the file is broken']);
  });
});
