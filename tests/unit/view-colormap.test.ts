/** The heatmap's colour ramp reads in order without hue: lightness rises monotonically; zero counts stay clear. */
import { describe, expect, it } from 'vitest';
import { luminance, paintCounts, rampColor, rampGradientCss } from '../../src/view/colormap';

describe('colour ramp', () => {
  it('has strictly increasing luminance from 0 to 1', () => {
    const out = [0, 0, 0];
    let prev = -1;
    for (let i = 0; i <= 200; i++) {
      rampColor(i / 200, out);
      const l = luminance(out[0], out[1], out[2]);
      expect(l).toBeGreaterThan(prev);
      prev = l;
    }
  });

  it('clamps out-of-range and non-finite values to the ends', () => {
    const a = [0, 0, 0];
    const b = [0, 0, 0];
    rampColor(-3, a);
    rampColor(0, b);
    expect(a).toEqual(b);
    rampColor(7, a);
    rampColor(1, b);
    expect(a).toEqual(b);
    rampColor(NaN, a);
    rampColor(0, b);
    expect(a).toEqual(b);
  });

  it('paints zero counts transparent and the maximum with the top colour', () => {
    const counts = new Uint32Array([0, 5, 10]);
    const out = new Uint8ClampedArray(12);
    paintCounts(counts, 10, out);
    expect([...out.subarray(0, 4)]).toEqual([0, 0, 0, 0]);
    const top = [0, 0, 0];
    rampColor(1, top);
    expect([...out.subarray(8, 12)]).toEqual([...top, 255]);
    expect(out[7]).toBe(255);
  });

  it('describes itself as a CSS gradient for the legend', () => {
    expect(rampGradientCss()).toMatch(/^linear-gradient\(to right, rgb\(/);
  });
});
