/**
 * Which of a tree's boxes are drawn, as plain arithmetic over the BoxSet (no three.js, no DOM): the depth range, the
 * leaves-only switch and the `only` flags turned into instance ranges. The renderer's BoxLines draws these ranges;
 * the page keeps its own BoxSelection over the same BoxSet for picking and for what it says is drawn, so neither has
 * to ask the other (the renderer may run in a worker: src/view/render-core.ts).
 *
 * The BoxSet is in draw order (src/worker/boxes.ts): by depth, inner nodes before leaves within a depth, so a depth
 * range, or its leaves, is one contiguous instance range per level.
 */
import type { BoxSet } from '../worker/protocol';

/** Which boxes are drawn. `only` (indexed by node id) keeps just the flagged nodes when given. */
export interface BoxFilter {
  minDepth: number;
  maxDepth: number;
  leavesOnly: boolean;
  only: Uint8Array | null;
}

/** One draw: `count` instances from box `start` of the full BoxSet ('all') or of the compact subset. */
export interface InstanceRange {
  depth: number;
  buffer: 'all' | 'subset';
  start: number;
  count: number;
}

/** The parts of a BoxSet the drawing needs (the renderer gets no topology). */
export type DrawnBoxSet = Pick<BoxSet, 'bounds' | 'nodeIds' | 'depthStart' | 'leafStart' | 'isLeaf'>;

export class BoxSelection {
  private filter: BoxFilter;

  constructor(readonly boxes: DrawnBoxSet) {
    this.filter = { minDepth: 0, maxDepth: this.maxDepth, leavesOnly: false, only: null };
  }

  /** The deepest level present. */
  get maxDepth(): number {
    return this.boxes.depthStart.length - 2;
  }

  setFilter(filter: BoxFilter): void {
    this.filter = { ...filter };
  }

  getFilter(): BoxFilter {
    return { ...this.filter };
  }

  /** True when box index b (at depth `depth`) passes the filter. */
  passes(b: number, depth: number): boolean {
    const f = this.filter;
    if (depth < f.minDepth || depth > f.maxDepth) return false;
    if (f.leavesOnly && this.boxes.isLeaf[b] === 0) return false;
    if (f.only !== null && f.only[this.boxes.nodeIds[b]] !== 1) return false;
    return true;
  }

  /** The depth range clamped to the levels present: [lo, hi) of levels. */
  levelSpan(): [number, number] {
    const levels = this.boxes.depthStart.length - 1;
    const lo = Math.max(0, Math.min(Math.floor(this.filter.minDepth), levels));
    const hi = Math.max(lo, Math.min(Math.floor(this.filter.maxDepth) + 1, levels));
    return [lo, hi];
  }

  /**
   * The ranges of the full list drawn per level (no `only` filter: no per-box work at all), or, with `only`, the
   * ranges of the compact subset (the passing boxes copied in order, level by level), empty levels included.
   */
  ranges(): InstanceRange[] {
    const { depthStart, leafStart } = this.boxes;
    const [lo, hi] = this.levelSpan();
    const out: InstanceRange[] = [];
    if (this.filter.only === null) {
      for (let d = lo; d < hi; d++) {
        const start = this.filter.leavesOnly ? leafStart[d] : depthStart[d];
        out.push({ depth: d, buffer: 'all', start, count: depthStart[d + 1] - start });
      }
      return out;
    }
    let k = 0;
    for (let d = lo; d < hi; d++) {
      const start = k;
      for (let b = depthStart[d]; b < depthStart[d + 1]; b++) if (this.passes(b, d)) k++;
      out.push({ depth: d, buffer: 'subset', start, count: k - start });
    }
    return out;
  }

  /** Node ids drawn by these ranges (the subset holds the passing boxes in order). */
  nodeIdsOf(ranges: readonly InstanceRange[]): number[] {
    const out: number[] = [];
    const { nodeIds, depthStart } = this.boxes;
    for (const r of ranges) {
      if (r.buffer === 'all') {
        for (let k = 0; k < r.count; k++) out.push(nodeIds[r.start + k]);
      } else {
        for (let b = depthStart[r.depth]; b < depthStart[r.depth + 1]; b++)
          if (this.passes(b, r.depth)) out.push(nodeIds[b]);
      }
    }
    return out;
  }
}
