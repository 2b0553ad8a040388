/**
 * The comparison charts' geometry against brute force: the Pareto frontier (a point is on it exactly when no other
 * point dominates it) and the lower envelope of total-time lines (the winner at every sampled ray budget, found by
 * trying every line, equals the envelope's piece there; crossovers are where two lines are equal).
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { lowerEnvelope, paretoFrontier, rayBudgets, totalMs, type CostLine } from '../../src/ui/compare/analysis';

const pts = fc.array(fc.record({ x: fc.integer({ min: 1, max: 20 }), y: fc.integer({ min: 1, max: 20 }) }), {
  minLength: 1,
  maxLength: 25,
});

describe('compare chart analysis', () => {
  it('the Pareto frontier holds exactly the points nothing dominates (one per duplicate)', () => {
    fc.assert(
      fc.property(pts, (raw) => {
        const points = raw.map((p, i) => ({ id: String(i), ...p }));
        const front = paretoFrontier(points);
        const dominated = (p: { x: number; y: number }) =>
          points.some((q) => q.x <= p.x && q.y <= p.y && (q.x < p.x || q.y < p.y));
        const expected = new Set(points.filter((p) => !dominated(p)).map((p) => `${p.x},${p.y}`));
        expect(new Set(front.map((p) => `${p.x},${p.y}`))).toEqual(expected);
        expect(front.length).toBe(expected.size);
        for (let i = 1; i < front.length; i++) expect(front[i].x).toBeGreaterThan(front[i - 1].x);
      }),
    );
  });

  it('the lower envelope is the brute-force winner at every ray budget, crossovers where lines meet', () => {
    const line = fc.record({
      b: fc.double({ min: 0.01, max: 1000, noNaN: true }),
      s: fc.double({ min: 1e-7, max: 1e-2, noNaN: true }),
    });
    fc.assert(
      fc.property(fc.array(line, { minLength: 1, maxLength: 10 }), (raw) => {
        const lines: CostLine[] = raw.map((l, i) => ({ id: String(i), label: String(i), buildMs: l.b, msPerRay: l.s }));
        const { pieces, crossovers } = lowerEnvelope(lines);
        expect(pieces[0].from).toBe(1);
        expect(pieces.at(-1)!.to).toBe(1e8);
        for (const n of rayBudgets(1, 1e8, 6)) {
          const piece = pieces.find((p) => p.from <= n && n <= p.to)!;
          const best = Math.min(...lines.map((l) => totalMs(l, n)));
          expect(totalMs(piece.line, n)).toBeLessThanOrEqual(best * (1 + 1e-9) + 1e-9);
        }
        for (const c of crossovers) {
          expect(totalMs(c.before, c.rays)).toBeCloseTo(totalMs(c.after, c.rays), 6);
          expect(c.after.msPerRay).toBeLessThan(c.before.msPerRay);
        }
      }),
    );
  });

  it('two lines: the cheap build wins small budgets, the cheap trace big ones, crossing at (b2-b1)/(s1-s2)', () => {
    const fastBuild = { id: 'a', label: 'a', buildMs: 1, msPerRay: 1e-3 };
    const fastTrace = { id: 'b', label: 'b', buildMs: 11, msPerRay: 0.5e-3 };
    const { pieces, crossovers } = lowerEnvelope([fastTrace, fastBuild]);
    expect(pieces.map((p) => p.line.id)).toEqual(['a', 'b']);
    expect(crossovers[0].rays).toBeCloseTo(20000, 6);
  });
});
