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

export interface PlayerOptions {
  /** The cursor moved (by the player, the scrubber or a key). */
  onSeek(cursor: number): void;
  /** A short description of step k for the scrubber's aria-valuetext. */
  describe?(cursor: number): string;
}

const fmt = new Intl.NumberFormat('en-US');

export const SPEEDS: readonly number[] = [1, 2, 4, 8, 16, 32, 64, 256, 1024];

function button(label: string, text: string, testid: string): HTMLButtonElement {
  const b = document.createElement('button');
  b.type = 'button';
  b.textContent = text;
  b.setAttribute('aria-label', label);
  b.title = label;
  b.dataset.testid = testid;
  return b;
}

export function prefersReducedMotion(): boolean {
  return typeof matchMedia === 'function' && matchMedia('(prefers-reduced-motion: reduce)').matches;
}

export class Player {
  readonly root: HTMLElement;
  private timeline: PlayerTimeline | null = null;
  private readonly firstBtn = button('First step (Home)', '|◀', 'player-first');
  private readonly backBtn = button('Step back (Left arrow)', '◀', 'player-back');
  private readonly playBtn = button('Play (Space)', 'Play', 'player-play');
  private readonly fwdBtn = button('Step forward (Right arrow)', '▶', 'player-forward');
  private readonly lastBtn = button('Last step (End)', '▶|', 'player-last');
  private readonly scrubber: HTMLInputElement;
  private readonly speed: HTMLSelectElement;
  private readonly readout: HTMLElement;
  private playingNow = false;
  private raf = 0;
  private lastTime = 0;
  private carry = 0;

  constructor(private readonly options: PlayerOptions) {
    this.root = document.createElement('div');
    this.root.className = 'player';
    this.root.setAttribute('role', 'group');
    this.root.setAttribute('aria-label', 'Step player');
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
    this.root.append(
      this.firstBtn,
      this.backBtn,
      this.playBtn,
      this.fwdBtn,
      this.lastBtn,
      this.scrubber,
      this.readout,
      speedLabel,
    );

    this.firstBtn.addEventListener('click', () => this.first());
    this.backBtn.addEventListener('click', () => this.stepBy(-1));
    this.playBtn.addEventListener('click', () => this.toggle());
    this.fwdBtn.addEventListener('click', () => this.stepBy(1));
    this.lastBtn.addEventListener('click', () => this.last());
    this.scrubber.addEventListener('input', () => {
      this.pause();
      this.seek(Number(this.scrubber.value));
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
    if (timeline) this.options.onSeek(timeline.cursor);
    if (timeline && opts.autoplay && !prefersReducedMotion()) this.play();
  }

  /** The timeline grew (a live build stream): refresh the scrubber's range. */
  refresh(): void {
    this.sync();
  }

  private seek(k: number): void {
    const tl = this.timeline;
    if (!tl) return;
    tl.seek(Math.max(-1, Math.min(tl.length - 1, Math.round(k))));
    this.sync();
    this.options.onSeek(tl.cursor);
  }

  first(): void {
    this.pause();
    this.seek(-1);
  }
  last(): void {
    this.pause();
    if (this.timeline) this.seek(this.timeline.length - 1);
  }
  stepBy(delta: number): void {
    this.pause();
    this.seek(this.cursor + delta);
  }

  toggle(): void {
    if (this.playingNow) this.pause();
    else this.play();
  }

  play(): void {
    const tl = this.timeline;
    if (!tl || tl.length === 0 || this.playingNow) return;
    if (tl.cursor >= tl.length - 1) this.seek(-1);
    this.playingNow = true;
    this.lastTime = performance.now();
    this.carry = 0;
    this.raf = requestAnimationFrame((t) => this.tick(t));
    this.sync();
  }

  pause(): void {
    if (!this.playingNow) return;
    this.playingNow = false;
    cancelAnimationFrame(this.raf);
    this.sync();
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
      this.seek(tl.cursor + steps);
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
    this.playBtn.textContent = this.playingNow ? 'Pause' : 'Play';
    this.playBtn.setAttribute('aria-label', this.playingNow ? 'Pause (Space)' : 'Play (Space)');
    this.playBtn.title = this.playBtn.getAttribute('aria-label')!;
    this.playBtn.setAttribute('aria-pressed', String(this.playingNow));
    this.readout.textContent = none ? 'No steps yet' : `Step ${fmt.format(k + 1)} / ${fmt.format(n)}`;
    this.scrubber.setAttribute(
      'aria-valuetext',
      none ? 'no steps' : `step ${k + 1} of ${n}${this.options.describe ? `: ${this.options.describe(k)}` : ''}`,
    );
  }
}
