/**
 * Runs one effect of the scene on screen (see types.ts): imports its page module, starts its simulation in the
 * effect worker (spawned on first use, one per page), and drives frames through the FrameLoop: one step request in
 * flight, each answered frame drawn once. Adds the framework's part of the panel: a Play / Pause button (also the
 * WCAG 2.2.2 pause control), the frame readout and a status line for errors. Loaded by dynamic import only for scenes
 * that declare a loadable effect.
 */
import type { AppState, StateStore } from '../app/state';
import type { SceneEffect } from '../scenes/registry';
import type { SceneView } from '../view/scene-view';
import type { BoxSet, TreeStats } from '../worker/protocol';
import { EFFECT_MODULES } from './registry';
import { FrameLoop } from './frame-loop';
import { FrameRequests, type FrameRequest } from './frame-requests';
import type { FromEffectWorker, ToEffectWorker } from './worker/protocol';
import type { EffectFrameData, EffectParams, EffectView } from './types';

let worker: Worker | null = null;
let nextRun = 1;
const listeners = new Set<(msg: FromEffectWorker) => void>();

function effectWorker(): Worker {
  if (worker === null) {
    worker = new Worker(new URL('./worker/effect.worker.ts', import.meta.url), {
      type: 'module',
      name: 'effect-worker',
    });
    worker.onmessage = (e: MessageEvent<FromEffectWorker>) => {
      for (const l of listeners) l(e.data);
    };
  }
  return worker;
}

export interface RunnerHost {
  sceneId: string;
  /** The app state: motionPlaying and motionFrame drive the loop, the effect reads its settings from it. */
  store: StateStore;
  view: SceneView;
  /** The view's element (the frame loop runs only while it is on screen). */
  viewElement: HTMLElement;
  /** Where the effect's panel goes. */
  slot: HTMLElement;
  positions: Float32Array;
  indices: Uint32Array;
  /** A frame was drawn or the status changed (the shell redraws narration). */
  changed(): void;
  replaceTree(boxes: BoxSet, stats: TreeStats): void;
  /** The effect's step timeline changed (a recorded query arrived): the player takes it. */
  timelineChanged?(opts?: { autoplay?: boolean }): void;
}

export class EffectRunner {
  private readonly run = nextRun++;
  private readonly loop: FrameLoop;
  private readonly button: HTMLButtonElement;
  private readonly readout: HTMLElement;
  private readonly status: HTMLElement;
  private readonly root: HTMLElement;
  private effectView: EffectView | null = null;
  private started = false;
  private drawn = 0;
  private error: string | null = null;
  private sentParams = '';
  /** What to ask the worker for next; query effects (EffectModule.records) record their paused frames. */
  private requests = new FrameRequests(false);
  private readonly listener = (msg: FromEffectWorker) => this.receive(msg);

  private constructor(
    readonly effect: SceneEffect,
    private readonly host: RunnerHost,
  ) {
    this.root = document.createElement('div');
    this.root.className = 'effect-runner';
    this.button = document.createElement('button');
    this.button.type = 'button';
    this.button.dataset.testid = 'effect-play';
    this.button.addEventListener('click', () => this.setPlaying(!this.loop.isPlaying));
    this.button.setAttribute('aria-label', 'Play or pause the motion');
    this.readout = document.createElement('span');
    this.readout.className = 'effect-frame';
    this.readout.dataset.testid = 'effect-frame';
    this.status = document.createElement('p');
    this.status.className = 'effect-status';
    this.status.setAttribute('role', 'status');
    this.status.dataset.testid = 'effect-status';
    const bar = document.createElement('div');
    bar.className = 'effect-bar';
    bar.append(this.button, this.readout);
    this.root.append(bar, this.status);
    host.slot.replaceChildren(this.root);
    this.loop = new FrameLoop(host.viewElement, () => this.tick());
    listeners.add(this.listener);
    this.showPlaying();
  }

  /**
   * Loads the effect's module and starts its simulation at the state's frame; plays when the state says so, unless
   * the reader prefers reduced motion (then the state is set to paused).
   */
  static async start(effect: SceneEffect, host: RunnerHost): Promise<EffectRunner> {
    const load = EFFECT_MODULES[effect];
    if (!load) throw new Error(`no module for effect "${effect}"`);
    const mod = await load();
    const r = new EffectRunner(effect, host);
    r.requests = new FrameRequests(mod.records === true);
    const view = mod.createView({
      view: host.view,
      store: host.store,
      positions: host.positions,
      indices: host.indices,
      setParams: (params: EffectParams) => r.sendParams(params),
      replaceTree: (boxes, stats) => host.replaceTree(boxes, stats),
      timelineChanged: (opts) => host.timelineChanged?.(opts),
    });
    r.effectView = view;
    r.root.append(view.section);
    const state = host.store.get();
    const params = view.params(state);
    r.sentParams = JSON.stringify(params);
    r.post({
      type: 'start',
      run: r.run,
      simulation: mod.simulation,
      scene: {
        sceneId: host.sceneId,
        positions: host.positions.slice(),
        indices: host.indices.slice(),
        params,
      },
    });
    view.stateChanged?.(state);
    const reduced = typeof matchMedia === 'function' && matchMedia('(prefers-reduced-motion: reduce)').matches;
    // A link to a paused frame shows that frame; frame 0 is the mesh as loaded, already on screen. A query effect
    // records its first frame too (the mesh as loaded is not its query).
    if (state.motionFrame > 0 || mod.records === true) r.requests.seek(state.motionFrame);
    if (reduced && state.motionPlaying) host.store.set({ motionPlaying: false });
    else r.applyPlaying(state.motionPlaying);
    return r;
  }

  /**
   * The state changed: play or pause, seek, or send the effect's new params. Everything the change asks for is
   * settled before one request goes out (a cast changes the ray and pauses at once: one record, not a step then a
   * record).
   */
  stateChanged(s: Readonly<AppState>, prev: Readonly<AppState>): void {
    this.effectView?.stateChanged?.(s);
    const params = this.effectView?.params(s);
    const key = JSON.stringify(params);
    if (params && key !== this.sentParams) {
      this.sentParams = key;
      this.post({ type: 'params', run: this.run, params });
      // A query effect's paused frame is recorded again with the new params (a new probe, say).
      if (!s.motionPlaying) this.requests.recordHere();
    }
    if (s.motionFrame !== prev.motionFrame && s.motionFrame !== this.requests.frame) this.requests.seek(s.motionFrame);
    if (s.motionPlaying !== this.loop.isPlaying) this.applyPlaying(s.motionPlaying);
    else this.pump();
  }

  private post(msg: ToEffectWorker): void {
    effectWorker().postMessage(msg);
  }

  /** Play or Pause (the button, a key): written to the state; pausing also writes the frame on screen. */
  setPlaying(playing: boolean): void {
    if (playing && this.error !== null) return;
    this.host.store.set(playing ? { motionPlaying: true } : { motionPlaying: false, motionFrame: this.requests.frame });
  }

  private applyPlaying(playing: boolean): void {
    // A query effect paused: record the frame reached (once a step in flight has landed).
    if (!playing && this.loop.isPlaying) this.requests.recordHere();
    if (playing) this.requests.resumed();
    this.loop.setPlaying(playing && this.error === null);
    this.showPlaying();
    this.pump();
    this.host.changed();
  }

  /** Sends a pending seek or record when nothing is in flight. */
  private pump(): void {
    if (this.started) this.send(this.requests.next(this.loop.isPlaying));
  }

  private send(req: FrameRequest | null): void {
    if (req) this.post({ type: req.type, run: this.run, frame: req.frame });
  }

  /** Whether the loop plays. */
  get playing(): boolean {
    return this.loop.isPlaying;
  }

  /** A frame is asked for and not drawn yet. */
  get busy(): boolean {
    return this.requests.busy;
  }

  /** The effect's page part (a query mode reads its timeline and drawing from it). */
  get view(): EffectView | null {
    return this.effectView;
  }

  /**
   * Shows the frame on screen as in `state` instead of the app's (live, not recorded), while the learner drags its
   * point; the app state's params apply again at its next change or refresh().
   */
  preview(state: Readonly<AppState>): void {
    const params = this.effectView?.params(state);
    if (!params) return;
    this.post({ type: 'params', run: this.run, params });
    this.sentParams = JSON.stringify(params);
    this.send(this.requests.again());
  }

  /** Params from the effect's own controls (not the state): sent, and (query effects, paused) recorded again. */
  private sendParams(params: EffectParams): void {
    this.sentParams = JSON.stringify(params);
    this.post({ type: 'params', run: this.run, params });
    if (!this.loop.isPlaying) this.requests.recordHere();
    this.pump();
  }

  /** Sends the state's params again and (query effects, paused) records the frame on screen again. */
  refresh(): void {
    const s = this.host.store.get();
    const params = this.effectView?.params(s);
    if (!params) return;
    this.sentParams = JSON.stringify(params);
    this.post({ type: 'params', run: this.run, params });
    if (!s.motionPlaying) this.requests.recordHere();
    this.pump();
  }

  private showPlaying(): void {
    const p = this.loop.isPlaying;
    this.button.textContent = p ? 'Pause' : 'Play';
    this.button.setAttribute('aria-pressed', String(p));
    this.readout.textContent = `frame ${this.requests.frame}`;
  }

  private tick(): void {
    if (this.started) this.send(this.requests.tick());
  }

  private receive(msg: FromEffectWorker): void {
    if (msg.run !== this.run) return;
    if (msg.type === 'started') {
      this.started = true;
      this.pump();
      return;
    }
    this.requests.answered(msg.type === 'error' ? -1 : msg.frame);
    if (msg.type === 'error') {
      // The last good frame stays on screen; the loop stops until the scene is loaded again.
      this.error = msg.message;
      this.status.textContent = msg.frame >= 0 ? `Frame ${msg.frame} refused: ${msg.message}` : msg.message;
      this.loop.setPlaying(false);
      this.showPlaying();
      this.host.changed();
      if (this.host.store.get().motionPlaying) this.host.store.set({ motionPlaying: false });
      return;
    }
    // A frame asked for just before a pause is still drawn (at most one: one request is in flight at a time).
    this.drawn++;
    this.effectView?.frame(msg.data as EffectFrameData, msg.frame);
    this.readout.textContent = `frame ${msg.frame}`;
    this.host.view.requestRender();
    // Paused (or seeking): the state names the frame on screen, so a link reproduces it.
    if (!this.loop.isPlaying && this.host.store.get().motionFrame !== msg.frame) {
      this.host.store.set({ motionFrame: msg.frame });
    }
    this.pump();
    this.host.changed();
  }

  narration(): string {
    if (this.error !== null) return this.status.textContent ?? '';
    return this.effectView?.narration?.() ?? '';
  }

  snapshot(): Record<string, unknown> {
    return {
      effect: this.effect,
      playing: this.loop.isPlaying,
      running: this.loop.running,
      started: this.started,
      /** A step request is out (its frame is still to be drawn, even when paused). */
      inFlight: this.requests.busy,
      frame: this.requests.frame,
      framesDrawn: this.drawn,
      error: this.error,
      ...this.effectView?.snapshot?.(),
    };
  }

  dispose(): void {
    this.loop.dispose();
    listeners.delete(this.listener);
    this.post({ type: 'stop', run: this.run });
    this.effectView?.dispose();
    this.root.remove();
  }
}
