/**
 * A TraversalRecorder that keeps only tallies (no events): how many subtrees each pruning rule skipped, the
 * triangles they held, and the deepest the explicit stack got. Lesson narration reads these numbers of a run
 * without paying for a full event log. Pure data, no DOM.
 */
import { PRUNE_MISSED, type TraversalRecorder } from './recorder';

export class CountingRecorder implements TraversalRecorder {
  prunedMissed = 0;
  prunedBeyond = 0;
  trianglesSkippedMissed = 0;
  trianglesSkippedBeyond = 0;
  maxStackDepth = 0;
  pushes = 0;
  /** Whether the root box was hit (false also for an empty tree or an invalid ray). */
  rootHit = false;

  reset(): void {
    this.prunedMissed = this.prunedBeyond = 0;
    this.trianglesSkippedMissed = this.trianglesSkippedBeyond = 0;
    this.maxStackDepth = this.pushes = 0;
    this.rootHit = false;
  }

  boxTested(node: number, parent: number, hit: boolean): void {
    if (parent === -1 && node === 0) this.rootHit = hit;
  }
  childOrder(_node: number, _first: number, _second: number): void {}
  pushed(_node: number, stackDepth: number): void {
    this.pushes++;
    if (stackDepth > this.maxStackDepth) this.maxStackDepth = stackDepth;
  }
  popped(): void {}
  pruned(_node: number, reason: number, trianglesSkipped: number): void {
    if (reason === PRUNE_MISSED) {
      this.prunedMissed++;
      this.trianglesSkippedMissed += trianglesSkipped;
    } else {
      this.prunedBeyond++;
      this.trianglesSkippedBeyond += trianglesSkipped;
    }
  }
  nodeEntered(_node: number, _stackDepth: number): void {}
  leafEntered(_node: number, _first: number, _count: number): void {}
  triangleTested(): void {}
  closestHitImproved(): void {}
  done(): void {}
}
