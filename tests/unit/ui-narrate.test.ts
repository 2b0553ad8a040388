/** The narration and the prune label say what happened with the event's own numbers. */
import { describe, expect, it } from 'vitest';
import { describeBuildEvent, describeTraversalEvent, formatT, prunedLabel } from '../../src/ui/narrate';

describe('narration', () => {
  it('labels pruned subtrees with the count and the reason', () => {
    expect(prunedLabel(12345, 'missed')).toBe('pruned: 12,345 triangles skipped (missed)');
    expect(prunedLabel(1, 'beyond-closest-hit')).toBe('pruned: 1 triangle skipped (beyond closest hit)');
  });

  it('describes traversal steps', () => {
    expect(
      describeTraversalEvent({ kind: 'box-tested', node: 4, parent: 3, hit: true, tEnter: 0.5, tExit: 1.25 }),
    ).toBe('Test box of node 4: hit — the ray is inside it from t = 0.500 to 1.250.');
    expect(
      describeTraversalEvent({ kind: 'box-tested', node: 9, parent: 3, hit: false, tEnter: NaN, tExit: NaN }),
    ).toMatch(/^Test box of node 9: miss/);
    expect(
      describeTraversalEvent({ kind: 'pruned', node: 7, reason: 'beyond-closest-hit', trianglesSkipped: 2048 }),
    ).toContain('its 2,048 triangles cannot be nearer');
    expect(describeTraversalEvent({ kind: 'leaf-entered', node: 2, first: 0, count: 1 })).toBe(
      'Visit leaf 2: test its 1 triangle one by one.',
    );
    const done = describeTraversalEvent({
      kind: 'done',
      hit: true,
      prim: 17,
      t: 3,
      u: 0,
      v: 0,
      anyHit: false,
      boxTests: 1200,
      triangleTests: 8,
      nodesVisited: 30,
    });
    expect(done).toBe('Done: closest hit is triangle 17 at t = 3.000, after 1,200 box tests and 8 triangle tests.');
  });

  it('describes build steps', () => {
    expect(
      describeBuildEvent({
        kind: 'split-chosen',
        node: 3,
        axis: 1,
        position: 0.25,
        cost: 10.5,
        leafCost: 20,
        split: 'sah',
      }),
    ).toBe('Split node 3 along y at 0.250: SAH cost 10.50 expected tests per ray, against 20.00 as a leaf.');
    expect(
      describeBuildEvent({
        kind: 'split-chosen',
        node: 3,
        axis: 2,
        position: 1,
        cost: NaN,
        leafCost: NaN,
        split: 'median',
      }),
    ).toBe('Split node 3 at the median along z (1.000).');
    expect(describeBuildEvent({ kind: 'leaf-made', node: 5, first: 0, count: 4, depth: 3 })).toBe(
      'Node 5 becomes a leaf with 4 triangles.',
    );
  });

  it('formats distances compactly', () => {
    expect(formatT(Infinity)).toBe('∞');
    expect(formatT(0)).toBe('0.000');
    expect(formatT(1e-5)).toBe('1.00e-5');
    expect(formatT(123456)).toBe('1.23e+5');
  });
});
