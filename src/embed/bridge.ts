/**
 * The frame side of the embed message API (version 1, src/embed/protocol.ts): runs the host's commands on the one
 * app state and answers each command that has an id with exactly one reply, once its effect is on screen; posts
 * ready, state (at most 10 a second), resize and error events. It talks to one origin only: ?origin= or else the
 * referrer's; messages from any other origin are ignored with one console warning, and every event is posted with
 * that origin as targetOrigin (never '*'), so with no known host nothing is sent at all.
 */
import { sceneOffersMode, type AppState } from '../app/state';
import { checkFileBeforeReading } from '../scenes/files';
import { normaliseOrigin } from './options';
import { API_VERSION, frameMessage, parseMessage, type Command, type CommandId, type FrameMessage } from './protocol';
import type { EmbedParts } from './frame';
import type { Visibility } from './visibility';

/** At most this many `state` events a second. */
const STATE_EVENTS_PER_SECOND = 10;

/** The one origin the frame talks to: ?origin=, else the referrer's origin, else none. */
export function hostOriginOf(named: string | null, referrer: string): string | null {
  if (named) return named;
  try {
    return referrer ? normaliseOrigin(new URL(referrer).origin) : null;
  } catch {
    return null;
  }
}

/** What the e2e tests read of the bridge inside the frame. */
export type EmbedTestWindow = Window & { __bvhlabEmbed?: { statePostedAt(): number[] } };

/** A command refused while running (a step beyond the timeline, a mode the scene does not offer). */
class Refused extends Error {}

const nextFrame = () => new Promise<void>((r) => requestAnimationFrame(() => r()));

export class EmbedBridge {
  private readonly warned = new Set<string>();
  private stateTimer = 0;
  private lastStateAt = 0;
  private ready = false;
  private lastHeight = -1;
  /** When each of the last state events was posted (performance.now() in this frame), read by the e2e rate check. */
  private readonly statePostedAt: number[] = [];
  /** Commands wait for the first scene: a command's effect is on screen only once there is a screen. */
  private markReady: () => void = () => {};
  private readonly readyNow = new Promise<void>((r) => (this.markReady = r));

  constructor(
    private readonly parts: EmbedParts,
    private readonly visibility: Visibility,
    private readonly host: string | null,
  ) {}

  start(): void {
    window.addEventListener('message', (e) => this.receive(e));
    void this.parts.first
      .catch(() => undefined)
      .then(() => this.settled())
      // A first load that failed is said in an error event; the frame still answers (a setScene may recover it).
      .catch((err: unknown) => this.error(err instanceof Error ? err.message : String(err)))
      .then(() => {
        this.ready = true;
        this.post(frameMessage('ready', { version: API_VERSION, state: this.state() }));
        this.markReady();
        this.reportHeight();
      });
    this.parts.store.subscribe(() => this.scheduleState());
    new ResizeObserver(() => this.reportHeight()).observe(document.body);
    // The host sees when a message arrives, not when it was sent (a busy host bunches them): tests read the frame's own times.
    (window as EmbedTestWindow).__bvhlabEmbed = { statePostedAt: () => [...this.statePostedAt] };
  }

  private state(): AppState {
    return structuredClone(this.parts.store.get()) as AppState;
  }

  /** Posts to the host, with the host's origin as targetOrigin; without a known host nothing is sent. */
  private post(message: FrameMessage): void {
    if (!this.host || window.parent === window) return;
    window.parent.postMessage(message, this.host);
  }

  private reportHeight(): void {
    if (!this.ready) return;
    // The content's own height (in embed mode the page's height follows its width, never the frame's height).
    const height = Math.ceil(document.body.getBoundingClientRect().height);
    if (height === this.lastHeight) return;
    this.lastHeight = height;
    this.post(frameMessage('resize', { height }));
  }

  private scheduleState(): void {
    if (!this.ready || this.stateTimer) return;
    const gap = 1000 / STATE_EVENTS_PER_SECOND;
    const wait = Math.max(0, this.lastStateAt + gap - performance.now());
    this.stateTimer = window.setTimeout(() => {
      this.stateTimer = 0;
      // Timers may fire a fraction of a millisecond early by this clock: wait out the rest, so the rule holds exactly.
      const now = performance.now();
      if (now - this.lastStateAt < gap) return this.scheduleState();
      this.lastStateAt = now;
      this.post(frameMessage('state', { state: this.state() }));
      if (this.statePostedAt.push(now) > 256) this.statePostedAt.shift();
    }, wait);
  }

  /** An error the host should know about (also shown in the page). */
  error(message: string): void {
    this.post(frameMessage('error', { message }));
  }

  private receive(e: MessageEvent): void {
    const parsed = parseMessage(e.data);
    if (parsed.kind === 'ignore') return;
    if (!this.host || e.origin !== this.host) {
      if (!this.warned.has(e.origin)) {
        this.warned.add(e.origin);
        console.warn(
          `BVH Lab: ignored a message from ${e.origin}; this frame talks to ${this.host ?? 'no host'} only (set ?origin= to the host page's origin).`,
        );
      }
      return;
    }
    if (parsed.kind === 'invalid') {
      this.reply(parsed.id, { ok: false, error: parsed.error });
      return;
    }
    void this.readyNow
      .then(() => this.run(parsed.command))
      .then(
        (result) => this.reply(parsed.id, result === undefined ? { ok: true } : { ok: true, result }),
        (err: unknown) => this.reply(parsed.id, { ok: false, error: err instanceof Error ? err.message : String(err) }),
      );
  }

  private reply(id: CommandId | undefined, data: Record<string, unknown>): void {
    if (id === undefined) return;
    this.post(frameMessage('reply', data, id));
  }

  /** Waits until the work a command caused is done and drawn; a failure of that work fails the command. */
  private async settled(mark = this.parts.work.mark()): Promise<void> {
    await this.parts.work.idle();
    const failures = this.parts.work.failuresSince(mark);
    if (failures.length) throw new Refused(failures.join('; '));
    if (!this.visibility.suspended) {
      await nextFrame();
      await nextFrame();
    }
  }

  private scene(): string {
    return this.parts.store.get().scene;
  }

  private requireMode(mode: string, command: string): void {
    if (!this.parts.visualizer.modeAllowed(mode) || !sceneOffersMode(this.scene(), mode)) {
      throw new Refused(`${command}: the scene "${this.scene()}" does not offer the ${mode} mode`);
    }
  }

  /** The active timeline's length, recorded first if the state asks for one; refuses when there is none. */
  private async timeline(command: string): Promise<number> {
    const n = await this.parts.visualizer.ensureTimeline();
    if (n === 0) {
      const mode = this.parts.store.get().mode;
      throw new Refused(`${command}: nothing to play in ${mode} mode${mode === 'ray' ? ' (cast a ray first)' : ''}`);
    }
    return n;
  }

  private async run(c: Command): Promise<unknown> {
    const { store, visualizer, loader } = this.parts;
    const mark = this.parts.work.mark();
    switch (c.command) {
      case 'getState':
        return this.state();
      case 'setState': {
        const next = { ...store.get(), ...c.patch };
        if (c.patch.mode !== undefined && !sceneOffersMode(next.scene, c.patch.mode)) {
          throw new Refused(`setState: mode: the scene "${next.scene}" does not offer the ${c.patch.mode} mode`);
        }
        store.set(c.patch);
        await this.settled(mark);
        return this.state();
      }
      case 'play':
        await this.timeline('play');
        this.visibility.play();
        return undefined;
      case 'pause':
        this.visibility.pause();
        return undefined;
      case 'seek': {
        const n = await this.timeline('seek');
        if (c.step > n - 1) throw new Refused(`seek: step ${c.step} is out of range -1..${n - 1}`);
        this.visibility.pause();
        store.set({ step: c.step });
        await this.settled(mark);
        return { step: store.get().step };
      }
      case 'stepForward':
      case 'stepBack': {
        const n = await this.timeline(c.command);
        const step = store.get().step;
        const to = step + (c.command === 'stepForward' ? 1 : -1);
        if (to < -1 || to > n - 1) {
          throw new Refused(`${c.command}: already at the ${to < -1 ? 'first' : 'last'} step (${step})`);
        }
        this.visibility.pause();
        store.set({ step: to });
        await this.settled(mark);
        return { step: store.get().step };
      }
      case 'castRay': {
        this.requireMode('ray', 'castRay');
        visualizer.cast(c.ray, false);
        await this.settled(mark);
        return { steps: visualizer.timelineLength() };
      }
      case 'setScene':
        store.set({ scene: c.scene });
        await this.settled(mark);
        return this.state();
      case 'setStrategy':
        store.set({ strategy: c.strategy });
        await this.settled(mark);
        return this.state();
      case 'setMode':
        this.requireMode(c.mode, 'setMode');
        store.set({ mode: c.mode });
        await this.settled(mark);
        return this.state();
      case 'loadMesh': {
        const refused = checkFileBeforeReading(c.name, c.bytes.byteLength);
        if (refused) throw new Refused(`loadMesh: ${refused}`);
        try {
          await loader.loadFile(c.name, c.bytes);
        } catch (err) {
          throw new Refused(`loadMesh: ${err instanceof Error ? err.message : String(err)}`);
        }
        await this.settled(this.parts.work.mark());
        return this.state();
      }
    }
  }
}
