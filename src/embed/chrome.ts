/**
 * The compact chrome of ?embed=1, for a frame of about 700 x 450: the view, the narration and the player, and a
 * small control strip (the mode, a menu that opens the panel over the view, "Open in BVH Lab" with the same
 * state, fullscreen). ?controls=0 hides the strip. The header and the tree view are left out.
 */
import { UrlSync } from '../app/url-sync';
import { el } from '../ui/dom';
import { registeredModes } from '../ui/modes/registry';
import type { EmbedParts } from './frame';

export function buildChrome(parts: EmbedParts): void {
  const { store, app, panel, options, visualizer } = parts;
  document.documentElement.classList.add('embed');
  document.body.classList.add('embed');
  if (!options.controls) document.body.classList.add('embed-no-controls');
  const stage = app.querySelector('.stage');
  if (!stage) return;

  // The page's header (and its heading) is left out of the frame: the frame's document still needs a top heading,
  // which screen-reader users jump to and which names what the frame is.
  const heading = el('h1', { class: 'sr-only', 'data-testid': 'embed-heading' }, 'BVH Lab, embedded visualizer');
  const strip = el('nav', { class: 'embed-strip', 'aria-label': 'BVH Lab controls', 'data-testid': 'embed-strip' });
  const mode = el('select', { 'aria-label': 'Show', 'data-testid': 'embed-mode' });
  for (const reg of registeredModes()) mode.append(el('option', { value: reg.id }, reg.label));
  mode.addEventListener('change', () => store.set({ mode: mode.value }));

  const menu = el('button', {
    type: 'button',
    'aria-expanded': 'false',
    'aria-controls': 'bvhlab-panel',
    'data-testid': 'embed-menu',
  });
  menu.textContent = '☰ Menu';
  panel.root.id = 'bvhlab-panel';
  // The open menu lies over the view's corner and the player's right end: what it covers is inert meanwhile (a
  // covered control must not take the focus or a click), the strip stays live, and Escape closes the menu.
  const setMenu = (open: boolean) => {
    // The menu ends above the strip, so the strip (Menu, Open in BVH Lab, Fullscreen) is never covered.
    document.body.style.setProperty('--embed-strip-height', `${strip.offsetHeight}px`);
    document.body.classList.toggle('embed-menu-open', open);
    menu.setAttribute('aria-expanded', String(open));
    for (const child of stage.children) if (child !== strip && child !== heading) (child as HTMLElement).inert = open;
  };
  menu.addEventListener('click', () => setMenu(!document.body.classList.contains('embed-menu-open')));
  document.addEventListener('keydown', (e) => {
    if (e.key !== 'Escape' || !document.body.classList.contains('embed-menu-open')) return;
    setMenu(false);
    menu.focus();
  });

  const open = el('a', { target: '_blank', rel: 'noopener', 'data-testid': 'embed-open' }, 'Open in BVH Lab');
  const full = el('button', { type: 'button', 'data-testid': 'embed-fullscreen' }, 'Fullscreen');
  full.title = 'Open the visualization fullscreen';
  full.addEventListener('click', () => {
    if (document.fullscreenElement) void document.exitFullscreen();
    else if (document.fullscreenEnabled) void document.documentElement.requestFullscreen();
    // A frame without allow="fullscreen" cannot go fullscreen: the full page in a new tab is the next best.
    else window.open(UrlSync.linkOf(store.get()), '_blank', 'noopener');
  });
  document.addEventListener('fullscreenchange', () => {
    full.textContent = document.fullscreenElement ? 'Exit fullscreen' : 'Fullscreen';
  });

  const sync = () => {
    const s = store.get();
    mode.value = s.mode;
    for (const o of mode.options) o.disabled = !visualizer.modeAllowed(o.value);
    open.href = UrlSync.linkOf(s);
  };
  sync();
  store.subscribe(sync);
  document.body.addEventListener('bvhlab:scene', sync);

  strip.append(mode, menu, el('span', { class: 'embed-spacer' }), open, full);
  stage.append(strip);
  stage.prepend(heading);
}
