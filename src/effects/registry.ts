/**
 * The page-side list of effects: scene effect id -> a dynamic import of its page module (types.ts explains the
 * framework). Nothing here imports an effect's code eagerly: the bundler splits each into its own chunk, fetched
 * only when a scene on screen declares the effect.
 */
import type { SceneEffect } from '../scenes/registry';
import type { EffectModule } from './types';

export const EFFECT_MODULES: Partial<Record<SceneEffect, () => Promise<EffectModule>>> = {
  motion: async () => (await import('./motion/motion-effect')).motionEffect,
  collision: async () => (await import('./collision/collision-effect')).collisionEffect,
  culling: async () => (await import('./culling/culling-effect')).cullingEffect,
  nearest: async () => (await import('./nearest/nearest-effect')).nearestEffect,
  instancing: async () => (await import('./instances/instances-effect')).instancesEffect,
};

/** The declared effects that have a module to load (in declaration order). */
export function loadableEffects(effects: Iterable<SceneEffect>): SceneEffect[] {
  return [...effects].filter((e) => EFFECT_MODULES[e] !== undefined);
}
