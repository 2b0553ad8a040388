/**
 * The app controls a lesson step may enable, by name. A step lists the ones the learner may use; the lesson UI
 * disables the others while the step is shown, so a lesson cannot be derailed by a control it does not explain.
 * The selectors name data-testid attributes the app's panels carry.
 */
export const CONTROLS = {
  /** Casting and editing the ray (the ray panel, clicking the mesh). */
  ray: { label: 'ray controls', selector: '.ray-controls' },
  /** The step player (play, step, scrub). */
  player: { label: 'step player', selector: '.player' },
  /** The mode switch (ray, build, heatmap). */
  mode: { label: 'mode switch', selector: '.modes' },
  /** The build strategy picker and "Watch the build". */
  build: { label: 'build controls', selector: '.build-panel' },
  /** The scene gallery. */
  gallery: { label: 'scene gallery', selector: '[data-testid="gallery"]' },
  /** The box depth filter. */
  depth: { label: 'depth filter', selector: 'label.range' },
  /** Dragging and typing the ray in the lesson's 2D view. */
  ray2d: { label: '2D ray handles', selector: '[data-testid="lesson-ray-2d"]' },
} as const;

export type ControlId = keyof typeof CONTROLS;

export const CONTROL_IDS = Object.keys(CONTROLS) as ControlId[];
