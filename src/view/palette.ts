/**
 * Colours of the view. Box colours by depth come from a colour-blind-safe sequence (Okabe-Ito),
 * cycled by depth, so neighbouring levels are always distinguishable.
 */
export const BACKGROUND = 0x14161c;
export const MESH_COLOR = 0xd9d2c5;

export const DEPTH_COLORS: readonly number[] = [
  0xe69f00, // orange
  0x56b4e9, // sky blue
  0x009e73, // bluish green
  0xf0e442, // yellow
  0x0072b2, // blue
  0xd55e00, // vermillion
  0xcc79a7, // reddish purple
];

export function depthColor(depth: number): number {
  return DEPTH_COLORS[depth % DEPTH_COLORS.length];
}
