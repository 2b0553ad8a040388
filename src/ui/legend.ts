/**
 * The key to the 3D view, made from what the view draws this frame (never a fixed list): before a ray the boxes
 * are coloured by depth, so the key lists the depths on screen; during a ray the tree's boxes are dimmed and the
 * key lists the states drawn now (hit, missed, pruned, beyond the closest hit, visited, current, the ray, its
 * entry and exit marks, the tested triangles, the closest hit); during a build, the node being split and its plane.
 * legendEntries() is a pure function of a summary of the frame (DrawnSummary), so the tests can hold the key
 * against the pixels: every entry's `census` is the colour and opacity its pixels are drawn with.
 */
import type { OverlayBox } from '../view/overlay-boxes';
import {
  BEYOND_COLOR,
  CLOSEST_HIT_COLOR,
  CURRENT_COLOR,
  DIMMED_BOX_COLOR,
  HIT_COLOR,
  MISS_COLOR,
  PRUNED_COLOR,
  RAY_COLOR,
  SPLIT_PLANE_COLOR,
  cssHex,
  depthColor,
} from '../view/palette';
import type { RayLayerDrawn } from '../view/ray-layer';
import { el } from './dom';

/** How a swatch looks: a box outline (solid or dashed), a line, a dot, a ring, a filled triangle or a diamond. */
export type SwatchShape = 'box' | 'dashed-box' | 'line' | 'dot' | 'ring' | 'fill' | 'diamond' | 'plane';

export interface LegendEntry {
  /** A stable key (tests and the DOM). */
  id: string;
  color: number;
  shape: SwatchShape;
  /** Drawn faded (an opacity well below 1). */
  faded?: boolean;
  text: string;
  /** The colours and opacities its pixels are drawn with (what a pixel census looks for), when drawn flat. */
  census?: { color: number; opacity: number }[];
}

/** What the view draws this frame, as the legend needs it (app.ts gathers it from the view and the mode). */
export interface DrawnSummary {
  /** The mode's id ('ray', 'build', ...). */
  mode: string;
  /** The tree's boxes: hidden, dimmed (one grey) or coloured by depth (the depths drawn). */
  boxes: { visible: boolean; dimmed: boolean; depths: readonly number[] };
  overlays: readonly OverlayBox[];
  ray: RayLayerDrawn;
  /** The selected or hovered node's white outline is drawn. */
  selection: boolean;
  heatmap: boolean;
}

/** Overlay opacities at or above this are "strong" (the current tests); below, "faded" (history). */
const STRONG = 0.8;
/** Opacity of the box lines (src/view/box-lines.ts). */
export const BOX_LINE_OPACITY = 0.9;
export const DIMMED_BOX_OPACITY = 0.45;

function overlayEntry(o: OverlayBox, mode: string): LegendEntry | null {
  const strong = o.opacity >= STRONG;
  const census = [{ color: o.color, opacity: o.opacity }];
  const shape: SwatchShape = o.dashed ? 'dashed-box' : 'box';
  // Pruned boxes are one class however strongly drawn (the newest prune is drawn stronger, with its label).
  const pruned = o.color === PRUNED_COLOR || o.color === BEYOND_COLOR;
  const key = `box-${cssHex(o.color).slice(1)}${pruned ? '' : strong ? '' : '-faded'}`;
  const e = (text: string): LegendEntry => ({
    id: key,
    color: o.color,
    shape,
    faded: !strong && !pruned,
    text,
    census,
  });
  if (o.color === CURRENT_COLOR) {
    return e(mode === 'build' ? 'the node being built or split' : 'the current node (its box)');
  }
  if (o.color === HIT_COLOR) return strong ? e('✓ box hit: the ray passes through it') : e('box visited earlier');
  if (o.color === MISS_COLOR) {
    return strong ? e('✗ box missed: nothing inside can be hit') : e('pruned: its box was missed');
  }
  if (o.color === PRUNED_COLOR) return e('pruned subtree (missed): skipped untested');
  if (o.color === BEYOND_COLOR) return e('pruned: starts beyond the closest hit');
  return e('highlighted box');
}

/** The key for a frame: one entry per colour class drawn, in a fixed order (boxes, overlays, ray marks). */
export function legendEntries(d: DrawnSummary): LegendEntry[] {
  const out: LegendEntry[] = [];
  const push = (e: LegendEntry | null) => {
    if (!e) return;
    const same = out.find((x) => x.id === e.id);
    if (same) {
      // One entry per class: its pixels may be drawn at several opacities (a prune now and earlier ones).
      for (const c of e.census ?? []) {
        if (!same.census?.some((k) => k.color === c.color && k.opacity === c.opacity)) same.census?.push(c);
      }
      return;
    }
    out.push(e);
  };
  if (d.heatmap) {
    push({ id: 'heatmap', color: 0xffffff, shape: 'fill', text: 'cost per pixel: see the colour scale in the panel' });
  }
  if (d.boxes.visible && !d.heatmap) {
    if (d.boxes.dimmed) {
      push({
        id: 'dimmed',
        color: DIMMED_BOX_COLOR,
        shape: 'box',
        faded: true,
        text: 'the tree’s other boxes (dimmed)',
        census: [{ color: DIMMED_BOX_COLOR, opacity: DIMMED_BOX_OPACITY }],
      });
    } else {
      for (const depth of d.boxes.depths) {
        push({
          id: `depth-${depth % 7}`,
          color: depthColor(depth),
          shape: 'box',
          text: `${depth === 0 ? 'the root box, depth 0' : `boxes at depth ${depth}`}${depth >= 7 ? ' (colours repeat every 7 levels)' : ''}`,
          census: [{ color: depthColor(depth), opacity: BOX_LINE_OPACITY }],
        });
      }
    }
  }
  for (const o of d.overlays) push(overlayEntry(o, d.mode));
  const r = d.ray;
  /** The census variants of a mark drawn in `color` at these opacities. */
  const at = (color: number, ...opacities: number[]) => opacities.map((opacity) => ({ color, opacity }));
  if (r.ray) {
    push({
      id: 'ray',
      color: RAY_COLOR,
      shape: 'line',
      text: 'the ray (dashed past the closest hit); white dot: its origin, drag it',
      census: at(RAY_COLOR, 1, 0.9),
    });
  }
  if (r.entries > 0) {
    push({
      id: 'entry',
      color: HIT_COLOR,
      shape: 'dot',
      text: '● where the ray enters a box it hits',
      census: at(HIT_COLOR, 1),
    });
  }
  if (r.exits > 0) {
    push({ id: 'exit', color: HIT_COLOR, shape: 'ring', text: '○ where it leaves that box', census: at(HIT_COLOR, 1) });
  }
  // Drawn over the mesh (blended with its shading): no flat colour to count.
  if (r.trianglesHit > 0) push({ id: 'tri-hit', color: HIT_COLOR, shape: 'fill', text: 'triangle tested: hit' });
  if (r.trianglesMissed > 0) {
    push({ id: 'tri-miss', color: MISS_COLOR, shape: 'fill', text: 'triangle tested: missed' });
  }
  if (r.hit) {
    push({
      id: 'closest',
      color: CLOSEST_HIT_COLOR,
      shape: 'diamond',
      text: '◆ the closest hit so far (and its triangle)',
      census: at(CLOSEST_HIT_COLOR, 1),
    });
  }
  if (r.splitPlane) {
    push({
      id: 'plane',
      color: SPLIT_PLANE_COLOR,
      shape: 'plane',
      text: 'the split plane chosen for the node',
      census: at(SPLIT_PLANE_COLOR, 0.28, 1),
    });
  }
  if (d.selection) {
    // White like the current node: the text says which.
    push({
      id: 'selection',
      color: CURRENT_COLOR,
      shape: 'box',
      text: 'white outline with “node N”: the node you selected or point at',
      census: at(CURRENT_COLOR, 1),
    });
  }
  return out;
}

/** The key as shown in the panel (a list of swatches and words), redrawn only when its entries change. */
export class ViewLegend {
  readonly root: HTMLElement;
  private readonly list: HTMLUListElement;
  private key = '';

  constructor() {
    this.root = el('section', {
      class: 'view-legend',
      'aria-labelledby': 'view-legend-title',
      'data-testid': 'view-legend',
    });
    this.list = el('ul', { class: 'key' });
    this.root.append(el('h2', { id: 'view-legend-title' }, 'Key to the 3D view'), this.list);
  }

  show(entries: readonly LegendEntry[]): void {
    const key = entries
      .map((e) => `${e.id}:${e.text}:${(e.census ?? []).map((c) => `${c.color}@${c.opacity}`).join(',')}`)
      .join('|');
    if (key === this.key) return;
    this.key = key;
    this.list.replaceChildren(
      ...entries.map((e) => {
        const li = el('li', { 'data-legend': e.id, 'data-color': cssHex(e.color) });
        if (e.census) li.dataset.census = e.census.map((c) => `${cssHex(c.color).slice(1)}@${c.opacity}`).join(' ');
        const sw = el('span', { class: `swatch swatch-${e.shape}${e.faded ? ' faded' : ''}`, 'aria-hidden': 'true' });
        sw.style.setProperty('--c', cssHex(e.color));
        li.append(sw, e.text);
        return li;
      }),
    );
  }

  /** The entries shown (for the tests, through the DOM: data-legend and data-color). */
  get entryKey(): string {
    return this.key;
  }
}
