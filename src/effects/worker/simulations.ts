/**
 * The worker-side list of effect simulations: name -> a dynamic import of its factory (see ../types.ts). The effect
 * worker imports a simulation's code only when the page starts that effect.
 */
import type { EffectSimulationFactory } from '../types';

export const SIMULATIONS: Record<string, () => Promise<EffectSimulationFactory>> = {
  motion: async () => (await import('../motion/motion-sim')).createMotionSimulation,
  collision: async () => (await import('../collision/collision-sim')).createCollisionSimulation,
  culling: async () => (await import('../culling/culling-sim')).createCullingSimulation,
  nearest: async () => (await import('../nearest/nearest-sim')).createNearestSimulation,
  instancing: async () => (await import('../instances/instances-sim')).createInstancingSimulation,
};
