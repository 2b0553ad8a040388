/**
 * Two more pictures of the lesson's 2D view, for the second half of the article (drawn from the same facts as the
 * narration, so the picture and the words cannot disagree):
 *  'morton':     the flat scene's centroids, the Z-order (Morton) curve through them in sorted order, the LBVH
 *                splits down to the step's depth, and beside it the sorted codes with the root's split bit marked;
 *  'structures': the flat scene split by the BVH on screen, a kd-tree, a uniform grid or a quadtree (buttons switch),
 *                triangles shaded by how many cells reference them, the BVH's overlapping siblings in red, and a
 *                table of references, straddlers and overlaps for all four.
 * The root element carries the counts it drew as data attributes (tests compare them with a Node computation).
 */
import type { Facts } from '../facts';
import { codeBits, MORTON_BITS } from '../morton2d';
import type { StructureKind } from '../types';
import { Frame2D, svgEl } from './svg';

const W = 360;
const H = 300;
const DEPTH_COLORS = ['#d9480f', '#2b8a3e', '#1971c2', '#9c36b5', '#e67700', '#0c8599', '#c2255c', '#5c940d'];
const LEFT = '#1971c2';
const RIGHT = '#e8590c';

export interface PictureParts {
  root: HTMLElement;
  picture: HTMLElement;
  side: HTMLElement;
  facts: Facts;
  tris: Float32Array | null;
  depth: [number, number];
}

function frameOf(f: Facts): Frame2D | null {
  if (f.rootMinX === undefined || f.rootMaxX === undefined || f.rootMinZ === undefined || f.rootMaxZ === undefined)
    return null;
  const px = 0.06 * (f.rootMaxX - f.rootMinX);
  const pz = 0.06 * (f.rootMaxZ - f.rootMinZ);
  return new Frame2D(f.rootMinX - px, f.rootMinZ - pz, f.rootMaxX + px, f.rootMaxZ + pz, W, H, 12);
}

function svg(picture: HTMLElement, label: string): SVGSVGElement {
  const s = svgEl('svg', { viewBox: `0 0 ${W} ${H}`, width: W, height: H, role: 'img', 'aria-label': label });
  picture.append(s);
  return s;
}

function drawTris(s: SVGSVGElement, fr: Frame2D, tris: Float32Array, fill: (t: number) => string): void {
  const g = svgEl('g', { class: 'tris' });
  for (let t = 0; 6 * t < tris.length; t++) {
    const pts = [0, 1, 2]
      .map((k) => `${fr.x(tris[6 * t + 2 * k]).toFixed(1)},${fr.y(tris[6 * t + 2 * k + 1]).toFixed(1)}`)
      .join(' ');
    g.append(svgEl('polygon', { points: pts, fill: fill(t), stroke: '#868e96', 'stroke-width': 0.5 }));
  }
  s.append(g);
}

/** A world rectangle [minX, minZ, maxX, maxZ] as an SVG rect. */
function rect(fr: Frame2D, r: readonly number[], attrs: Record<string, string | number>): SVGRectElement {
  return svgEl('rect', {
    x: fr.x(r[0]),
    y: fr.y(r[1]),
    width: Math.max(1, fr.x(r[2]) - fr.x(r[0])),
    height: Math.max(1, fr.y(r[3]) - fr.y(r[1])),
    ...attrs,
  });
}

function line(s: SVGSVGElement, fr: Frame2D, r: readonly number[], attrs: Record<string, string | number>): void {
  s.append(svgEl('line', { x1: fr.x(r[0]), y1: fr.y(r[1]), x2: fr.x(r[2]), y2: fr.y(r[3]), ...attrs }));
}

// ---- Morton ----

export function drawMorton(p: PictureParts): void {
  const f = p.facts;
  const m = f.morton;
  const fr = frameOf(f);
  const s = svg(p.picture, 'The centroids, the Morton curve through them in sorted order, and the LBVH splits');
  if (!m || !fr || m.order.length === 0) return;
  const root = m.splits[0];
  const side = new Map<number, 'left' | 'right'>();
  if (root) m.order.forEach((t, rank) => side.set(t, rank < root.nLeft ? 'left' : 'right'));
  if (p.tris) drawTris(s, fr, p.tris, () => '#e9ecef');
  // The splits down to the step's deepest level: each cuts its region at the cell boundary its bit stands for.
  const maxDepth = p.depth[1];
  const shown = m.splits.filter((sp) => sp.depth <= maxDepth && sp.bit >= 0);
  for (const sp of shown) {
    const r = sp.region;
    const seg = sp.axis === 0 ? [sp.cut, r[1], sp.cut, r[3]] : [r[0], sp.cut, r[2], sp.cut];
    line(s, fr, seg, {
      stroke: DEPTH_COLORS[sp.depth % DEPTH_COLORS.length],
      'stroke-width': Math.max(1, 3.5 - sp.depth),
      'stroke-dasharray': sp.depth === 0 ? '' : '5 3',
      class: 'morton-split',
      'data-depth': sp.depth,
    });
  }
  // The Z curve: the centroids joined in code order.
  const pts = m.order.map((t) => `${fr.x(m.centroids[2 * t]).toFixed(1)},${fr.y(m.centroids[2 * t + 1]).toFixed(1)}`);
  s.append(
    svgEl('polyline', {
      points: pts.join(' '),
      fill: 'none',
      stroke: '#212529',
      'stroke-width': 1.2,
      'stroke-linejoin': 'round',
      class: 'morton-curve',
    }),
  );
  m.order.forEach((t, rank) => {
    const cx = fr.x(m.centroids[2 * t]);
    const cy = fr.y(m.centroids[2 * t + 1]);
    s.append(
      svgEl('circle', {
        cx,
        cy,
        r: 5,
        fill: side.get(t) === 'right' ? RIGHT : LEFT,
        stroke: '#fff',
        class: 'morton-point',
        'data-rank': rank,
        'data-tri': t,
      }),
    );
    s.append(svgEl('text', { x: cx + 6, y: cy - 4, 'font-size': 9, fill: '#212529' }, String(rank + 1)));
  });
  p.root.dataset.mortonOrder = m.order.join(',');
  if (root) {
    p.root.dataset.mortonLeft = String(root.nLeft);
    p.root.dataset.mortonBit = String(root.bit);
  }
  p.root.dataset.mortonSplitsShown = String(shown.length);
  p.side.append(codeList(m, root?.nLeft ?? -1, root?.bit ?? -1));
}

function codeList(m: NonNullable<Facts['morton']>, nLeft: number, bit: number): HTMLElement {
  const wrap = document.createElement('div');
  wrap.className = 'morton-side';
  const legend = document.createElement('p');
  legend.className = 'legend';
  legend.textContent =
    'Sorted codes, x and z bits interleaved (x first in each pair). The root splits where the marked bit turns on: blue before, orange after.';
  const ol = document.createElement('ol');
  ol.className = 'morton-codes';
  ol.setAttribute('data-testid', 'morton-codes');
  ol.setAttribute('aria-label', 'Morton codes in sorted order');
  m.order.forEach((t, rank) => {
    const li = document.createElement('li');
    li.dataset.tri = String(t);
    if (rank === nLeft) li.className = 'split-here';
    const code = document.createElement('code');
    const bits = codeBits(m.codes[t]);
    if (bit >= 0) {
      // Characters of the bit string: bit b sits at index (MORTON_BITS - 1 - b) plus one space per earlier pair.
      const i = MORTON_BITS - 1 - bit;
      const at = i + (i >> 1);
      const mark = document.createElement('mark');
      mark.textContent = bits[at];
      code.append(bits.slice(0, at), mark, bits.slice(at + 1));
    } else code.textContent = bits;
    li.append(`tri ${t}: `, code);
    li.classList.add(rank < nLeft ? 'before' : 'after');
    ol.append(li);
  });
  wrap.append(legend, ol);
  return wrap;
}

// ---- structures ----

const STRUCTURE_LABELS: Record<StructureKind, string> = {
  bvh: 'BVH',
  kd: 'kd-tree',
  grid: 'Grid',
  quad: 'Quadtree',
};

/** Fill of a triangle referenced by k cells. */
function refFill(k: number): string {
  return k <= 1 ? '#ced4da' : k === 2 ? '#ffc078' : '#ff6b6b';
}

export function drawStructures(p: PictureParts, kind: StructureKind, choose: (k: StructureKind) => void): void {
  const f = p.facts;
  const st = f.structures;
  const fr = frameOf(f);
  const s = svg(p.picture, `The flat scene split by a ${STRUCTURE_LABELS[kind]}`);
  p.root.dataset.structure = kind;
  if (!st || !fr || !p.tris) return;
  if (kind === 'bvh') {
    drawTris(s, fr, p.tris, () => '#ced4da');
    const t = f.tree;
    if (t) {
      for (let i = 0; i < t.depth.length; i++) {
        const d = t.depth[i];
        if (d > p.depth[1]) continue;
        const b = t.bounds;
        s.append(
          svgEl('rect', {
            x: fr.x(b[6 * i]),
            y: fr.y(b[6 * i + 2]),
            width: Math.max(1, fr.x(b[6 * i + 3]) - fr.x(b[6 * i])),
            height: Math.max(1, fr.y(b[6 * i + 5]) - fr.y(b[6 * i + 2])),
            fill: 'none',
            stroke: DEPTH_COLORS[d % DEPTH_COLORS.length],
            'stroke-width': t.left[i] < 0 ? 1 : 1.5,
            class: 'node-box',
          }),
        );
      }
    }
    for (const o of st.overlaps)
      s.append(rect(fr, o.rect, { fill: 'rgba(224, 49, 49, 0.35)', stroke: '#c92a2a', class: 'overlap' }));
  } else {
    const part = st[kind];
    const per = st.perTri[kind];
    for (const c of part.cells) {
      if (c.count > 0) continue;
      s.append(rect(fr, c.rect, { fill: '#f1f3f5', class: 'empty-cell' }));
    }
    drawTris(s, fr, p.tris, (t) => refFill(per[t]));
    const b = part.cells.reduce(
      (a, c) => [
        Math.min(a[0], c.rect[0]),
        Math.min(a[1], c.rect[1]),
        Math.max(a[2], c.rect[2]),
        Math.max(a[3], c.rect[3]),
      ],
      [Infinity, Infinity, -Infinity, -Infinity],
    );
    s.append(rect(fr, b, { fill: 'none', stroke: '#495057' }));
    for (const l of part.lines) line(s, fr, l, { stroke: '#1864ab', 'stroke-width': 1, class: 'cut' });
    // The number of cells each straddler is in, at its centroid.
    for (let t = 0; t < per.length; t++) {
      if (per[t] < 2) continue;
      const cx = (p.tris[6 * t] + p.tris[6 * t + 2] + p.tris[6 * t + 4]) / 3;
      const cz = (p.tris[6 * t + 1] + p.tris[6 * t + 3] + p.tris[6 * t + 5]) / 3;
      s.append(
        svgEl(
          'text',
          { x: fr.x(cx) - 3, y: fr.y(cz) + 3, 'font-size': 9, 'font-weight': 'bold', class: 'ref-count' },
          String(per[t]),
        ),
      );
    }
  }
  p.side.append(structureButtons(kind, choose), countsTable(f, kind));
}

function structureButtons(kind: StructureKind, choose: (k: StructureKind) => void): HTMLElement {
  const g = document.createElement('div');
  g.setAttribute('role', 'group');
  g.setAttribute('aria-label', 'Structure shown');
  g.className = 'structure-buttons';
  for (const k of Object.keys(STRUCTURE_LABELS) as StructureKind[]) {
    const b = document.createElement('button');
    b.type = 'button';
    b.textContent = STRUCTURE_LABELS[k];
    b.setAttribute('data-testid', `structure-${k}`);
    b.setAttribute('aria-pressed', k === kind ? 'true' : 'false');
    b.addEventListener('click', () => choose(k));
    g.append(b);
  }
  return g;
}

function countsTable(f: Facts, kind: StructureKind): HTMLElement {
  const table = document.createElement('table');
  table.className = 'structure-counts';
  table.setAttribute('data-testid', 'structure-counts');
  const cap = document.createElement('caption');
  cap.textContent = `${f.triangles ?? '?'} triangles, seen from above`;
  const head = document.createElement('tr');
  for (const h of ['', 'cells', 'references', 'in 2+ cells', 'overlapping siblings or cells']) {
    const th = document.createElement('th');
    th.scope = 'col';
    th.textContent = h;
    head.append(th);
  }
  table.append(cap, head);
  const rows: [StructureKind, ...(number | undefined)[]][] = [
    ['bvh', f.leaves, f.bvhRefs, f.bvhStraddlers, f.bvhOverlapPairs],
    ['kd', f.kdCells, f.kdRefs, f.kdStraddlers, f.kdOverlapPairs],
    ['grid', f.gridCells, f.gridRefs, f.gridStraddlers, f.gridOverlapPairs],
    ['quad', f.quadCells, f.quadRefs, f.quadStraddlers, f.quadOverlapPairs],
  ];
  for (const [k, cells, refs, straddlers, overlaps] of rows) {
    const tr = document.createElement('tr');
    tr.dataset.structure = k;
    if (k === kind) tr.className = 'current';
    const th = document.createElement('th');
    th.scope = 'row';
    th.textContent = STRUCTURE_LABELS[k];
    tr.append(th);
    for (const [name, v] of [
      ['cells', cells],
      ['refs', refs],
      ['straddlers', straddlers],
      ['overlaps', overlaps],
    ] as const) {
      const td = document.createElement('td');
      td.dataset.count = name;
      td.textContent = v === undefined ? '—' : String(v);
      tr.append(td);
    }
    table.append(tr);
  }
  return table;
}
