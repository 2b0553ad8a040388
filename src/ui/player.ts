/**
 * The player: first / step back / play-pause / step forward / last, a scrubber over every step, a speed control and
 * the keys Space, Left, Right, Home, End. It only moves a timeline's cursor (seek is instant both ways, see
 * src/app/timeline.ts) and tells the app; drawing is the app's job. While playing it runs one animation frame per
 * displayed step batch and stops the moment it pauses or reaches the end, so a paused page draws nothing.
 */

/** What the player needs from a timeline (src/app/timeline.ts Timeline satisfies it). */
export interface PlayerTimeline {
  readonly length: number;
  readonly cursor: number;
  seek(k: number): unknown;
}

/** Why the cursor moved: a step taken by hand (a button, a key, the scrubber), playback, or the page itself. */
export type SeekCause = 'hand' | 'play' | 'page';

export interface PlayerOptions {
  /** The cursor moved (by the player, the scrubber or a key). */
  onSeek(cursor: number, cause: SeekCause): void;
  /** Playback started or stopped (by hand, or at the end of the timeline). */
  onPlayingChange?(playing: boolean): void;
  /** A short description of step k for the scrubber's aria-valuetext. */
  describe?(cursor: number): string;
}

const fmt = new Intl.NumberFormat('en-US');

export const SPEEDS: readonly number[] = [1, 2, 4, 8, 16, 32, 64, 256, 1024];

const SVG = 'http://www.w3.org/2000/svg';
/** The step buttons' glyphs, drawn (not typed) so the button's name is its label alone (24 x 24 view box). */
const ICONS: Record<string, string> = {
  first: 'M6 5h2.5v14H6zM19 5v14L9 12z',
  back: 'M17 5v14L6 12z',
  forward: 'M7 5v14l11-7z',
  last: 'M15.5 5H18v14h-2.5zM5 5v14l10-7z',
};

/** An icon button: its accessible name is `label`; `keys` (aria-keyshortcuts) and the tooltip name its key. */
function iconButton(label: string, icon: string, key: string, keyName: string, testid: string): HTMLButtonElement {
  const b = document.createElement('button');
  b.type = 'button';
  b.className = 'icon';
  const svg = document.createElementNS(SVG, 'svg');
  svg.setAttribute('viewBox', '0 0 24 24');
  svg.setAttribute('aria-hidden', 'true');
  svg.setAttribute('focusable', 'false');
  const path = document.createElementNS(SVG, 'path');
  path.setAttribute('d', ICONS[icon]);
  svg.append(path);
  b.append(svg);
  b.setAttribute('aria-label', label);
  b.setAttribute('aria-keyshortcuts', key);
  b.title = `${label} (${keyName})`;
  b.dataset.testid = testid;
  return b;
}

export function prefersReducedMotion(): boolean {
  return typeof matchMedia === 'function' && matchMedia('(prefers-reduced-motion: reduce)').matches;
}

export class Player {
  readonly root: HTMLElement;
  private timeline: PlayerTimeline | null = null;
  private readonly firstBtn = iconButton('First step', 'first', 'Home', 'Home', 'player-first');
  private readonly backBtn = iconButton('Step back', 'back', 'ArrowLeft', 'Left arrow', 'player-back');
  private readonly playBtn = document.createElement('button');
  private readonly fwdBtn = iconButton('Step forward', 'forward', 'ArrowRight', 'Right arrow', 'player-forward');
  private readonly lastBtn = iconButton('Last step', 'last', 'End', 'End', 'player-last');
  private readonly scrubber: HTMLInputElement;
  private readonly speed: HTMLSelectElement;
  private readonly readout: HTMLElement;
  private playingNow = false;
  private raf = 0;
  private lastTime = 0;
  private carry = 0;

  constructor(private readonly options: PlayerOptions) {
    // A named region (landmark) of its own, so a screen reader user can jump to it.
    this.root = document.createElement('section');
    this.root.className = 'player';
    this.root.setAttribute('aria-label', 'Step player');
    this.playBtn.type = 'button';
    this.playBtn.className = 'play';
    this.playBtn.dataset.testid = 'player-play';
    this.playBtn.setAttribute('aria-keyshortcuts', 'Space');
    this.scrubber = document.createElement('input');
    this.scrubber.type = 'range';
    this.scrubber.min = '-1';
    this.scrubber.max = '-1';
    this.scrubber.value = '-1';
    this.scrubber.step = '1';
    this.scrubber.dataset.testid = 'player-scrubber';
    this.scrubber.setAttribute('aria-label', 'Step');
    this.speed = document.createElement('select');
    this.speed.dataset.testid = 'player-speed';
    this.speed.setAttribute('aria-label', 'Speed (steps per second)');
    for (const s of SPEEDS) {
      const o = document.createElement('option');
      o.value = String(s);
      o.textContent = `${s}/s`;
      this.speed.append(o);
    }
    this.speed.value = '8';
    this.readout = document.createElement('span');
    this.readout.className = 'player-readout';
    this.readout.dataset.testid = 'player-step';
    const speedLabel = document.createElement('label');
    speedLabel.className = 'player-speed';
    speedLabel.append('Speed ', this.speed);
    this.speed.setAttribute('aria-label', 'Speed, steps per second');
    // Three groups that wrap as whole rows on a narrow screen: the buttons, the scrubber, the readout and speed.
    const buttons = document.createElement('div');
    buttons.className = 'player-buttons';
    buttons.append(this.firstBtn, this.backBtn, this.playBtn, this.fwdBtn, this.lastBtn);
    const tail = document.createElement('div');
    tail.className = 'player-tail';
    tail.append(this.readout, speedLabel);
    this.root.append(buttons, this.scrubber, tail);

    this.firstBtn.addEventListener('click', () => this.first());
    this.backBtn.addEventListener('click', () => this.stepBy(-1));
    this.playBtn.addEventListener('click', () => this.toggle());
    this.fwdBtn.addEventListener('click', () => this.stepBy(1));
    this.lastBtn.addEventListener('click', () => this.last());
    this.scrubber.addEventListener('input', () => {
      this.pause();
      this.seek(Number(this.scrubber.value), 'hand');
    });
    this.sync();
  }

  get playing(): boolean {
    return this.playingNow;
  }

  get cursor(): number {
    return this.timeline ? this.timeline.cursor : -1;
  }

  setSpeed(stepsPerSecond: number): void {
    const best = SPEEDS.reduce((a, b) => (Math.abs(b - stepsPerSecond) < Math.abs(a - stepsPerSecond) ? b : a));
    this.speed.value = String(best);
  }

  /** Attaches a timeline (null: nothing to play). Autoplay starts from the start unless reduced motion is asked for. */
  setTimeline(timeline: PlayerTimeline | null, opts: { autoplay?: boolean; at?: number } = {}): void {
    this.pause();
    this.timeline = timeline;
    if (timeline) timeline.seek(opts.at ?? -1);
    this.sync();
    if (timeline) this.options.onSeek(timeline.cursor, 'page');
    if (timeline && opts.autoplay && !prefersReducedMotion()) this.play();
  }

  /** The timeline grew (a live build stream): refresh the scrubber's range. */
  refresh(): void {
    this.sync();
  }

  private seek(k: number, cause: SeekCause): void {
    const tl = this.timeline;
    if (!tl) return;
    tl.seek(Math.max(-1, Math.min(tl.length - 1, Math.round(k))));
    this.sync();
    this.options.onSeek(tl.cursor, cause);
  }

  first(): void {
    this.pause();
    this.seek(-1, 'hand');
  }
  last(): void {
    this.pause();
    if (this.timeline) this.seek(this.timeline.length - 1, 'hand');
  }
  stepBy(delta: number): void {
    this.pause();
    this.seek(this.cursor + delta, 'hand');
  }

  toggle(): void {
    if (this.playingNow) this.pause();
    else this.play();
  }

  play(): void {
    const tl = this.timeline;
    if (!tl || tl.length === 0 || this.playingNow) return;
    if (tl.cursor >= tl.length - 1) this.seek(-1, 'play');
    this.playingNow = true;
    this.lastTime = performance.now();
    this.carry = 0;
    this.raf = requestAnimationFrame((t) => this.tick(t));
    this.sync();
    this.options.onPlayingChange?.(true);
  }

  pause(): void {
    if (!this.playingNow) return;
    this.playingNow = false;
    cancelAnimationFrame(this.raf);
    this.sync();
    this.options.onPlayingChange?.(false);
  }

  private tick(time: number): void {
    const tl = this.timeline;
    if (!this.playingNow || !tl) return;
    const dt = Math.min(0.25, Math.max(0, (time - this.lastTime) / 1000));
    this.lastTime = time;
    this.carry += dt * Number(this.speed.value);
    const steps = Math.floor(this.carry);
    if (steps > 0) {
      this.carry -= steps;
      this.seek(tl.cursor + steps, 'play');
    }
    if (tl.cursor >= tl.length - 1) {
      this.pause();
      return;
    }
    this.raf = requestAnimationFrame((t) => this.tick(t));
  }

  /** Global keys: Space, Left, Right, Home, End. Returns true when the key was used. */
  handleKey(e: KeyboardEvent): boolean {
    if (!this.timeline || e.ctrlKey || e.metaKey || e.altKey) return false;
    switch (e.key) {
      case ' ':
        this.toggle();
        return true;
      case 'ArrowLeft':
        this.stepBy(e.shiftKey ? -10 : -1);
        return true;
      case 'ArrowRight':
        this.stepBy(e.shiftKey ? 10 : 1);
        return true;
      case 'Home':
        this.first();
        return true;
      case 'End':
        this.last();
        return true;
      default:
        return false;
    }
  }

  private sync(): void {
    const tl = this.timeline;
    const n = tl ? tl.length : 0;
    const k = tl ? tl.cursor : -1;
    this.scrubber.max = String(n - 1);
    this.scrubber.value = String(k);
    const none = !tl || n === 0;
    for (const b of [this.firstBtn, this.backBtn, this.playBtn, this.fwdBtn, this.lastBtn]) b.disabled = none;
    this.scrubber.disabled = none;
    if (!none) {
      this.firstBtn.disabled = this.backBtn.disabled = k < 0;
      this.fwdBtn.disabled = this.lastBtn.disabled = k >= n - 1;
    }
    // The name is the visible word (Play or Pause): a toggle's name changes or its pressed state does, not both.
    this.playBtn.textContent = this.playingNow ? 'Pause' : 'Play';
    this.playBtn.title = `${this.playBtn.textContent} (Space)`;
    this.readout.textContent = none ? 'No steps yet' : `Step ${fmt.format(k + 1)} / ${fmt.format(n)}`;
    this.scrubber.setAttribute(
      'aria-valuetext',
      none ? 'no steps' : `step ${k + 1} of ${n}${this.options.describe ? `: ${this.options.describe(k)}` : ''}`,
    );
  }
}
