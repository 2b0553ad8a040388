/**
 * Keeps the tree on screen equal to what the app state asks for: when the state's scene, engine or build settings
 * (strategy, bins, leaf size) differ from the tree shown, loads the scene in the worker with them and puts the
 * result on screen (view, panel, visualizer). Also the two ways a user's own mesh comes in (the drop zone, and the
 * embed API's loadMesh), which change the state only once the file has loaded, so a bad file loses nothing.
 */
import { sceneBuildDefaults, withoutCoincidentFallback, type AppState, type StateStore } from '../app/state';
import type { WorkTracker } from '../app/work';
import { formatBytes } from '../scenes/files';
import {
  DEFAULT_SCENE_ID,
  findScene,
  USER_FILE_CAMERA,
  USER_FILE_EFFECTS,
  type SceneDescription,
} from '../scenes/registry';
import type { SceneView } from '../view/scene-view';
import { CANCELLED, SUPERSEDED, type BVHWorkerClient, type SceneReady } from '../worker/client';
import type { WireBuildOptions } from '../worker/protocol';
import type { Visualizer } from './app';
import type { Gallery } from './gallery';
import { loadReport } from './load-stages';
import type { Panel } from './panel';

/** The part of the state that decides the tree. */
type TreeKey = Pick<AppState, 'scene' | 'engine' | 'strategy' | 'bins' | 'leafSize' | 'coincidentFallback'>;

const keyOf = (s: Readonly<AppState>): string =>
  JSON.stringify([s.scene, s.engine, s.strategy, s.bins, s.leafSize, withoutCoincidentFallback(s)] satisfies unknown[]);

const buildOf = (s: TreeKey, base: WireBuildOptions = { strategy: s.strategy }): WireBuildOptions => {
  const build: WireBuildOptions = { ...base, strategy: s.strategy, bins: s.bins, maxLeafSize: s.leafSize };
  if (withoutCoincidentFallback(s)) build.coincidentFallback = false;
  return build;
};

export interface SceneLoaderParts {
  store: StateStore;
  client: BVHWorkerClient;
  view: SceneView;
  panel: Panel;
  visualizer: Visualizer;
  gallery: Gallery;
  work: WorkTracker;
}

export class SceneLoader {
  /** What the page shows now (null until the first load); a failed load leaves it as it was. */
  private shown: { key: string; triangles: number; engineNotice: string | null; state: AppState } | null = null;
  private inflight: string | null = null;
  /** A copy of the user's file, so it can be built again with other settings (the original is transferred). */
  private file: { name: string; bytes: ArrayBuffer; size: string } | null = null;
  /** performance.now() when the load in flight (the latest one: it replaces any older) was requested. */
  private requestedAt = 0;
  /** Counts scenes put on screen, so the load report of a replaced scene is dropped. */
  private shownCount = 0;
  /** Status prefix for the 'load' phase of the request in flight ("Loading Stanford bunny", "Parsing mesh.obj"). */
  loadingLabel = 'Loading mesh';

  constructor(private readonly parts: SceneLoaderParts) {
    parts.store.subscribe((s) => this.follow(s));
  }

  /** A load or rebuild of the scene is in flight (it will set the status line itself when it lands). */
  get loading(): boolean {
    return this.inflight !== null;
  }

  /** "Ready: N triangles.", with an engine fallback (WASM failed to load) kept as long as the scene is shown. */
  readyStatus(): string {
    const s = this.shown;
    if (!s) return '';
    return `Ready: ${s.triangles.toLocaleString('en-US')} triangles.${s.engineNotice ? ` ${s.engineNotice}` : ''}`;
  }

  /** Loads what the current state asks for (the first load, after the state was read from the URL). */
  start(): Promise<void> {
    return this.follow(this.parts.store.get()) ?? Promise.resolve();
  }

  /** Starts a load when the state asks for another tree than the one shown (or on its way). */
  private follow(s: Readonly<AppState>): Promise<void> | null {
    const key = keyOf(s);
    if (key === this.inflight) return null;
    // Back on the tree on screen while another load is on its way (a state that passed through another scene, as
    // Back to a lesson step does): load it again, which cancels the other, so neither the view nor the worker ends
    // on the scene the state only passed through.
    if (key === this.shown?.key && this.inflight === null) return null;
    return s.scene.startsWith('file:') ? this.rebuildFile(s, key) : this.loadGallery(s, key);
  }

  private loadGallery(s: Readonly<AppState>, key: string): Promise<void> {
    const { panel, gallery, client } = this.parts;
    const scene = findScene(s.scene) ?? findScene(DEFAULT_SCENE_ID)!;
    gallery.setScene(scene.id);
    if (!this.shown) panel.setScene(scene.title, scene.purpose);
    this.loadingLabel = `Loading ${scene.title}`;
    panel.setStatus(`${this.loadingLabel}…`, 0);
    this.inflight = key;
    // A prefetched mesh (main.ts) began downloading before this request: the load report counts from there.
    this.requestedAt = client.takePrefetchTime(scene.id) ?? performance.now();
    const job = client.loadScene(scene.id, buildOf(s, scene.build), s.engine).then((ready) => {
      if (this.inflight === key) this.inflight = null;
      this.show(ready, scene, key, s);
    });
    return this.settle(job, key);
  }

  private rebuildFile(s: Readonly<AppState>, key: string): Promise<void> {
    const f = this.file;
    if (!f || `file:${f.name}` !== s.scene) {
      this.parts.panel.setError(`${s.scene.slice(5)} is no longer held by the page: open the file again.`);
      return Promise.resolve();
    }
    this.inflight = key;
    this.requestedAt = performance.now();
    this.loadingLabel = `Building ${f.name}`;
    this.parts.panel.setStatus(`${this.loadingLabel}…`, 0);
    const job = this.parts.client.loadFile(f.name, f.bytes.slice(0), buildOf(s), s.engine).then((ready) => {
      if (this.inflight === key) this.inflight = null;
      this.showFile(ready, f, key, s);
    });
    return this.settle(job, key);
  }

  /** Tracks a load; a failure (not a replacement) puts the state back to what is on screen. */
  private settle(job: Promise<void>, key: string): Promise<void> {
    const tracked = job.catch((err: Error) => {
      if (this.inflight === key) this.inflight = null;
      if (err.message === SUPERSEDED || err.message === CANCELLED) return;
      this.parts.panel.setStatus(this.readyStatus());
      if (this.shown) {
        const { scene, engine, strategy, bins, leafSize, coincidentFallback } = this.shown.state;
        this.parts.store.set({ scene, engine, strategy, bins, leafSize, coincidentFallback });
      }
      throw err;
    });
    this.parts.work.track(tracked);
    return tracked;
  }

  /**
   * Opens the user's mesh (dropped, picked, or sent by a host page). The state changes only once it has loaded;
   * the promise rejects with the file's error and the current scene stays.
   */
  loadFile(fileName: string, bytes: ArrayBuffer): Promise<void> {
    const { panel, store, client } = this.parts;
    const size = formatBytes(bytes.byteLength);
    const copy = { name: fileName, bytes: bytes.slice(0), size };
    panel.setError('');
    this.loadingLabel = `Parsing ${fileName}`;
    panel.setStatus(`${this.loadingLabel}…`, 0);
    // The file's own defaults (the state after the scene change), so the tree matches the state that follows.
    const id = `file:${fileName}`;
    const next: AppState = { ...store.get(), scene: id, ...sceneBuildDefaults(id) };
    const key = keyOf(next);
    this.inflight = key;
    this.requestedAt = performance.now();
    const job = client.loadFile(fileName, bytes, buildOf(next), next.engine).then((ready) => {
      if (this.inflight === key) this.inflight = null;
      this.file = copy;
      this.showFile(ready, copy, key, null);
    });
    return this.settle(job, key);
  }

  private showFile(ready: SceneReady, f: { name: string; size: string }, key: string, s: Readonly<AppState> | null) {
    const { store, gallery } = this.parts;
    const id = `file:${f.name}`;
    // A new file becomes the state's scene first (so the modes see the new state), then goes on screen.
    this.shown = {
      key,
      triangles: ready.stats.triangles,
      engineNotice: ready.stats.engineNotice,
      state: s ?? store.get(),
    };
    if (store.get().scene !== id) store.set({ scene: id });
    this.shown.state = { ...store.get() };
    const n = ready.stats.triangles.toLocaleString('en-US');
    this.put(ready, USER_FILE_CAMERA, f.name, `Your file (${f.size}, ${n} triangles), parsed in this browser.`, id, [
      ...USER_FILE_EFFECTS,
    ]);
    gallery.setFile(f.name);
  }

  private show(ready: SceneReady, scene: SceneDescription, key: string, s: Readonly<AppState>): void {
    this.shown = { key, triangles: ready.stats.triangles, engineNotice: ready.stats.engineNotice, state: { ...s } };
    this.put(ready, scene.camera, scene.title, scene.purpose, scene.id, [...scene.effects]);
  }

  private put(
    ready: SceneReady,
    camera: SceneDescription['camera'],
    title: string,
    purpose: string,
    id: string,
    effects: SceneDescription['effects'],
  ): void {
    const { view, panel, visualizer } = this.parts;
    // The scene-ready message, from its posting in the worker to here (both clocks on the shared time origin).
    const transfer = Math.max(0, performance.timeOrigin + performance.now() - ready.sentAt);
    const t0 = performance.now();
    view.setData({
      positions: ready.positions,
      indices: ready.indices,
      attributes: ready.attributes,
      boxes: ready.boxes,
      camera,
    });
    const setDataMs = performance.now() - t0;
    const requestedAt = this.requestedAt;
    const token = ++this.shownCount;
    panel.setLoadReport(null);
    void view.whenFramed().then(({ render, present }) => {
      if (token !== this.shownCount) return;
      const stages = { ...ready.stages, transfer, upload: setDataMs + render, firstFrame: present };
      panel.setLoadReport(loadReport(stages, performance.now() - requestedAt));
    });
    panel.setScene(title, purpose);
    panel.setStats(ready.stats);
    visualizer.sceneReady(ready, effects);
    panel.setStatus(this.readyStatus());
    document.body.dataset.scene = id;
    document.body.dataset.ready = 'true';
  }
}
