/**
 * The host page's helper for an embedded BVH Lab (message API version 1, docs/embed.md): wraps the messages in
 * promises. Self-contained (no imports), so it also loads as a plain ES module from the built site:
 *
 *   import { BVHLab } from 'https://<where BVH Lab is>/embed/host.js';
 *   const lab = await BVHLab.attach(document.querySelector('iframe'));
 *   await lab.command('seek', { step: 5 });          // resolves once step 5 is on screen
 *   lab.on('state', ({ state }) => console.log(state.step));
 */

/** The frame's app state, as the frame sends it (src/app/state.ts AppState). */
export interface LabState {
  scene: string;
  engine: string;
  strategy: string;
  bins: number;
  leafSize: number;
  triangle: string;
  mode: string;
  ray: { origin: [number, number, number]; direction: [number, number, number] } | null;
  step: number;
  depth: [number, number];
  leavesOnly: boolean;
  touchedOnly: boolean;
  heatMetric: string;
  camera: { position: [number, number, number]; target: [number, number, number] } | null;
  selected: number;
  highlight: { node: number; label: string }[];
  farFirst: boolean;
  noClosestHitPruning: boolean;
  unpaddedBoxes: boolean;
  coincidentFallback: boolean;
  lesson: string | null;
  lessonStep: number;
  [field: string]: unknown;
}

/** Each command's arguments. */
export interface LabCommands {
  getState: undefined;
  setState: Partial<LabState>;
  play: undefined;
  pause: undefined;
  seek: { step: number };
  stepForward: undefined;
  stepBack: undefined;
  castRay: { origin: [number, number, number]; direction: [number, number, number] };
  setScene: { scene: string };
  setStrategy: { strategy: string };
  setMode: { mode: string };
  loadMesh: { name: string; bytes: ArrayBuffer };
}

/** Each event's data. */
export interface LabEvents {
  ready: { version: number; state: LabState };
  state: { state: LabState };
  resize: { height: number };
  error: { message: string };
}

export interface AttachOptions {
  /** The frame's origin (default: the origin of the iframe's src). Messages from anywhere else are ignored. */
  origin?: string;
  /** Reject attach() if the frame is not ready within this many ms (default: wait as long as it takes). */
  timeoutMs?: number;
  /** Size the iframe's height from the frame's resize events (default true). */
  autoHeight?: boolean;
}

interface Incoming {
  bvhlab: 1;
  event: string;
  id?: number | string;
  data?: Record<string, unknown>;
}

export class BVHLab {
  /** The frame's state as of its last ready or state event. */
  state: LabState | null = null;
  private nextId = 1;
  private readonly pending = new Map<number, { resolve(v: unknown): void; reject(e: Error): void }>();
  private readonly listeners = new Map<string, Set<(data: never) => void>>();
  private readonly onMessage: (e: MessageEvent) => void;

  private constructor(
    readonly iframe: HTMLIFrameElement,
    readonly origin: string,
  ) {
    this.onMessage = (e) => this.receive(e);
    window.addEventListener('message', this.onMessage);
  }

  /**
   * Resolves once the frame has drawn its first scene (its ready event, or the answer to a getState sent in case
   * the ready event went by before this call).
   */
  static attach(iframe: HTMLIFrameElement, options: AttachOptions = {}): Promise<BVHLab> {
    const origin = options.origin ?? new URL(iframe.src, location.href).origin;
    const lab = new BVHLab(iframe, origin);
    if (options.autoHeight !== false) lab.on('resize', ({ height }) => (iframe.style.height = `${height}px`));
    return new Promise<BVHLab>((resolve, reject) => {
      let done = false;
      const finish = (state: LabState | null) => {
        if (done) return;
        done = true;
        if (state) lab.state = state;
        resolve(lab);
      };
      lab.on('ready', ({ state }) => finish(state));
      const probe = () =>
        lab.command('getState').then(
          (s) => finish(s as LabState),
          () => undefined,
        );
      // The frame answers commands only once ready, so the probe's answer means ready too.
      if (iframe.contentWindow) void probe();
      iframe.addEventListener('load', () => void probe(), { once: true });
      if (options.timeoutMs !== undefined) {
        setTimeout(() => {
          if (done) return;
          done = true;
          lab.detach();
          reject(new Error(`BVH Lab in ${iframe.src} was not ready within ${options.timeoutMs} ms`));
        }, options.timeoutMs);
      }
    });
  }

  /** Sends a command; resolves with its result once its effect is on screen, rejects with the frame's error. */
  command<K extends keyof LabCommands>(
    name: K,
    ...rest: LabCommands[K] extends undefined ? [args?: undefined] : [args: LabCommands[K], transfer?: Transferable[]]
  ): Promise<unknown> {
    const [args, transfer] = rest as [unknown, Transferable[] | undefined];
    const id = this.nextId++;
    const target = this.iframe.contentWindow;
    if (!target) return Promise.reject(new Error('the iframe has no window (not in the document?)'));
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject });
      const message: Record<string, unknown> = { bvhlab: 1, id, command: name };
      if (args !== undefined) message.args = args;
      target.postMessage(message, this.origin, transfer ?? []);
    });
  }

  /** Listens to an event (ready, state, resize, error); returns the function that stops listening. */
  on<K extends keyof LabEvents>(event: K, fn: (data: LabEvents[K]) => void): () => void {
    let set = this.listeners.get(event);
    if (!set) this.listeners.set(event, (set = new Set()));
    set.add(fn as (data: never) => void);
    return () => set.delete(fn as (data: never) => void);
  }

  /** Stops listening to the frame; pending commands reject. */
  detach(): void {
    window.removeEventListener('message', this.onMessage);
    for (const p of this.pending.values()) p.reject(new Error('detached'));
    this.pending.clear();
  }

  private receive(e: MessageEvent): void {
    if (e.source !== this.iframe.contentWindow || e.origin !== this.origin) return;
    const m = e.data as Incoming;
    if (typeof m !== 'object' || m === null || m.bvhlab !== 1 || typeof m.event !== 'string') return;
    if (m.event === 'reply') {
      const p = typeof m.id === 'number' ? this.pending.get(m.id) : undefined;
      if (!p) return;
      this.pending.delete(m.id as number);
      const d = m.data ?? {};
      if (d.ok === true) p.resolve(d.result);
      else p.reject(new Error(typeof d.error === 'string' ? d.error : 'the command failed'));
      return;
    }
    if ((m.event === 'ready' || m.event === 'state') && m.data?.state) this.state = m.data.state as LabState;
    for (const fn of this.listeners.get(m.event) ?? []) (fn as (d: unknown) => void)(m.data ?? {});
  }
}

/** The same as BVHLab.attach. */
export const attach = BVHLab.attach;
