/**
 * The lesson's 2D view: the pictures where 3D hides the idea, drawn as SVG from the same state and facts as the
 * narration. 'slab': the flat scene's root box from above, its x and z slabs, the ray and its interval in each
 * slab, with the slab code beside it (the executing line highlighted, stepped with buttons or keys); 'boxes': the
 * flat scene's triangles and the tree's boxes down to the step's depth, with the tree growing beside them;
 * 'sah': the SAH cost of every candidate plane at the root; 'bars': measured figures side by side.
 * The ray can be dragged by its two handles or typed (origin x, z and an angle), so no drag is required.
 */
import { FACT_DOCS, type FactName, type Facts } from '../facts';
import { formatFact } from '../narrate';
import { SLAB_CODE, slabIntervals, slabTrace, type SlabStep } from '../slab';
import type { LessonRay, Panel2D, StructureKind } from '../types';
import { Frame2D, svgEl } from './svg';
import { drawMorton, drawStructures } from './view2d-structures';

export interface View2DInput {
  panel: Panel2D;
  facts: Facts;
  tris: Float32Array | null;
  ray: LessonRay | null;
  depth: [number, number];
  /** Nodes to draw highlighted (the chosen answer, the first child). */
  highlight: number[];
  bars?: FactName[];
  /** Panel 'structures': the structure the step opens on. */
  structure?: StructureKind;
  rayEditable: boolean;
}

export interface View2DEvents {
  onRay(ray: LessonRay): void;
  /** A box was clicked (questions that are answered by clicking a box). */
  onPickNode(node: number): void;
}

const W = 360;
const H = 300;
const DEPTH_COLORS = [
  '#d9480f',
  '#2b8a3e',
  '#1971c2',
  '#9c36b5',
  '#e67700',
  '#0c8599',
  '#c2255c',
  '#5c940d',
  '#495057',
];
const fmt = (v: number) => (Number.isFinite(v) ? v.toFixed(2) : v > 0 ? '∞' : v < 0 ? '-∞' : '—');

export class View2D {
  readonly root: HTMLElement;
  private readonly picture: HTMLElement;
  private readonly side: HTMLElement;
  private input: View2DInput | null = null;
  /** Slab code cursor: index into the trace of the current ray. */
  private line = 0;
  private traceKey = '';
  /** Panel 'structures': the structure shown (the step's, until the learner picks another). */
  private structure: StructureKind = 'kd';
  private structureFrom: StructureKind | undefined = undefined;

  constructor(private readonly events: View2DEvents) {
    this.root = document.createElement('section');
    this.root.className = 'lesson-2d';
    this.root.setAttribute('data-testid', 'lesson-2d');
    this.root.setAttribute('aria-label', 'Lesson picture (2D)');
    this.picture = document.createElement('div');
    this.picture.className = 'lesson-2d-picture';
    this.side = document.createElement('div');
    this.side.className = 'lesson-2d-side';
    this.root.append(this.picture, this.side);
  }

  render(input: View2DInput | null): void {
    this.input = input;
    this.root.hidden = input === null;
    this.picture.replaceChildren();
    this.side.replaceChildren();
    if (!input) return;
    this.root.dataset.panel = input.panel;
    if (input.panel === 'slab') this.drawSlab(input);
    else if (input.panel === 'boxes') this.drawBoxes(input);
    else if (input.panel === 'sah') this.drawSah(input);
    else if (input.panel === 'morton' || input.panel === 'structures') this.drawVariant(input);
    else this.drawBars(input);
    this.root.dataset.drawn = String(this.picture.querySelectorAll('*').length);
  }

  private drawVariant(input: View2DInput): void {
    const parts = {
      root: this.root,
      picture: this.picture,
      side: this.side,
      facts: input.facts,
      tris: input.tris,
      depth: input.depth,
    };
    if (input.panel === 'morton') {
      drawMorton(parts);
      return;
    }
    if (input.structure !== this.structureFrom) {
      this.structureFrom = input.structure;
      this.structure = input.structure ?? 'kd';
    }
    drawStructures(parts, this.structure, (k) => {
      this.structure = k;
      if (this.input) this.render(this.input);
      (this.side.querySelector(`[data-testid="structure-${k}"]`) as HTMLButtonElement | null)?.focus();
    });
  }

  private svg(label: string): SVGSVGElement {
    const s = svgEl('svg', { viewBox: `0 0 ${W} ${H}`, width: W, height: H, role: 'img', 'aria-label': label });
    this.picture.append(s);
    return s;
  }

  private rootFrame(f: Facts): Frame2D | null {
    if (f.rootMinX === undefined || f.rootMaxX === undefined || f.rootMinZ === undefined || f.rootMaxZ === undefined)
      return null;
    const padX = 0.45 * (f.rootMaxX - f.rootMinX);
    const padZ = 0.45 * (f.rootMaxZ - f.rootMinZ);
    return new Frame2D(f.rootMinX - padX, f.rootMinZ - padZ, f.rootMaxX + padX, f.rootMaxZ + padZ, W, H);
  }

  private drawTris(s: SVGSVGElement, fr: Frame2D, tris: Float32Array | null): void {
    if (!tris) return;
    const g = svgEl('g', { class: 'tris' });
    for (let t = 0; t < tris.length; t += 6) {
      const pts = [0, 1, 2]
        .map((k) => `${fr.x(tris[t + 2 * k]).toFixed(1)},${fr.y(tris[t + 2 * k + 1]).toFixed(1)}`)
        .join(' ');
      g.append(svgEl('polygon', { points: pts, fill: '#ced4da', stroke: '#868e96', 'stroke-width': 0.5 }));
    }
    s.append(g);
  }

  /** The ray as a line from its origin to the picture's edge, and its two handles (origin, direction). */
  private drawRay(s: SVGSVGElement, fr: Frame2D, ray: LessonRay, editable: boolean): void {
    const [ox, , oz] = ray.origin;
    const [dx, , dz] = ray.direction;
    const len = Math.hypot(dx, dz) || 1;
    const far = (2 * Math.max(W, H)) / fr.scale;
    s.append(
      svgEl('line', {
        x1: fr.x(ox),
        y1: fr.y(oz),
        x2: fr.x(ox + (dx / len) * far),
        y2: fr.y(oz + (dz / len) * far),
        stroke: '#212529',
        'stroke-width': 1.5,
        'marker-end': '',
        class: 'ray',
      }),
    );
    const hx = ox + (dx / len) * (40 / fr.scale);
    const hz = oz + (dz / len) * (40 / fr.scale);
    const origin = svgEl('circle', { cx: fr.x(ox), cy: fr.y(oz), r: 7, fill: '#212529', class: 'handle origin' });
    const aim = svgEl('circle', {
      cx: fr.x(hx),
      cy: fr.y(hz),
      r: 6,
      fill: '#fff',
      stroke: '#212529',
      'stroke-width': 2,
      class: 'handle aim',
    });
    s.append(origin, aim);
    if (!editable) return;
    const drag = (which: 'origin' | 'aim') => (e: PointerEvent) => {
      e.preventDefault();
      const target = e.currentTarget as SVGCircleElement;
      target.setPointerCapture(e.pointerId);
      const move = (m: PointerEvent) => {
        const box = s.getBoundingClientRect();
        const px = ((m.clientX - box.left) / box.width) * W;
        const py = ((m.clientY - box.top) / box.height) * H;
        const wx = fr.worldX(px);
        const wz = fr.worldZ(py);
        const r = this.input?.ray;
        if (!r) return;
        const next: LessonRay =
          which === 'origin'
            ? { origin: [round(wx), r.origin[1], round(wz)], direction: r.direction }
            : { origin: r.origin, direction: [round(wx - r.origin[0]), r.direction[1], round(wz - r.origin[2])] };
        if (next.direction.every((v) => v === 0)) return;
        this.events.onRay(next);
      };
      const up = () => {
        target.removeEventListener('pointermove', move);
        target.removeEventListener('pointerup', up);
      };
      target.addEventListener('pointermove', move);
      target.addEventListener('pointerup', up);
    };
    origin.addEventListener('pointerdown', drag('origin'));
    aim.addEventListener('pointerdown', drag('aim'));
    origin.style.cursor = aim.style.cursor = 'grab';
  }

  /** Typed alternative to dragging: origin x, origin z, angle in degrees (0 = +x, 90 = +z). */
  private rayForm(ray: LessonRay): HTMLElement {
    const form = document.createElement('form');
    form.className = 'lesson-ray-form';
    form.setAttribute('data-testid', 'lesson-ray-2d');
    form.setAttribute('aria-label', 'Ray in the 2D view');
    const angle = (Math.atan2(ray.direction[2], ray.direction[0]) * 180) / Math.PI;
    const field = (name: string, label: string, value: number) => {
      const l = document.createElement('label');
      const i = document.createElement('input');
      i.type = 'number';
      i.step = 'any';
      i.name = name;
      i.value = String(Math.round(value * 1000) / 1000);
      i.setAttribute('data-testid', `lesson-ray-${name}`);
      l.append(`${label} `, i);
      return l;
    };
    const apply = document.createElement('button');
    apply.type = 'submit';
    apply.textContent = 'Aim';
    apply.setAttribute('data-testid', 'lesson-ray-apply');
    form.append(
      field('x', 'origin x', ray.origin[0]),
      field('z', 'origin z', ray.origin[2]),
      field('angle', 'angle°', angle),
      apply,
    );
    form.addEventListener('submit', (e) => {
      e.preventDefault();
      const v = (n: string) => Number((form.elements.namedItem(n) as HTMLInputElement).value);
      const x = v('x');
      const z = v('z');
      const a = (v('angle') * Math.PI) / 180;
      if (![x, z, a].every(Number.isFinite)) return;
      const dx = round(Math.cos(a));
      const dz = round(Math.sin(a));
      this.events.onRay({ origin: [x, ray.origin[1], z], direction: [dx, 0, dz] });
    });
    return form;
  }

  // ---- slab ----

  private drawSlab(input: View2DInput): void {
    const f = input.facts;
    const fr = this.rootFrame(f);
    const ray = input.ray;
    const s = this.svg('The root box from above, its x and z slabs, and the ray');
    if (!fr || !ray) return;
    const x0 = fr.x(f.rootMinX!);
    const x1 = fr.x(f.rootMaxX!);
    const z0 = fr.y(f.rootMinZ!);
    const z1 = fr.y(f.rootMaxZ!);
    s.append(svgEl('rect', { x: x0, y: 0, width: x1 - x0, height: H, fill: '#d0ebff', opacity: 0.6, class: 'slab-x' }));
    s.append(svgEl('rect', { x: 0, y: z0, width: W, height: z1 - z0, fill: '#ffe8cc', opacity: 0.6, class: 'slab-z' }));
    this.drawTris(s, fr, input.tris);
    s.append(
      svgEl('rect', {
        x: x0,
        y: z0,
        width: x1 - x0,
        height: z1 - z0,
        fill: 'none',
        stroke: '#d9480f',
        'stroke-width': 2,
        class: 'box',
      }),
    );
    s.append(svgEl('text', { x: x0 + 2, y: 12, 'font-size': 11, fill: '#1864ab' }, 'x slab'));
    s.append(svgEl('text', { x: 4, y: z0 - 4, 'font-size': 11, fill: '#d9480f' }, 'z slab'));
    const min = [f.rootMinX!, 0, f.rootMinZ!];
    const max = [f.rootMaxX!, 0, f.rootMaxZ!];
    const o = ray.origin;
    const d = ray.direction;
    const iv = slabIntervals(o, d, min, max);
    const point = (t: number) => [fr.x(o[0] + t * d[0]), fr.y(o[2] + t * d[2])];
    this.drawRay(s, fr, ray, input.rayEditable);
    // Each slab's interval along the ray, as a thick segment (clipped to t >= 0 where the ray exists).
    const seg = (a: number, color: string, offset: number, cls: string) => {
      const i = iv[a];
      if (i.parallel || !Number.isFinite(i.tNear)) return;
      const t0 = Math.max(0, i.tNear);
      const t1 = i.tFar;
      if (t1 < t0) return;
      const [ax, ay] = point(t0);
      const [bx, by] = point(t1);
      s.append(
        svgEl('line', {
          x1: ax,
          y1: ay + offset,
          x2: bx,
          y2: by + offset,
          stroke: color,
          'stroke-width': 5,
          opacity: 0.8,
          class: cls,
        }),
      );
    };
    seg(0, '#1971c2', -4, 'interval-x');
    seg(2, '#e8590c', 4, 'interval-z');
    const trace = slabTrace(o, d, min, max);
    const last = trace[trace.length - 1];
    if (last.result === 'hit') {
      for (const t of [last.tEnter, last.tExit]) {
        const [px, py] = point(t);
        s.append(svgEl('circle', { cx: px, cy: py, r: 4, fill: '#2b8a3e', class: 'entry-exit' }));
      }
    }
    this.side.append(this.intervalLine(iv, last), this.codeWalk(trace, JSON.stringify(ray)));
    if (input.rayEditable) this.side.append(this.rayForm(ray));
  }

  /** The t axis with the x and z intervals and their overlap: the miss is visible as a gap. */
  private intervalLine(iv: ReturnType<typeof slabIntervals>, last: SlabStep): SVGSVGElement {
    const w = 340;
    const h = 64;
    const s = svgEl('svg', {
      viewBox: `0 0 ${w} ${h}`,
      width: w,
      height: h,
      role: 'img',
      'aria-label': 'Slab intervals on the t axis',
      class: 'interval-line',
    });
    const ends = [iv[0], iv[2]].filter((i) => !i.parallel).flatMap((i) => [i.tNear, i.tFar]);
    const tMax = Math.max(1, ...ends.filter(Number.isFinite)) * 1.1;
    const X = (t: number) => 20 + ((w - 40) * Math.max(0, Math.min(tMax, t))) / tMax;
    s.append(svgEl('line', { x1: 20, y1: 54, x2: w - 20, y2: 54, stroke: '#495057' }));
    s.append(svgEl('text', { x: 20, y: 63, 'font-size': 9 }, 't = 0'));
    s.append(svgEl('text', { x: w - 60, y: 63, 'font-size': 9 }, `t = ${tMax.toFixed(1)}`));
    const bar = (i: (typeof iv)[number], y: number, color: string, name: string) => {
      if (i.parallel) {
        s.append(
          svgEl(
            'text',
            { x: 20, y: y + 8, 'font-size': 10, fill: color },
            `${name}: parallel, ${i.inside ? 'inside for all t' : 'outside: miss'}`,
          ),
        );
        return;
      }
      s.append(
        svgEl('rect', {
          x: X(i.tNear),
          y,
          width: Math.max(1, X(i.tFar) - X(i.tNear)),
          height: 10,
          fill: color,
          opacity: 0.8,
        }),
      );
      s.append(svgEl('text', { x: 2, y: y + 9, 'font-size': 10, fill: color }, name));
    };
    bar(iv[0], 6, '#1971c2', 'x');
    bar(iv[2], 22, '#e8590c', 'z');
    if (last.result === 'hit')
      s.append(
        svgEl('rect', {
          x: X(last.tEnter),
          y: 38,
          width: Math.max(1, X(last.tExit) - X(last.tEnter)),
          height: 8,
          fill: '#2b8a3e',
          class: 'overlap',
        }),
      );
    else s.append(svgEl('text', { x: 20, y: 46, 'font-size': 10, fill: '#c92a2a' }, 'no overlap: miss'));
    return s;
  }

  /** The slab code with the executing line highlighted; ◀ / ▶ buttons walk the trace. */
  private codeWalk(trace: SlabStep[], key: string): HTMLElement {
    if (key !== this.traceKey) {
      this.traceKey = key;
      this.line = trace.length - 1;
    }
    this.line = Math.max(0, Math.min(trace.length - 1, this.line));
    const wrap = document.createElement('div');
    wrap.className = 'slab-code';
    const pre = document.createElement('pre');
    pre.setAttribute('data-testid', 'slab-code');
    const cur = trace[this.line];
    SLAB_CODE.forEach((text, i) => {
      const code = document.createElement('code');
      code.textContent = text;
      if (i === cur.line) {
        code.className = 'executing';
        code.setAttribute('aria-current', 'step');
      }
      pre.append(code, '\n');
    });
    const vars = document.createElement('p');
    vars.className = 'slab-vars';
    vars.setAttribute('data-testid', 'slab-vars');
    const axis = cur.axis >= 0 ? `axis ${'xyz'[cur.axis]}: ` : '';
    vars.textContent = `${axis}tNear ${fmt(cur.tNear)}, tFar ${fmt(cur.tFar)}, tEnter ${fmt(cur.tEnter)}, tExit ${fmt(cur.tExit)}${cur.swapped ? ' (swapped)' : ''}${cur.result ? `: ${cur.result.toUpperCase()}` : ''}`;
    const nav = document.createElement('div');
    nav.className = 'slab-nav';
    const button = (label: string, aria: string, delta: number, id: string) => {
      const b = document.createElement('button');
      b.type = 'button';
      b.textContent = label;
      b.setAttribute('aria-label', aria);
      b.setAttribute('data-testid', id);
      b.disabled = this.line + delta < 0 || this.line + delta >= trace.length;
      b.addEventListener('click', () => {
        this.line += delta;
        if (this.input) this.render(this.input);
        (this.side.querySelector(`[data-testid="${id}"]`) as HTMLButtonElement | null)?.focus();
      });
      return b;
    };
    const pos = document.createElement('span');
    pos.textContent = `line ${this.line + 1} of ${trace.length} executed`;
    nav.append(
      button('◀ line', 'Previous line of the slab code', -1, 'slab-prev'),
      pos,
      button('line ▶', 'Next line of the slab code', +1, 'slab-next'),
    );
    wrap.append(pre, vars, nav);
    return wrap;
  }

  // ---- boxes ----

  private drawBoxes(input: View2DInput): void {
    const f = input.facts;
    const fr = this.rootFrame(f);
    const s = this.svg('The flat scene from above with the boxes of the tree');
    const tree = f.tree;
    if (!fr || !tree) return;
    this.drawTris(s, fr, input.tris);
    const n = tree.depth.length;
    const [d0, d1] = input.depth;
    const tested = new Map<number, boolean>();
    for (const t of f.tested ?? []) tested.set(t.node, t.hit);
    for (let i = 0; i < n; i++) {
      const d = tree.depth[i];
      if (d < d0 || d > d1) continue;
      const b = tree.bounds;
      const inset = 1.5 * d;
      const x = fr.x(b[6 * i]) - 3 + inset;
      const y = fr.y(b[6 * i + 2]) - 3 + inset;
      const w = Math.max(2, fr.x(b[6 * i + 3]) - fr.x(b[6 * i]) + 6 - 2 * inset);
      const h = Math.max(2, fr.y(b[6 * i + 5]) - fr.y(b[6 * i + 2]) + 6 - 2 * inset);
      const hi = input.highlight.includes(i);
      const r = svgEl('rect', {
        x,
        y,
        width: w,
        height: h,
        fill: hi ? 'rgba(255, 212, 59, 0.35)' : 'transparent',
        stroke: DEPTH_COLORS[d % DEPTH_COLORS.length],
        'stroke-width': hi ? 3 : 1.5,
        'stroke-dasharray': tested.get(i) === false ? '4 3' : '',
        class: 'node-box',
        'data-node': i,
      });
      r.addEventListener('click', () => this.events.onPickNode(i));
      s.append(r);
    }
    if ((f.rootOverlapPct ?? 0) > 0 && d0 <= 1 && d1 >= 1) this.drawRootOverlap(s, fr, tree);
    if (input.ray) this.drawRay(s, fr, input.ray, input.rayEditable);
    this.side.append(this.treeDiagram(tree, d1, input.highlight, tested));
    if (input.ray && input.rayEditable) this.side.append(this.rayForm(input.ray));
  }

  /** Shades where the root's two children overlap (seen from above), when the step measured the overlap. */
  private drawRootOverlap(s: SVGSVGElement, fr: Frame2D, tree: NonNullable<Facts['tree']>): void {
    const a = tree.left[0];
    const b = tree.right[0];
    if (a < 0 || b < 0) return;
    const bd = tree.bounds;
    const x0 = Math.max(bd[6 * a], bd[6 * b]);
    const x1 = Math.min(bd[6 * a + 3], bd[6 * b + 3]);
    const z0 = Math.max(bd[6 * a + 2], bd[6 * b + 2]);
    const z1 = Math.min(bd[6 * a + 5], bd[6 * b + 5]);
    if (!(x1 > x0 && z1 > z0)) return;
    s.append(
      svgEl('rect', {
        x: Math.min(fr.x(x0), fr.x(x1)),
        y: Math.min(fr.y(z0), fr.y(z1)),
        width: Math.abs(fr.x(x1) - fr.x(x0)),
        height: Math.abs(fr.y(z1) - fr.y(z0)),
        fill: 'rgba(230, 73, 128, 0.22)',
        stroke: 'rgb(230, 73, 128)',
        'stroke-dasharray': '2 2',
        class: 'overlap-box',
        'data-testid': 'lesson-overlap',
        'pointer-events': 'none',
      }),
    );
  }

  /** The tree down to `maxDepth`, nodes placed by in-order position: it grows as the lesson steps deeper. */
  private treeDiagram(
    tree: NonNullable<Facts['tree']>,
    maxDepth: number,
    highlight: number[],
    tested: Map<number, boolean>,
  ): SVGSVGElement {
    const w = 340;
    const h = 150;
    const s = svgEl('svg', {
      viewBox: `0 0 ${w} ${h}`,
      width: w,
      height: h,
      role: 'img',
      'aria-label': `The tree down to depth ${maxDepth}`,
      class: 'tree-diagram',
    });
    const order: number[] = [];
    const walk = (i: number) => {
      if (i < 0 || tree.depth[i] > maxDepth) return;
      walk(tree.left[i]);
      order.push(i);
      walk(tree.right[i]);
    };
    walk(0);
    const shownDepth = Math.max(1, ...order.map((i) => tree.depth[i]));
    const pos = new Map<number, [number, number]>();
    order.forEach((i, k) =>
      pos.set(i, [10 + ((w - 20) * (k + 0.5)) / order.length, 12 + ((h - 24) * tree.depth[i]) / shownDepth]),
    );
    for (const i of order) {
      const [x, y] = pos.get(i)!;
      for (const c of [tree.left[i], tree.right[i]]) {
        const p = pos.get(c);
        if (p) s.append(svgEl('line', { x1: x, y1: y, x2: p[0], y2: p[1], stroke: '#adb5bd' }));
      }
    }
    for (const i of order) {
      const [x, y] = pos.get(i)!;
      const d = tree.depth[i];
      s.append(
        svgEl('circle', {
          cx: x,
          cy: y,
          r: highlight.includes(i) ? 6 : 4,
          fill: tested.has(i)
            ? tested.get(i)
              ? DEPTH_COLORS[d % DEPTH_COLORS.length]
              : '#fff'
            : DEPTH_COLORS[d % DEPTH_COLORS.length],
          stroke: DEPTH_COLORS[d % DEPTH_COLORS.length],
          class: 'tree-node',
        }),
      );
    }
    s.append(svgEl('text', { x: 4, y: h - 2, 'font-size': 10 }, `${order.length} nodes shown`));
    return s;
  }

  // ---- SAH chart ----

  private drawSah(input: View2DInput): void {
    const c = input.facts.sahCurve;
    const f = input.facts;
    const s = this.svg('SAH cost of every candidate plane at the root');
    if (!c || c.costs.length === 0) return;
    const all = [...c.costs, ...c.bins8.costs, ...c.bins16.costs, f.sahLeafCost ?? 0];
    const lo = Math.min(...all) * 0.95;
    const hi = Math.max(...all) * 1.02;
    const p0 = Math.min(...c.positions);
    const p1 = Math.max(...c.positions);
    const X = (p: number) => 40 + ((W - 56) * (p - p0)) / Math.max(1e-9, p1 - p0);
    const Y = (v: number) => H - 30 - ((H - 50) * (v - lo)) / Math.max(1e-9, hi - lo);
    s.append(svgEl('line', { x1: 40, y1: H - 30, x2: W - 16, y2: H - 30, stroke: '#495057' }));
    s.append(svgEl('line', { x1: 40, y1: 20, x2: 40, y2: H - 30, stroke: '#495057' }));
    s.append(svgEl('text', { x: 44, y: 14, 'font-size': 10 }, 'SAH cost'));
    s.append(
      svgEl(
        'text',
        { x: W - 150, y: H - 12, 'font-size': 10 },
        `plane position on ${formatFact(f.sahAxis ?? 0, 'axis')}`,
      ),
    );
    const path = c.positions
      .map((p, i) => `${i === 0 ? 'M' : 'L'}${X(p).toFixed(1)},${Y(c.costs[i]).toFixed(1)}`)
      .join(' ');
    s.append(svgEl('path', { d: path, fill: 'none', stroke: '#1971c2', 'stroke-width': 1.5, class: 'sah-curve' }));
    for (const [bins, color, r] of [
      [c.bins16, '#e8590c', 3],
      [c.bins8, '#2b8a3e', 4.5],
    ] as const) {
      bins.positions.forEach((p, i) =>
        s.append(svgEl('circle', { cx: X(p), cy: Y(bins.costs[i]), r, fill: 'none', stroke: color, class: 'sah-bin' })),
      );
    }
    if (f.sahLeafCost !== undefined && f.sahLeafCost <= hi) {
      s.append(
        svgEl('line', {
          x1: 40,
          y1: Y(f.sahLeafCost),
          x2: W - 16,
          y2: Y(f.sahLeafCost),
          stroke: '#c92a2a',
          'stroke-dasharray': '5 3',
        }),
      );
      s.append(svgEl('text', { x: 44, y: Y(f.sahLeafCost) - 3, 'font-size': 10, fill: '#c92a2a' }, 'as a leaf'));
    }
    if (f.sahBestPosition !== undefined && f.sahBestCost !== undefined) {
      s.append(
        svgEl('circle', {
          cx: X(f.sahBestPosition),
          cy: Y(f.sahBestCost),
          r: 6,
          fill: '#ffd43b',
          stroke: '#212529',
          class: 'sah-best',
        }),
      );
      s.append(
        svgEl(
          'text',
          { x: Math.min(W - 90, X(f.sahBestPosition) + 8), y: Y(f.sahBestCost) - 10, 'font-size': 10 },
          `minimum ${f.sahBestCost.toFixed(2)}`,
        ),
      );
    }
    const legend = document.createElement('p');
    legend.className = 'legend';
    legend.textContent = `Line: every plane (sorted sweep, ${c.costs.length} planes). Green rings: 8 bins. Orange rings: 16 bins. Dashed: the cost of a leaf.`;
    this.side.append(legend);
  }

  // ---- bars ----

  private drawBars(input: View2DInput): void {
    const names = (input.bars ?? []).filter(
      (n) => typeof input.facts[n] === 'number' && Number.isFinite(input.facts[n] as number),
    );
    const s = this.svg('Measured figures side by side');
    if (names.length === 0) {
      s.append(svgEl('text', { x: 20, y: 40, 'font-size': 12 }, 'Measuring…'));
      return;
    }
    const max = Math.max(...names.map((n) => input.facts[n] as number), 1e-9);
    const rowH = Math.min(56, (H - 20) / names.length);
    names.forEach((n, k) => {
      const v = input.facts[n] as number;
      const y = 10 + k * rowH;
      s.append(svgEl('text', { x: 8, y: y + 12, 'font-size': 11 }, FACT_DOCS[n]));
      s.append(
        svgEl('rect', {
          x: 8,
          y: y + 16,
          width: Math.max(1, ((W - 90) * v) / max),
          height: rowH * 0.4,
          fill: DEPTH_COLORS[k % DEPTH_COLORS.length],
          class: 'bar',
        }),
      );
      s.append(
        svgEl(
          'text',
          { x: 12 + ((W - 90) * v) / max, y: y + 16 + rowH * 0.35, 'font-size': 11 },
          formatFact(v, undefined),
        ),
      );
    });
  }
}

function round(v: number): number {
  return Math.round(v * 1000) / 1000;
}
