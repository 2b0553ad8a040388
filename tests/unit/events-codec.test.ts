/**
 * Encoding round trips: any sequence of step events written through the struct-of-arrays writer, split across
 * batches of any size, sent over the wire form (buffers transferred by structuredClone) and decoded, gives back
 * the same typed events in the same order.
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import type { StepEvent } from '../../src/app/events';
import {
  BYTES_PER_EVENT,
  EventWriter,
  decodeBatch,
  encodeEvent,
  fromWire,
  toWire,
  wireTransferables,
  type EventBatch,
} from '../../src/worker/event-codec';

const i32 = fc.integer({ min: -1, max: 0x7fffffff });
const nat = fc.integer({ min: 0, max: 0x7fffffff });
const f64 = fc.double();
const axis = fc.integer({ min: 0, max: 2 });
const floats = (n: number) => fc.array(fc.double({ noDefaultInfinity: false }), { minLength: n, maxLength: n });

const buildEvent: fc.Arbitrary<StepEvent> = fc.oneof(
  fc.record({
    kind: fc.constant('node-created' as const),
    node: nat,
    parent: i32,
    depth: nat,
    bounds: floats(6) as unknown as fc.Arbitrary<[number, number, number, number, number, number]>,
    first: nat,
    count: nat,
  }),
  fc.integer({ min: 0, max: 40 }).chain((n) =>
    fc.record({
      kind: fc.constant('split-candidates' as const),
      node: nat,
      axis,
      positions: floats(n).map((a) => Float64Array.from(a)),
      costs: floats(n).map((a) => Float64Array.from(a)),
    }),
  ),
  fc.record({
    kind: fc.constant('split-chosen' as const),
    node: nat,
    axis,
    position: f64,
    cost: f64,
    leafCost: f64,
    split: fc.constantFrom('sah' as const, 'median' as const, 'morton' as const, 'fallback-median' as const),
  }),
  fc.record({ kind: fc.constant('leaf-made' as const), node: nat, first: nat, count: nat, depth: nat }),
  fc.record({
    kind: fc.constant('build-done' as const),
    nodes: nat,
    leaves: nat,
    maxDepth: nat,
    sahCost: f64,
    triangles: nat,
  }),
);

const traversalEvent: fc.Arbitrary<StepEvent> = fc.oneof(
  fc.record({
    kind: fc.constant('box-tested' as const),
    node: nat,
    parent: i32,
    hit: fc.boolean(),
    tEnter: f64,
    tExit: f64,
  }),
  fc.record({ kind: fc.constant('child-order' as const), node: nat, first: nat, second: nat }),
  fc.record({ kind: fc.constant('pushed' as const), node: nat, stackDepth: nat }),
  fc.record({ kind: fc.constant('popped' as const), node: nat, stackDepth: nat }),
  fc.record({
    kind: fc.constant('pruned' as const),
    node: nat,
    reason: fc.constantFrom('missed' as const, 'beyond-closest-hit' as const),
    trianglesSkipped: nat,
  }),
  fc.record({ kind: fc.constant('node-entered' as const), node: nat, stackDepth: nat }),
  fc.record({ kind: fc.constant('leaf-entered' as const), node: nat, first: nat, count: nat }),
  fc.record({ kind: fc.constant('triangle-tested' as const), node: nat, prim: nat, hit: fc.boolean(), t: f64 }),
  fc.record({ kind: fc.constant('closest-hit-improved' as const), prim: nat, t: f64, u: f64, v: f64 }),
  fc.record({
    kind: fc.constant('done' as const),
    hit: fc.boolean(),
    prim: i32,
    t: f64,
    u: f64,
    v: f64,
    anyHit: fc.boolean(),
    boxTests: nat,
    triangleTests: nat,
    nodesVisited: nat,
  }),
);

/** Sends a batch the way the worker does: wire form, buffers transferred (the sender's copy is detached). */
function overTheWire(b: EventBatch): EventBatch {
  const wire = toWire(b);
  const received = structuredClone(wire, { transfer: wireTransferables(wire) });
  expect(wire.buffer.byteLength).toBe(0); // transferred, not copied
  return fromWire(received);
}

describe('event encoding', () => {
  it('round-trips any event sequence across batch boundaries', () => {
    fc.assert(
      fc.property(
        fc.array(fc.oneof(buildEvent, traversalEvent), { maxLength: 300 }),
        fc.integer({ min: 1, max: 50 }),
        (events, maxBatch) => {
          const batches: EventBatch[] = [];
          const w = new EventWriter((b) => batches.push(overTheWire(b)), maxBatch);
          for (const e of events) encodeEvent(w, e);
          w.flush();
          expect(w.eventCount).toBe(events.length);
          let next = 0;
          for (const b of batches) {
            expect(b.first).toBe(next);
            expect(b.count).toBeLessThanOrEqual(maxBatch);
            next += b.count;
          }
          expect(batches.flatMap(decodeBatch)).toEqual(events);
        },
      ),
      { numRuns: 200 },
    );
  });

  it('keeps NaN, infinities and negative zero exactly', () => {
    const batches: EventBatch[] = [];
    const w = new EventWriter((b) => batches.push(overTheWire(b)));
    w.boxTested(3, 1, false, NaN, NaN);
    w.triangleTested(4, 9, true, -0);
    w.done(false, -1, Infinity, 0, 0, false, 1, 0, 0);
    w.flush();
    const [box, tri, done] = decodeBatch(batches[0]);
    expect(box).toMatchObject({ kind: 'box-tested', hit: false });
    expect(Number.isNaN((box as { tEnter: number }).tEnter)).toBe(true);
    expect(Object.is((tri as { t: number }).t, -0)).toBe(true);
    expect((done as { t: number }).t).toBe(Infinity);
  });

  it('uses 45 bytes per event plus the extra pool, and grows batches up to the maximum', () => {
    const sizes: number[] = [];
    const w = new EventWriter((b) => sizes.push(b.capacity), 8192);
    for (let i = 0; i < 30000; i++) w.pushed(i, 1);
    w.flush();
    expect(sizes.slice(0, 5)).toEqual([1024, 2048, 4096, 8192, 8192]);
    const b: EventBatch[] = [];
    const w2 = new EventWriter((x) => b.push(x));
    w2.leafMade(1, 2, 3, 4);
    w2.flush();
    expect(b[0].x.buffer.byteLength).toBe(BYTES_PER_EVENT * b[0].capacity);
  });

  it('rejects a malformed batch with a clear error', () => {
    expect(() =>
      fromWire({
        first: 0,
        count: 1,
        capacity: 10,
        buffer: new ArrayBuffer(12),
        extra: new ArrayBuffer(0),
        extraCount: 0,
      }),
    ).toThrow(/expected 450/);
  });
});
