/**
 * BVH Lab entry point: builds the page, starts the BVH worker, loads the scene named in the URL
 * (?scene=bunny by default) and wires the panel to the view. Data flows one way:
 * worker -> app -> view and panel; user input -> app -> worker or view.
 */
import './ui/style.css';
import { DEFAULT_SCENE_ID, findScene } from './scenes/registry';
import { Panel } from './ui/panel';
import { installTestHooks } from './ui/test-hooks';
import { SceneView } from './view/scene-view';
import { BVHWorkerClient } from './worker/client';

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
  const panel = new Panel({ onDepthRange: (min, max) => view.setDepthRange(min, max) });
  app.append(header, viewEl, panel.root);

  const client = new BVHWorkerClient({
    onProgress(phase, fraction) {
      panel.setStatus(phase === 'load' ? 'Loading mesh…' : `Building BVH… ${Math.round(fraction * 100)}%`, fraction);
    },
    onError(message) {
      panel.setError(message);
    },
  });

  const params = new URLSearchParams(location.search);
  const requested = params.get('scene') ?? DEFAULT_SCENE_ID;
  let scene = findScene(requested);
  if (!scene) {
    panel.setError(`Unknown scene "${requested}"; showing the default scene instead.`);
    scene = findScene(DEFAULT_SCENE_ID)!;
  }
  panel.setScene(scene.title, scene.purpose);
  panel.setStatus('Loading mesh…', 0);
  const sceneDesc = scene;
  client
    .loadScene(sceneDesc.id, sceneDesc.build)
    .then((ready) => {
      view.setData({
        positions: ready.positions,
        indices: ready.indices,
        boxes: ready.boxes,
        camera: sceneDesc.camera,
      });
      const maxDepth = view.maxDepth;
      const hi = Math.min(maxDepth, DEFAULT_VISIBLE_LEVELS - 1);
      panel.setDepthBounds(maxDepth, 0, hi);
      view.setDepthRange(0, hi);
      panel.setStats(ready.stats);
      panel.setStatus(`Ready: ${ready.stats.triangles.toLocaleString('en-US')} triangles.`);
      document.body.dataset.ready = 'true';
    })
    .catch((err: Error) => {
      if (err.message !== 'superseded') panel.setStatus('');
    });

  installTestHooks(view);
}

boot();
