/**
 * The "Instances" mode: offered only by scenes that declare the instancing effect (the tumbling instances). Like the
 * Motion mode it hands the scene to the effects framework (src/effects/instances); on top, it gives the player the
 * effect's recorded ray (the state's ray, traced through the two-level BVH at the frame on screen, every step
 * recorded: TLAS boxes, each instance entered with its transform, the BLAS walk inside) and draws its current step.
 */
import type { EffectTimeline } from '../../effects/types';
import { MotionMode } from './motion-mode';
import { registerMode, type DrawFrame, type ModeContext } from './registry';

class InstancesMode extends MotionMode {
  constructor(ctx: ModeContext) {
    super(ctx, 'instancing', 'Instances');
  }

  timeline(): EffectTimeline | null {
    return this.runner?.view?.timeline?.() ?? null;
  }

  ensureTimeline(): Promise<void> {
    return this.ctx.work.idle();
  }

  describeStep(k: number): string {
    return this.runner?.view?.describeStep?.(k) ?? '';
  }

  override draw(frame: DrawFrame): number {
    super.draw(frame);
    return this.runner?.view?.drawStep?.(frame) ?? -1;
  }
}

registerMode({
  id: 'instances',
  label: 'Instances',
  order: 6,
  needs: 'instancing',
  create: (ctx) => new InstancesMode(ctx),
});
