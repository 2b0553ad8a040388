/**
 * BVH Lab entry point: reads the app state from the URL (src/app/state.ts), builds the page around the one
 * StateStore, starts the BVH worker and loads the scene the state names. Data flows one way:
 * state -> scene loader (worker) and visualizer -> view and panels; user input -> store.set().
 * In an iframe the embed API (src/embed) also reads and writes the same state.
 */
import './ui/style.css';
import { exposeSessionForTests, Session } from './app/session';
import { registerPageParam, StateStore, stateFromSearch } from './app/state';
import { UrlSync } from './app/url-sync';
import { WorkTracker } from './app/work';
import { readEmbedOptions } from './embed/options';
import { SCENES } from './scenes/registry';
import { Visualizer } from './ui/app';
import { FileDrop } from './ui/file-drop';
import { Gallery } from './ui/gallery';
import './ui/modes/builtin';
import { Panel } from './ui/panel';
import { SceneLoader } from './ui/scene-loader';
import { ShareLink } from './ui/share-link';
import { installTestHooks } from './ui/test-hooks';
import { preferredHost } from './view/render-host';
import { SceneView } from './view/scene-view';
import { BVHWorkerClient } from './worker/client';
import { mountLessons } from './lessons/ui/mount';

function boot(): void {
  const app = document.getElementById('app');
  if (!app) throw new Error('index.html lacks #app');
  // A sandbox without allow-same-origin: index.html's inline script has said so (and told the host); stop here.
  if ((window as { __bvhlabSandboxed?: boolean }).__bvhlabSandboxed) return;

  // ?render=main|worker picks the renderer's host (render-host.ts): a page option, not state.
  registerPageParam('render');
  const options = readEmbedOptions(location.search);
  const { state: initial, problems } = stateFromSearch(location.search);
  const store = new StateStore(initial);
  const work = new WorkTracker();

  const header = document.createElement('header');
  header.innerHTML =
    '<h1>BVH Lab</h1><p>How one ray skips most of a mesh: a bounding volume hierarchy, built and measured live.</p>';
  // The 3D view is a named region of the page's <main> (the stage: view, narration, player; src/ui/app.ts).
  const viewEl = document.createElement('section');
  viewEl.className = 'view';
  viewEl.setAttribute('aria-label', '3D view');
  viewEl.setAttribute('data-testid', 'view');

  const panel = new Panel({
    onDepthRange: (min, max) => store.set({ depth: [min, max] }),
    onBoxSwitches: (leavesOnly, touchedOnly) => store.set({ leavesOnly, touchedOnly }),
    onEngine: (engine) => store.set({ engine }),
  });
  const syncPanel = () => {
    const s = store.get();
    panel.setEngine(s.engine);
    panel.leavesOnly.checked = s.leavesOnly;
    panel.touchedOnly.checked = s.touchedOnly;
  };
  syncPanel();
  store.subscribe(syncPanel);

  let loader: SceneLoader | null = null;
  const client = new BVHWorkerClient({
    onProgress(phase, fraction) {
      const pct = `${Math.round(fraction * 100)}%`;
      const label = loader?.loadingLabel ?? 'Loading mesh';
      // A build of the scene on screen (a recorded build, a new strategy) that has finished leaves no "Building…
      // 100%" behind: the line goes back to what is on screen.
      const ready = phase !== 'load' && fraction >= 1 && loader && !loader.loading ? loader.readyStatus() : '';
      if (ready) panel.setStatus(ready);
      else panel.setStatus(phase === 'load' ? `${label}… ${pct}` : `Building BVH… ${pct}`, fraction);
    },
    onError(message) {
      panel.setError(message);
    },
    // Not errors (the engine fell back to TS, WASM rays moved to TS): the status line says them.
    onNotice(message) {
      panel.setStatus(message);
    },
    // The tree's stats once its traversal entries are laid out (protocol.ts 'tree-stats').
    onTreeStats(stats) {
      panel.setStats(stats);
    },
  });
  // The scene's mesh starts downloading in the worker now, before the page's own slow start-up below (the WebGL
  // context and the shader compiles: hundreds of ms on the main thread in software WebGL). A lesson link may name
  // another scene once its lesson mounts, so it is not prefetched.
  if (!initial.scene.startsWith('file:') && !new URLSearchParams(location.search).has('lesson')) {
    client.prefetchScene(initial.scene, initial.engine);
  }
  // The renderer runs in its own worker on the canvas's OffscreenCanvas (?render=main: on the page, for A/B runs).
  const view = new SceneView(viewEl, { render: preferredHost(location.search) });
  app.append(header, viewEl, panel.root);
  const session = Session.fromClient(client);
  // The visualizer lays out the page (view, player, tree view, panel) and draws the state through the modes.
  const visualizer = new Visualizer({ root: app, header, viewEl, view, panel, session, store, work });
  const urlSync = new UrlSync(store, (p) => visualizer.showNotices(p));

  const gallery = new Gallery(SCENES, {
    onSelect: (id) => {
      panel.setError('');
      urlSync.navigation();
      store.set({ scene: id });
    },
    onNotice: (message) => panel.setError(message),
  });
  panel.root.prepend(gallery.root);
  loader = new SceneLoader({ store, client, view, panel, visualizer, gallery, work });
  const sceneLoader = loader;

  const fileDrop = new FileDrop({
    onReadProgress(fileName, fraction) {
      panel.setStatus(`Reading ${fileName}… ${Math.round(fraction * 100)}%`, fraction);
    },
    onError(message) {
      panel.setError(message);
      panel.setStatus(sceneLoader.readyStatus());
    },
    // The WASM engine compiles and warms up while the user drags, and while the page reads the file.
    onFileComing: () => client.preloadEngine(store.get().engine),
    onFile(fileName, bytes) {
      // The error is shown by the worker client's onError; the scene on screen stays.
      sceneLoader.loadFile(fileName, bytes).catch(() => undefined);
    },
  });
  panel.root.append(fileDrop.root);
  fileDrop.acceptDropsOn(viewEl);

  const share = new ShareLink(store);
  header.append(share.root);

  // Lesson mode: a lesson link (?lesson=<id>&step=<n>) writes its step's state into the store before the first
  // scene load, so the page loads the lesson's scene directly.
  mountLessons(store, app, panel.root);

  visualizer.showNotices(problems);
  // A URL that had to be adjusted (unknown scene, clamped count, bad parameter) is replaced by the one shown.
  urlSync.writeNow();
  const first = sceneLoader.start();

  installTestHooks(view, visualizer, store);
  exposeSessionForTests(session);

  if (options.embed || window.parent !== window) {
    void import('./embed/frame').then(({ startEmbed }) =>
      startEmbed({ options, store, view, visualizer, loader: sceneLoader, work, first, app, panel, header, share }),
    );
  }
}

boot();
