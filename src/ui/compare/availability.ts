/**
 * Whether the comparison mode is offered on a scene, and when not, why (said under the mode switch). The mode
 * traces rays through a still mesh, so it needs a scene that declares rays. A scene that moves (its tree is
 * refitted or rebuilt every frame in its effect) is measured at rest through the still scene of the same geometry,
 * when the gallery has one: the reason links to it.
 */
import { SCENES, type SceneDescription, type SceneEffect } from '../../scenes/registry';

export type CompareAvailability =
  { offered: true } | { offered: false; reason: string; stillScene: { id: string; title: string } | null };

const sameSource = (a: SceneDescription['source'], b: SceneDescription['source']): boolean =>
  JSON.stringify(a) === JSON.stringify(b);

/** `scene`: the gallery description on screen (undefined for a dropped file, which is always a still mesh). */
export function compareAvailability(
  scene: SceneDescription | undefined,
  effects: ReadonlySet<SceneEffect>,
): CompareAvailability {
  if (effects.has('rays')) return { offered: true };
  const still = scene
    ? SCENES.find((s) => s.id !== scene.id && s.effects.includes('rays') && sameSource(s.source, scene.source))
    : undefined;
  const what = effects.has('motion')
    ? 'this scene moves (its tree is refitted or rebuilt every frame), and the comparison times builds and rays on a still mesh'
    : `this scene declares no rays (only ${[...effects].join(', ') || 'nothing'}), and the comparison times rays`;
  return {
    offered: false,
    reason: `Compare knobs is not offered here: ${what}.${still ? ` The same mesh at rest: ${still.title}.` : ''}`,
    stillScene: still ? { id: still.id, title: still.title } : null,
  };
}
