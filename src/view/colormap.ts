/**
 * The heatmap's false-colour scale: a sequential ramp from dark blue-violet through magenta and orange to pale
 * yellow whose lightness rises monotonically, so order is readable without hue (and in greyscale), in the spirit of
 * the perceptually uniform maps of Smith & van der Walt (2015). Stops are this project's own.
 */
const STOPS: readonly [number, number, number][] = [
  [24, 18, 60],
  [70, 30, 120],
  [135, 45, 130],
  [200, 70, 100],
  [240, 125, 60],
  [250, 195, 70],
  [252, 250, 180],
];

/** Colour of a value in [0, 1] (clamped), written into out[o..o+2] as 0..255. */
export function rampColor(x: number, out: Uint8ClampedArray | number[], o = 0): void {
  const f = Math.min(1, Math.max(0, Number.isFinite(x) ? x : 0)) * (STOPS.length - 1);
  const i = Math.min(STOPS.length - 2, Math.floor(f));
  const t = f - i;
  const a = STOPS[i];
  const b = STOPS[i + 1];
  out[o] = Math.round(a[0] + (b[0] - a[0]) * t);
  out[o + 1] = Math.round(a[1] + (b[1] - a[1]) * t);
  out[o + 2] = Math.round(a[2] + (b[2] - a[2]) * t);
}

/** Relative luminance (Rec. 709 weights on 0..255 values, no gamma): used by the tests to check monotonicity. */
export function luminance(r: number, g: number, b: number): number {
  return 0.2126 * r + 0.7152 * g + 0.0722 * b;
}

/** A CSS linear-gradient of the ramp (the legend). */
export function rampGradientCss(direction = 'to right'): string {
  const parts = STOPS.map((s, i) => `rgb(${s[0]}, ${s[1]}, ${s[2]}) ${((i / (STOPS.length - 1)) * 100).toFixed(1)}%`);
  return `linear-gradient(${direction}, ${parts.join(', ')})`;
}

/**
 * Paints per-pixel counts into RGBA image data: value / max through the ramp; pixels whose ray missed the whole
 * tree (zero tests) stay transparent so the mesh's silhouette and the background remain readable.
 */
export function paintCounts(counts: Uint32Array, max: number, out: Uint8ClampedArray): void {
  const m = Math.max(1, max);
  for (let k = 0; k < counts.length; k++) {
    const o = 4 * k;
    if (counts[k] === 0) {
      out[o] = out[o + 1] = out[o + 2] = out[o + 3] = 0;
      continue;
    }
    rampColor(counts[k] / m, out, o);
    out[o + 3] = 255;
  }
}
