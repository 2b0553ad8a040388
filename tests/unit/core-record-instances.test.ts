/**
 * The recorded two-level traversal (src/core/record/instances.ts) against two independent oracles: the brute-force
 * intersection of the world ray with every transformed triangle (instance-helpers.ts) for the answer, and the fast
 * path (closestHitInstances) for the counts and for the instances entered, which its onEnterInstance hook reports in
 * walk order with the object-space ray. Random scenes have rotated, non-uniformly scaled and mirrored instances.
 * The event stream itself is checked for coherence: every BLAS walk is bracketed by its instance's enter and leave,
 * TLAS box tests plus BLAS box tests add up to the counted total, and the enter event carries the object-space ray.
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import type { Ray } from '../../src/core/index';
import type { InstanceScene } from '../../src/core/instances';
import { closestHitInstances, type InstanceCounters, type InstanceHit } from '../../src/core/query/instances';
import { recordInstanceTraversal, type InstanceRecorder } from '../../src/core/record/instances';
import type { TraversalRecorder } from '../../src/core/record/recorder';
import { aimedRay, freeRay, oracleClosest, sceneArb } from './instance-helpers';

const newHit = (): InstanceHit => ({ t: 0, prim: 0, instance: 0, u: 0, v: 0 });
const zero = (): InstanceCounters => ({ boxTests: 0, triangleTests: 0, nodesVisited: 0, instanceTests: 0 });

interface Log {
  events: string[];
  entered: { instance: number; ray: Ray }[];
  tlasBoxes: number;
  blasBoxes: number;
  blasTriangles: number;
  done: { hit: boolean; instance: number; prim: number; t: number; counters: InstanceCounters } | null;
}

function recorder(log: Log): InstanceRecorder {
  const level = (name: 'tlas' | 'blas'): TraversalRecorder => ({
    boxTested: () => {
      if (name === 'tlas') log.tlasBoxes++;
      else log.blasBoxes++;
      log.events.push(`${name}:box`);
    },
    childOrder: () => log.events.push(`${name}:order`),
    pushed: () => log.events.push(`${name}:push`),
    popped: () => log.events.push(`${name}:pop`),
    pruned: () => log.events.push(`${name}:prune`),
    nodeEntered: () => log.events.push(`${name}:node`),
    leafEntered: () => log.events.push(`${name}:leaf`),
    triangleTested: () => {
      if (name === 'tlas') throw new Error('the TLAS tests no triangle');
      log.blasTriangles++;
      log.events.push('blas:tri');
    },
    closestHitImproved: () => log.events.push(`${name}:best`),
    done: () => {
      if (name === 'tlas') throw new Error('the TLAS walk ends through rec.done, not its recorder');
      log.events.push('blas:done');
    },
  });
  return {
    tlas: level('tlas'),
    blas: level('blas'),
    instanceEntered: (instance, _blas, ray) => {
      log.entered.push({ instance, ray: { ...ray } });
      log.events.push('enter');
    },
    instanceLeft: () => log.events.push('leave'),
    done: (hit, instance, prim, t, counters) => (log.done = { hit, instance, prim, t, counters: { ...counters } }),
  };
}

function check(scene: InstanceScene, ray: Ray): boolean {
  const fast = newHit();
  const fastCounters = zero();
  const fastEntered: { instance: number; ray: Ray }[] = [];
  const found = closestHitInstances(scene, ray, fast, {
    counters: fastCounters,
    onEnterInstance: (instance, r) => fastEntered.push({ instance, ray: { ...r } }),
  });
  const log: Log = { events: [], entered: [], tlasBoxes: 0, blasBoxes: 0, blasTriangles: 0, done: null };
  const hit = newHit();
  const counters = zero();
  const got = recordInstanceTraversal(scene, ray, hit, recorder(log), { counters });
  // Same answer, same counts, the same instances entered with the same object-space rays as the fast path.
  expect(got).toBe(found);
  expect(hit).toEqual(fast);
  expect(counters).toEqual(fastCounters);
  expect(log.entered).toEqual(fastEntered);
  expect(log.done).toEqual({ hit: found, instance: hit.instance, prim: hit.prim, t: hit.t, counters });
  expect(log.tlasBoxes + log.blasBoxes).toBe(counters.boxTests);
  expect(log.blasTriangles).toBe(counters.triangleTests);
  expect(log.entered.length).toBe(counters.instanceTests);
  // Each BLAS walk sits between its enter and leave, and ends with its own done.
  let inside = false;
  for (const e of log.events) {
    if (e === 'enter') {
      expect(inside).toBe(false);
      inside = true;
    } else if (e === 'leave') {
      expect(inside).toBe(true);
      inside = false;
    } else expect(e.startsWith('blas:')).toBe(inside);
  }
  expect(inside).toBe(false);
  // And the answer is brute force's wherever brute force can call it.
  const want = oracleClosest(scene, ray);
  if (want.ambiguous) return false;
  expect([hit.instance, hit.prim]).toEqual([want.instance, want.prim]);
  if (want.instance >= 0) expect(Math.abs(hit.t - want.t)).toBeLessThanOrEqual(1e-9 * Math.max(1, want.t));
  return true;
}

describe('recorded two-level traversal', () => {
  it('equals the fast path (answer, counts, instances entered) and brute force, on random scenes and rays', () => {
    let robust = 0;
    let entered = 0;
    fc.assert(
      fc.property(
        sceneArb,
        fc.array(fc.integer({ min: 1, max: 1e9 }), { minLength: 3, maxLength: 8 }),
        (scene, seeds) => {
          for (const s of seeds) {
            const ray = s % 3 === 0 ? freeRay(s) : aimedRay(scene, s);
            if (check(scene, ray)) robust++;
            const c = zero();
            closestHitInstances(scene, ray, newHit(), { counters: c });
            entered += c.instanceTests;
          }
        },
      ),
      { numRuns: 60, seed: 2121 },
    );
    expect(robust).toBeGreaterThan(100);
    expect(entered).toBeGreaterThan(100);
  });

  it('a ray that misses the TLAS root records one box test and nothing else', () => {
    fc.assert(
      fc.property(sceneArb, (scene) => {
        const ray: Ray = { ox: 1e4, oy: 1e4, oz: 1e4, dx: 1, dy: 0, dz: 0, tMin: 0, tMax: Infinity };
        const log: Log = { events: [], entered: [], tlasBoxes: 0, blasBoxes: 0, blasTriangles: 0, done: null };
        expect(recordInstanceTraversal(scene, ray, newHit(), recorder(log))).toBe(false);
        expect(log.events).toEqual(['tlas:box', 'tlas:prune']);
        expect(log.done!.counters).toEqual({ boxTests: 1, triangleTests: 0, nodesVisited: 0, instanceTests: 0 });
      }),
      { numRuns: 10, seed: 7 },
    );
  });
});
