/** Tiny SVG helpers for the lesson's 2D pictures (no library: a few shapes and text). */
const NS = 'http://www.w3.org/2000/svg';

export function svgEl<K extends keyof SVGElementTagNameMap>(
  tag: K,
  attrs: Record<string, string | number> = {},
  text?: string,
): SVGElementTagNameMap[K] {
  const e = document.createElementNS(NS, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  if (text !== undefined) e.textContent = text;
  return e;
}

/** Maps world x/z (seen from above: x right, z down) into a w x h picture with a margin, keeping proportions. */
export class Frame2D {
  readonly scale: number;
  private readonly ox: number;
  private readonly oz: number;
  constructor(
    minX: number,
    minZ: number,
    maxX: number,
    maxZ: number,
    readonly w: number,
    readonly h: number,
    margin = 24,
  ) {
    const sx = (w - 2 * margin) / Math.max(1e-9, maxX - minX);
    const sz = (h - 2 * margin) / Math.max(1e-9, maxZ - minZ);
    this.scale = Math.min(sx, sz);
    this.ox = (w - this.scale * (maxX - minX)) / 2 - this.scale * minX;
    this.oz = (h - this.scale * (maxZ - minZ)) / 2 - this.scale * minZ;
  }
  x(wx: number): number {
    return this.ox + this.scale * wx;
  }
  y(wz: number): number {
    return this.oz + this.scale * wz;
  }
  worldX(px: number): number {
    return (px - this.ox) / this.scale;
  }
  worldZ(py: number): number {
    return (py - this.oz) / this.scale;
  }
}
