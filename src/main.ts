/**
 * BVH Lab entry point: builds the page, starts the BVH worker, loads the scene named in the URL
 * (?scene=bunny by default) and wires the panel to the view. Data flows one way:
 * worker -> app -> view and panel; user input -> app -> worker or view.
 */
import './ui/style.css';
import { formatBytes } from './scenes/files';
import {
  DEFAULT_SCENE_ID,
  findScene,
  SCENES,
  USER_FILE_BUILD,
  USER_FILE_CAMERA,
  USER_FILE_EFFECTS,
  type SceneDescription,
} from './scenes/registry';
import { parseSceneQuery, sceneSearch } from './scenes/url';
import { FileDrop } from './ui/file-drop';
import { Gallery } from './ui/gallery';
import { Visualizer } from './ui/app';
import { Panel } from './ui/panel';
import { installTestHooks } from './ui/test-hooks';
import { SceneView } from './view/scene-view';
import { BVHWorkerClient, CANCELLED, SUPERSEDED, type SceneReady } from './worker/client';
import { exposeSessionForTests, Session } from './app/session';
import type { EngineChoice } from './worker/protocol';

/** Reads ?engine=; anything but ts or wasm means auto. */
function parseEngine(value: string | null): EngineChoice {
  return value === 'ts' || value === 'wasm' ? value : 'auto';
}

const DEFAULT_VISIBLE_LEVELS = 6;

function boot(): void {
  const app = document.getElementById('app');
  if (!app) throw new Error('index.html lacks #app');

  const header = document.createElement('header');
  header.innerHTML =
    '<h1>BVH Lab</h1><p>How one ray skips most of a mesh: a bounding volume hierarchy, built and measured live.</p>';
  const viewEl = document.createElement('main');
  viewEl.className = 'view';
  viewEl.setAttribute('data-testid', 'view');

  const view = new SceneView(viewEl);
  /** Which core builds trees: ?engine=auto|ts|wasm, or the panel's choice (auto picks WASM for bigger meshes). */
  let engine: EngineChoice = parseEngine(new URLSearchParams(location.search).get('engine'));
  /** The gallery scene on screen (null for the user's file, which cannot be re-read once handed to the worker). */
  let currentSceneId: string | null = null;
  const panel = new Panel({
    onDepthRange: (min, max) => view.setDepthRange(min, max),
    onEngine(choice) {
      engine = choice;
      const params = new URLSearchParams(location.search);
      if (choice === 'auto') params.delete('engine');
      else params.set('engine', choice);
      const q = params.toString();
      window.history.replaceState(null, '', q ? `?${q}` : location.pathname);
      if (currentSceneId) openScene(currentSceneId, 'none');
      else panel.setStatus('The engine choice applies to the next file you open.');
    },
  });
  panel.setEngine(engine);
  app.append(header, viewEl, panel.root);

  /** What the page shows now (null until the first load); a failed load leaves it as it was. */
  let shown: { triangles: number } | null = null;
  /** Status prefix for the 'load' phase of the request in flight ("Loading Stanford bunny", "Parsing mesh.obj"). */
  let loadingLabel = 'Loading mesh';
  const readyStatus = () => (shown ? `Ready: ${shown.triangles.toLocaleString('en-US')} triangles.` : '');

  const client = new BVHWorkerClient({
    onProgress(phase, fraction) {
      const pct = `${Math.round(fraction * 100)}%`;
      panel.setStatus(phase === 'load' ? `${loadingLabel}… ${pct}` : `Building BVH… ${pct}`, fraction);
    },
    onError(message) {
      panel.setError(message);
    },
  });
  const session = Session.fromClient(client);
  // The visualizer lays out the page (view, player, tree view, panel) and owns rays, builds and the heatmap.
  const visualizer = new Visualizer({ root: app, header, viewEl, view, panel, session });

  function showReady(
    ready: SceneReady,
    camera: SceneDescription['camera'],
    title: string,
    purpose: string,
    id: string,
    effects: SceneDescription['effects'],
  ) {
    view.setData({ positions: ready.positions, indices: ready.indices, boxes: ready.boxes, camera });
    const maxDepth = view.maxDepth;
    const hi = Math.min(maxDepth, DEFAULT_VISIBLE_LEVELS - 1);
    panel.setDepthBounds(maxDepth, 0, hi);
    view.setDepthRange(0, hi);
    panel.setScene(title, purpose);
    panel.setStats(ready.stats);
    visualizer.sceneReady(ready, effects);
    shown = { triangles: ready.stats.triangles };
    panel.setStatus(readyStatus());
    document.body.dataset.scene = id;
    document.body.dataset.ready = 'true';
  }

  /** A load that failed or was replaced: the previous scene stays, and so does its status line. */
  function loadFailed(err: Error) {
    if (err.message !== SUPERSEDED && err.message !== CANCELLED) panel.setStatus(readyStatus());
  }

  /** Loads a gallery scene; `history` says whether the URL gets a new entry ('push') or already names it. */
  function openScene(sceneId: string, history: 'push' | 'replace' | 'none', notice: string | null = null) {
    const scene = findScene(sceneId) ?? findScene(DEFAULT_SCENE_ID)!;
    if (history !== 'none') {
      const url = sceneSearch(scene.id, location.search);
      if (history === 'push') window.history.pushState(null, '', url);
      else window.history.replaceState(null, '', url);
    }
    gallery.setScene(scene.id);
    if (!shown) panel.setScene(scene.title, scene.purpose);
    panel.setError(notice ?? '');
    loadingLabel = `Loading ${scene.title}`;
    panel.setStatus(`${loadingLabel}…`, 0);
    client
      .loadScene(scene.id, scene.build, engine)
      .then((ready) => {
        currentSceneId = scene.id;
        showReady(ready, scene.camera, scene.title, scene.purpose, scene.id, scene.effects);
      })
      .catch(loadFailed);
  }

  const gallery = new Gallery(SCENES, {
    onSelect: (id) => openScene(id, 'push'),
    onNotice: (message) => panel.setError(message),
  });
  panel.root.prepend(gallery.root);

  const fileDrop = new FileDrop({
    onReadProgress(fileName, fraction) {
      panel.setStatus(`Reading ${fileName}… ${Math.round(fraction * 100)}%`, fraction);
    },
    onError(message) {
      panel.setError(message);
      panel.setStatus(readyStatus());
    },
    onFile(fileName, bytes) {
      const size = formatBytes(bytes.byteLength);
      panel.setError('');
      loadingLabel = `Parsing ${fileName}`;
      panel.setStatus(`${loadingLabel}…`, 0);
      client
        .loadFile(fileName, bytes, USER_FILE_BUILD, engine)
        .then((ready) => {
          currentSceneId = null;
          const n = ready.stats.triangles.toLocaleString('en-US');
          showReady(
            ready,
            USER_FILE_CAMERA,
            fileName,
            `Your file (${size}, ${n} triangles), parsed in this browser.`,
            `file:${fileName}`,
            USER_FILE_EFFECTS,
          );
          gallery.setFile(fileName);
        })
        .catch(loadFailed);
    },
  });
  panel.root.append(fileDrop.root);
  fileDrop.acceptDropsOn(viewEl);

  window.addEventListener('popstate', () => {
    const q = parseSceneQuery(location.search);
    openScene(q.sceneId, 'none', q.notice);
  });

  const query = parseSceneQuery(location.search);
  // A URL that had to be adjusted (unknown scene, clamped count) is replaced by the one actually shown.
  openScene(query.sceneId, query.notice ? 'replace' : 'none', query.notice);

  installTestHooks(view, visualizer);
  exposeSessionForTests(session);
}

boot();
