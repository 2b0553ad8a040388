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

/*
 * Traversal colours. Hit and miss use the blue/orange pair that stays distinct under every common colour-vision
 * deficiency (Okabe & Ito 2008), and every state also has a non-colour cue: hit boxes are solid lines with a
 * "✓ hit" label, missed boxes dashed with "✗ miss", pruned subtrees dashed and faded with a text label.
 */
export const HIT_COLOR = 0x56b4e9;
export const MISS_COLOR = 0xe69f00;
export const CURRENT_COLOR = 0xffffff;
export const VISITED_COLOR = 0x56b4e9;
export const PRUNED_COLOR = 0x8a8f99;
export const BEYOND_COLOR = 0xcc79a7;
export const CLOSEST_HIT_COLOR = 0xf0e442;
export const RAY_COLOR = 0xffffff;
export const SELECT_COLOR = 0xffffff;
/** Boxes the state highlights (a lesson pointing at "the root box"): always drawn with their label too. */
export const HIGHLIGHT_COLOR = 0xf0e442;
/** The colour the tree's boxes fade to while a ray or a build is shown, so the highlights stand out. */
export const DIMMED_BOX_COLOR = 0x5a606c;
/** Build animation: the node being split and its split plane. */
export const SPLIT_NODE_COLOR = 0xffffff;
export const SPLIT_PLANE_COLOR = 0xf0e442;

export function cssHex(hex: number): string {
  return `#${hex.toString(16).padStart(6, '0')}`;
}
