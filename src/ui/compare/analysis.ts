/**
 * What the comparison's charts show, computed from the measured rows (pure: no DOM, unit tested): the Pareto
 * frontier of build time against trace cost, and the lower envelope of "total time for N rays" lines
 * (build + N x per-ray cost) with the ray budgets where the fastest configuration changes.
 */

export interface Point {
  id: string;
  x: number;
  y: number;
}

/**
 * Points no other point dominates (another is at least as good on both axes and better on one; smaller is better),
 * sorted by x. Points with a non-finite coordinate are left out.
 */
export function paretoFrontier<P extends Point>(points: readonly P[]): P[] {
  const ok = points.filter((p) => Number.isFinite(p.x) && Number.isFinite(p.y));
  const sorted = ok.slice().sort((a, b) => a.x - b.x || a.y - b.y);
  const out: P[] = [];
  let bestY = Infinity;
  for (const p of sorted) {
    if (p.y < bestY) {
      // Same x as the previous frontier point with a smaller y cannot happen (sorted by y within equal x).
      out.push(p);
      bestY = p.y;
    }
  }
  return out;
}

/** A configuration as a line: total ms = buildMs + rays * msPerRay. */
export interface CostLine {
  id: string;
  label: string;
  buildMs: number;
  msPerRay: number;
}

export interface EnvelopePiece {
  line: CostLine;
  /** Ray budget range [from, to] where this line is the lowest. */
  from: number;
  to: number;
}

export interface Crossover {
  rays: number;
  totalMs: number;
  /** The faster configuration below and above this ray budget. */
  before: CostLine;
  after: CostLine;
}

const total = (l: CostLine, n: number): number => l.buildMs + n * l.msPerRay;

/**
 * The lowest line over ray budgets [nMin, nMax] (lines are straight in N, so the envelope is convex and each line
 * holds at most one interval); ties go to the earlier line. Returns the pieces and the crossovers between them.
 */
export function lowerEnvelope(
  lines: readonly CostLine[],
  nMin = 1,
  nMax = 1e8,
): { pieces: EnvelopePiece[]; crossovers: Crossover[] } {
  const valid = lines.filter((l) => Number.isFinite(l.buildMs) && Number.isFinite(l.msPerRay));
  if (valid.length === 0) return { pieces: [], crossovers: [] };
  const pieces: EnvelopePiece[] = [];
  const crossovers: Crossover[] = [];
  let n = nMin;
  let cur = lowestAt(valid, n);
  for (;;) {
    // The next budget where another line (with a smaller slope) goes under the current one.
    let next = Infinity;
    let who: CostLine | null = null;
    for (const l of valid) {
      if (l === cur || l.msPerRay >= cur.msPerRay) continue;
      const x = (l.buildMs - cur.buildMs) / (cur.msPerRay - l.msPerRay);
      if (x > n && (x < next || (x === next && who && l.msPerRay < who.msPerRay))) {
        next = x;
        who = l;
      }
    }
    if (!who || next >= nMax) {
      pieces.push({ line: cur, from: n, to: nMax });
      break;
    }
    pieces.push({ line: cur, from: n, to: next });
    crossovers.push({ rays: next, totalMs: total(cur, next), before: cur, after: who });
    cur = who;
    n = next;
  }
  return { pieces, crossovers };
}

function lowestAt(lines: readonly CostLine[], n: number): CostLine {
  let best = lines[0];
  for (const l of lines) {
    const d = total(l, n) - total(best, n);
    if (d < 0 || (d === 0 && l.msPerRay < best.msPerRay)) best = l;
  }
  return best;
}

/** Log-spaced ray budgets from nMin to nMax, `perDecade` per power of ten (both ends included). */
export function rayBudgets(nMin = 1, nMax = 1e8, perDecade = 8): number[] {
  const a = Math.log10(nMin),
    b = Math.log10(nMax);
  const steps = Math.max(1, Math.round((b - a) * perDecade));
  return Array.from({ length: steps + 1 }, (_, i) => 10 ** (a + ((b - a) * i) / steps));
}

export function totalMs(line: CostLine, rays: number): number {
  return total(line, rays);
}
