/**
 * The tree view: an icicle diagram of the BVH (root on top, each node as wide as its share of the leaves), linked
 * to the 3D view. Large trees collapse to the levels that fit: the diagram shows a window of levels below a view
 * root, nodes too narrow to see are not drawn, and moving the focus below the window re-roots it.
 *
 * Keyboard (the diagram is one tab stop, role="tree" with aria-activedescendant): Up = parent, Down = left child,
 * Left / Right = neighbour on the same level, Home = root, Enter = select (Space plays, as everywhere), Escape = clear the selection.
 * Marks (visited, pruned, current, on the stack, not built yet) use fills and patterns, never colour alone.
 */
import type { TreeTopology } from '../view/tree-topology';
import { pathTo } from '../view/tree-topology';

export const MARK_NONE = 0;
export const MARK_VISITED = 1;
export const MARK_PRUNED_MISSED = 2;
export const MARK_PRUNED_BEYOND = 3;
export const MARK_STACK = 4;
/** Not created yet (build animation). */
export const MARK_ABSENT = 5;
/** Inside a pruned subtree. */
export const MARK_SKIPPED = 6;
/** Tested and missed, but not (yet) marked pruned. */
export const MARK_TESTED_MISS = 7;
/** Culling: accepted with its subtree (wholly inside the frustum), rejected (wholly outside a plane), opened. */
export const MARK_ACCEPTED = 8;
export const MARK_REJECTED = 9;
export const MARK_STRADDLING = 10;
/** Collision: tested only in pairs whose boxes are apart. */
export const MARK_APART = 11;

const MARK_CLASS = [
  '',
  'visited',
  'pruned-missed',
  'pruned-beyond',
  'stack',
  'absent',
  'skipped',
  'tested-miss',
  'accepted',
  'rejected',
  'straddling',
  'apart',
];
const MARK_TEXT = [
  '',
  ', visited',
  ', pruned (missed)',
  ', pruned (beyond closest hit)',
  ', waiting on the stack',
  ', not built yet',
  ', skipped',
  ', missed',
  ', accepted: wholly inside the frustum',
  ', rejected: wholly outside a plane',
  ', straddling: its children are tested',
  ', pruned: its boxes were apart',
];

/** The tree view's key: what each mark looks like (style.css draws them), shown for the marks on screen. */
const MARK_KEY: [number, string, string][] = [
  [MARK_VISITED, 'visited', 'visited by the ray'],
  [MARK_STACK, 'stack', 'waiting on the stack'],
  [MARK_PRUNED_MISSED, 'pruned-missed', 'pruned: box missed'],
  [MARK_PRUNED_BEYOND, 'pruned-beyond', 'pruned: beyond the closest hit'],
  [MARK_SKIPPED, 'skipped', 'inside a pruned subtree'],
  [MARK_ABSENT, 'absent', 'not built yet'],
];

const SVG = 'http://www.w3.org/2000/svg';
const ROW = 20;
const MIN_WIDTH = 1.5;

export interface TreeViewCallbacks {
  onHover(node: number): void;
  onSelect(node: number): void;
}

export class TreeView {
  readonly root: HTMLElement;
  private readonly svg: SVGSVGElement;
  private readonly info: HTMLElement;
  /** The key to the tree view's fills and marks (the page shows it beside the key to the 3D view). */
  readonly key: HTMLElement;
  private keyText = '';
  private topo: TreeTopology | null = null;
  private marks: Uint8Array = new Uint8Array(0);
  private current = -1;
  private hovered = -1;
  private selected = -1;
  /** Highlighted nodes (the app state's `highlight`) and their labels. */
  private highlighted = new Map<number, string>();
  private focused = 0;
  private viewRoot = 0;
  private rects = new Map<number, SVGRectElement>();
  private readonly resizeObserver: ResizeObserver;
  private width = 0;
  private height = 0;

  constructor(private readonly callbacks: TreeViewCallbacks) {
    this.root = document.createElement('section');
    this.root.className = 'tree-view';
    this.root.setAttribute('aria-label', 'Tree view');
    const head = document.createElement('div');
    head.className = 'tree-head';
    const title = document.createElement('h2');
    title.textContent = 'Tree view';
    this.info = document.createElement('span');
    this.info.className = 'tree-info';
    this.info.dataset.testid = 'tree-info';
    this.key = document.createElement('ul');
    this.key.className = 'tree-key';
    this.key.setAttribute('aria-label', 'Key to the tree view');
    this.key.dataset.testid = 'tree-key';
    head.append(title, this.info);
    this.svg = document.createElementNS(SVG, 'svg');
    this.svg.setAttribute('role', 'tree');
    this.svg.setAttribute('tabindex', '0');
    this.svg.setAttribute(
      'aria-label',
      'BVH tree, root on top. Up: parent, Down: left child, Left and Right: neighbours, Enter: select, Escape: clear. Press ? for every key.',
    );
    this.svg.dataset.testid = 'tree-svg';
    this.svg.innerHTML =
      '<defs><pattern id="tree-hatch" width="6" height="6" patternUnits="userSpaceOnUse" patternTransform="rotate(45)">' +
      '<line x1="0" y1="0" x2="0" y2="6" stroke="#8a8f99" stroke-width="2"/></pattern></defs>';
    this.root.append(head, this.svg);
    this.svg.addEventListener('keydown', (e) => this.keyDown(e));
    this.svg.addEventListener('focus', () => this.setFocused(this.focused, false));
    this.svg.addEventListener('pointerleave', () => this.hover(-1));
    this.svg.addEventListener('pointermove', (e) => {
      const node = this.nodeOfEvent(e);
      this.hover(node);
    });
    this.svg.addEventListener('click', (e) => {
      const node = this.nodeOfEvent(e);
      if (node >= 0) {
        this.focused = node;
        this.select(node);
      }
    });
    this.resizeObserver = new ResizeObserver(() => this.layout());
    this.resizeObserver.observe(this.svg);
  }

  private nodeOfEvent(e: Event): number {
    const t = e.target as Element | null;
    const id = t?.getAttribute?.('data-node');
    return id == null ? -1 : Number(id);
  }

  setTopology(topo: TreeTopology | null): void {
    this.topo = topo;
    this.marks = new Uint8Array(topo ? topo.nodeCount : 0);
    this.current = -1;
    this.hovered = -1;
    this.selected = -1;
    this.focused = 0;
    this.viewRoot = 0;
    this.layout();
  }

  /** Per-node marks (MARK_*, indexed by node id) and the current node (-1: none). */
  setMarks(marks: Uint8Array, current: number): void {
    this.marks = marks;
    this.current = current;
    if (current >= 0) this.reveal(current);
    this.restyle();
    this.showKey();
  }

  /** The key lists the fill by depth, then each mark drawn now (and the current / selected outlines). */
  private showKey(): void {
    const present = new Set<number>();
    for (const node of this.rects.keys()) present.add(this.marks[node] ?? 0);
    const items: [string, string][] = [['depth', 'fill: depth (1 row per level, root on top)']];
    for (const [mark, cls, text] of MARK_KEY) if (present.has(mark)) items.push([cls, text]);
    if (this.current >= 0) items.push(['current', 'white outline: current node']);
    if (this.selected >= 0) items.push(['selected', 'white: selected']);
    const text = items.map((i) => i[0]).join(',');
    if (text === this.keyText) return;
    this.keyText = text;
    this.key.replaceChildren(
      ...items.map(([cls, t]) => {
        const li = document.createElement('li');
        const sw = document.createElement('span');
        sw.className = `tree-swatch m-${cls}`;
        sw.setAttribute('aria-hidden', 'true');
        li.append(sw, t);
        li.dataset.mark = cls;
        return li;
      }),
    );
  }

  /** Hover highlight coming from the 3D view. */
  setHovered(node: number): void {
    this.hovered = node;
    if (node >= 0) this.reveal(node);
    this.restyle();
  }

  /** Highlights from the app state (node -> label): outlined and named in the node's label for screen readers. */
  setHighlighted(list: readonly { node: number; label: string }[]): void {
    const next = new Map(list.map((h) => [h.node, h.label]));
    const same = next.size === this.highlighted.size && [...next].every(([n, l]) => this.highlighted.get(n) === l);
    if (same) return;
    const missing = [...next.keys()].some((n) => !this.rects.has(n));
    this.highlighted = next;
    if (missing) this.layout();
    else this.restyle();
  }

  get selectedNode(): number {
    return this.selected;
  }

  select(node: number): void {
    this.selected = node;
    if (node >= 0) this.reveal(node);
    this.restyle();
    this.callbacks.onSelect(node);
  }

  private hover(node: number): void {
    if (node === this.hovered) return;
    this.hovered = node;
    this.restyle();
    this.callbacks.onHover(node);
  }

  /** Re-roots the window when `node` lies below it or above it. */
  private reveal(node: number): void {
    const topo = this.topo;
    if (!topo || node < 0 || node >= topo.nodeCount) return;
    const levels = this.levels();
    const path = pathTo(topo, node);
    const inWindow = path.includes(this.viewRoot) && topo.depth[node] - topo.depth[this.viewRoot] < levels;
    if (inWindow) return;
    const rootDepth = Math.max(0, topo.depth[node] - (levels - 2));
    this.viewRoot = path[Math.min(rootDepth, path.length - 1)];
    this.layout();
  }

  private levels(): number {
    return Math.max(2, Math.floor(this.height / ROW));
  }

  private layout(): void {
    const rect = this.svg.getBoundingClientRect();
    this.width = Math.max(1, rect.width);
    this.height = Math.max(ROW * 2, rect.height);
    for (const r of this.rects.values()) r.remove();
    this.rects.clear();
    const topo = this.topo;
    if (!topo || topo.nodeCount === 0) {
      this.info.textContent = '';
      return;
    }
    this.svg.setAttribute('viewBox', `0 0 ${this.width} ${this.height}`);
    const levels = this.levels();
    const rootDepth = topo.depth[this.viewRoot];
    const scale = this.width / topo.leafCount[this.viewRoot];
    const frag = document.createDocumentFragment();
    const visit = (node: number, x: number) => {
      const w = topo.leafCount[node] * scale;
      const level = topo.depth[node] - rootDepth;
      if (level >= levels) return;
      const important =
        node === this.focused || node === this.selected || node === this.current || this.highlighted.has(node);
      if (w < MIN_WIDTH && !important) return;
      const r = document.createElementNS(SVG, 'rect');
      r.setAttribute('x', x.toFixed(2));
      r.setAttribute('y', String(level * ROW));
      r.setAttribute('width', Math.max(w, MIN_WIDTH).toFixed(2));
      r.setAttribute('height', String(ROW - 2));
      r.setAttribute('data-node', String(node));
      r.setAttribute('id', `tree-node-${node}`);
      r.setAttribute('role', 'treeitem');
      // No aria-level: trees run 20+ levels deep and screen readers support levels up to 6 only; the depth is
      // in each item's name ("Node 37, depth 6, ...").
      const leaf = topo.left[node] < 0;
      if (!leaf) r.setAttribute('aria-expanded', String(level < levels - 1));
      r.dataset.depth = String(topo.depth[node] % 7);
      if (!leaf && level === levels - 1) r.classList.add('has-more');
      frag.append(r);
      this.rects.set(node, r);
      if (!leaf) {
        visit(topo.left[node], x);
        visit(topo.right[node], x + topo.leafCount[topo.left[node]] * scale);
      }
    };
    visit(this.viewRoot, 0);
    this.svg.append(frag);
    const deepest = Math.min(topo.maxDepth, rootDepth + levels - 1);
    this.info.textContent =
      this.viewRoot === 0 && deepest === topo.maxDepth
        ? `${topo.nodeCount.toLocaleString('en-US')} nodes, all ${topo.maxDepth + 1} levels`
        : `levels ${rootDepth}–${deepest} of 0–${topo.maxDepth}${this.viewRoot !== 0 ? `, under node ${this.viewRoot}` : ''}`;
    this.restyle();
  }

  private restyle(): void {
    const topo = this.topo;
    if (!topo) return;
    for (const [node, r] of this.rects) {
      const m = this.marks[node] ?? 0;
      let cls = m ? `m-${MARK_CLASS[m]}` : '';
      if (node === this.current) cls += ' current';
      if (node === this.hovered) cls += ' hovered';
      if (node === this.selected) cls += ' selected';
      const hl = this.highlighted.get(node);
      if (hl !== undefined) cls += ' highlighted';
      if (r.classList.contains('has-more')) cls += ' has-more';
      r.setAttribute('class', cls.trim());
      r.setAttribute('aria-selected', String(node === this.selected));
      const leaf = topo.left[node] < 0;
      r.setAttribute(
        'aria-label',
        `Node ${node}, depth ${topo.depth[node]}, ${leaf ? 'leaf' : `inner, ${topo.leafCount[node]} leaves below`}${
          MARK_TEXT[m] ?? ''
        }${node === this.current ? ', current' : ''}${hl !== undefined ? `, highlighted: ${hl}` : ''}`,
      );
    }
  }

  private setFocused(node: number, announce = true): void {
    const topo = this.topo;
    if (!topo || topo.nodeCount === 0) return;
    this.focused = Math.max(0, Math.min(topo.nodeCount - 1, node));
    this.reveal(this.focused);
    if (!this.rects.has(this.focused)) this.layout();
    this.svg.setAttribute('aria-activedescendant', `tree-node-${this.focused}`);
    for (const r of this.rects.values()) r.classList.remove('focused');
    this.rects.get(this.focused)?.classList.add('focused');
    if (announce) this.hover(this.focused);
  }

  /** The node next to `node` on the same level (dir = -1 or +1), or `node` itself at the ends. */
  private neighbour(node: number, dir: number): number {
    const topo = this.topo!;
    const d = topo.depth[node];
    // Nodes of one depth, in id order, are left-to-right in the icicle.
    let best = node;
    let bestId = dir > 0 ? Infinity : -Infinity;
    for (let k = 0; k < topo.nodeCount; k++) {
      if (topo.depth[k] !== d) continue;
      if (dir > 0 ? k > node && k < bestId : k < node && k > bestId) {
        best = k;
        bestId = k;
      }
    }
    return best;
  }

  private keyDown(e: KeyboardEvent): void {
    const topo = this.topo;
    if (!topo || topo.nodeCount === 0) return;
    const f = this.focused;
    let next = -2;
    switch (e.key) {
      case 'ArrowUp':
        next = topo.parent[f] >= 0 ? topo.parent[f] : f;
        break;
      case 'ArrowDown':
        next = topo.left[f] >= 0 ? topo.left[f] : f;
        break;
      case 'ArrowLeft':
        next = this.neighbour(f, -1);
        break;
      case 'ArrowRight':
        next = this.neighbour(f, 1);
        break;
      case 'Home':
        next = 0;
        break;
      // Enter only: Space plays and pauses, as everywhere on the page.
      case 'Enter':
        this.select(f);
        break;
      case 'Escape':
        this.select(-1);
        break;
      default:
        return;
    }
    e.preventDefault();
    e.stopPropagation();
    if (next >= 0) this.setFocused(next);
  }

  /** Shows the tree from its root again (a mode that re-rooted it is gone). */
  showRoot(): void {
    if (this.viewRoot === 0) return;
    this.viewRoot = 0;
    this.layout();
  }

  dispose(): void {
    this.resizeObserver.disconnect();
  }
}
