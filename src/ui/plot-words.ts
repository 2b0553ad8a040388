/**
 * Observable Plot draws a chart's words (tick values, axis labels) as SVG text. Text inside an SVG has no
 * background a contrast checker (axe, or a user's high-contrast tool) can determine, so every chart left its words
 * "for review". Once a chart is in the page, each word is redrawn as HTML at the same place over the SVG, on the
 * opaque colour the chart is drawn on, and the SVG's own words are hidden: what is seen is the same, and its
 * contrast is the page's own. The layer is aria-hidden, as the SVG is: tick numbers read out one by one mean
 * nothing, so the caller gives the chart's text alternative (a caption, the table behind it, the readouts).
 */

/** The first opaque background colour at or above `e` (the page's, if none). */
function groundOf(e: Element | null): string {
  for (let n = e; n; n = n.parentElement) {
    const bg = getComputedStyle(n).backgroundColor;
    if (bg && bg !== 'transparent' && !/rgba\(.*,\s*0\)$/.test(bg)) return bg;
  }
  return getComputedStyle(document.body).backgroundColor || '#ffffff';
}

/**
 * Redraws the words of the chart `plot` (an SVG, or Plot's figure holding SVGs) as HTML. Call after `plot` is in
 * the document (it measures where each word was laid out); the chart must not be redrawn in place afterwards.
 * Every position is read before anything is written, so the page lays out once.
 */
export function plotWordsAsHtml(plot: Element): void {
  const svgs: SVGSVGElement[] = plot instanceof SVGSVGElement ? [plot] : [...plot.querySelectorAll('svg')];
  const measured = svgs.map((svg) => {
    const box = svg.getBoundingClientRect();
    const words = [...svg.querySelectorAll('text')].map((t) => {
      const s = getComputedStyle(t);
      return {
        t,
        r: t.getBoundingClientRect(),
        word: (t.textContent ?? '').trim(),
        size: s.fontSize,
        family: s.fontFamily,
        color: s.fill && s.fill !== 'none' ? s.fill : s.color,
      };
    });
    return { svg, box, words, ground: groundOf(svg) };
  });
  for (const { svg, box, words, ground } of measured) {
    // Plot's legend swatches are small SVGs without words: nothing to redraw.
    if (words.length === 0 || box.width === 0 || box.height === 0) continue;
    svg.setAttribute('aria-hidden', 'true');
    const wrap = document.createElement('div');
    wrap.className = 'plot-words';
    const layer = document.createElement('div');
    layer.className = 'plot-words-layer';
    layer.setAttribute('aria-hidden', 'true');
    const placed: DOMRect[] = [];
    for (const w of words) {
      w.t.setAttribute('visibility', 'hidden');
      if (!w.word || w.r.width === 0) continue;
      // Two words laid over each other (dense log ticks on a narrow chart) are unreadable in the SVG too: the
      // first one is kept, the one that would cover it is left out.
      const r = w.r;
      if (placed.some((p) => r.left < p.right && p.left < r.right && r.top < p.bottom && p.top < r.bottom)) continue;
      placed.push(r);
      const span = document.createElement('span');
      span.textContent = w.word;
      span.style.left = `${((100 * (w.r.left - box.left)) / box.width).toFixed(2)}%`;
      span.style.top = `${((100 * (w.r.top - box.top)) / box.height).toFixed(2)}%`;
      span.style.fontSize = w.size;
      span.style.fontFamily = w.family;
      span.style.color = w.color;
      span.style.background = ground;
      layer.append(span);
    }
    svg.replaceWith(wrap);
    wrap.append(svg, layer);
  }
}
