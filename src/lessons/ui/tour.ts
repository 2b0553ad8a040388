/**
 * The tour's player: the 60-second tour is a lesson whose steps advance by themselves after their `seconds`.
 * Play/pause (button or K), a scrubber over the whole tour (arrow keys on it move by a second), the lesson time
 * elapsed, and optional read-aloud through the browser's speech synthesis (off by default). Under
 * prefers-reduced-motion the tour waits for Play instead of starting by itself. The clock runs on lesson time:
 * `rate` speeds it up (tests), and the tour reports the lesson time it took in data-lesson-ms.
 */
export interface TourHooks {
  rate: number;
  go(step: number): void;
  stepCount(): number;
  stepSeconds(step: number): number;
  caption(): string;
}

const TICK_MS = 100;

function reducedMotion(): boolean {
  return typeof matchMedia === 'function' && matchMedia('(prefers-reduced-motion: reduce)').matches;
}

export class TourControls {
  readonly root: HTMLElement;
  private readonly playBtn: HTMLButtonElement;
  private readonly scrub: HTMLInputElement;
  private readonly clock: HTMLElement;
  private readonly speak: HTMLInputElement;
  private active = false;
  private playing = false;
  private timer = 0;
  /** Lesson time (ms) since the tour's start, and where the current step began. */
  private t = 0;
  private step = 0;
  private lastSpoken = '';

  constructor(private readonly hooks: TourHooks) {
    this.root = document.createElement('div');
    this.root.className = 'tour-controls';
    this.root.setAttribute('role', 'group');
    this.root.setAttribute('aria-label', 'Tour player');
    this.root.setAttribute('data-testid', 'tour-controls');
    this.root.hidden = true;
    this.playBtn = document.createElement('button');
    this.playBtn.type = 'button';
    this.playBtn.setAttribute('data-testid', 'tour-play');
    this.playBtn.setAttribute('aria-keyshortcuts', 'K');
    this.playBtn.addEventListener('click', () => this.toggle());
    this.scrub = document.createElement('input');
    this.scrub.type = 'range';
    this.scrub.min = '0';
    this.scrub.step = '1';
    this.scrub.setAttribute('aria-label', 'Tour position, seconds');
    this.scrub.setAttribute('data-testid', 'tour-scrub');
    this.scrub.addEventListener('input', () => this.seek(Number(this.scrub.value) * 1000));
    this.clock = document.createElement('span');
    this.clock.className = 'tour-clock';
    this.clock.setAttribute('data-testid', 'tour-clock');
    const speakLabel = document.createElement('label');
    this.speak = document.createElement('input');
    this.speak.type = 'checkbox';
    this.speak.setAttribute('data-testid', 'tour-speak');
    this.speak.disabled = typeof speechSynthesis === 'undefined';
    this.speak.addEventListener('change', () => {
      if (this.speak.checked) this.say(true);
      else if (typeof speechSynthesis !== 'undefined') speechSynthesis.cancel();
    });
    speakLabel.append(this.speak, ' Read aloud');
    this.root.append(this.playBtn, this.scrub, this.clock, speakLabel);
    this.sync();
  }

  private total(): number {
    let s = 0;
    for (let i = 0; i < this.hooks.stepCount(); i++) s += this.hooks.stepSeconds(i);
    return s * 1000;
  }

  private startOf(step: number): number {
    let s = 0;
    for (let i = 0; i < step; i++) s += this.hooks.stepSeconds(i);
    return s * 1000;
  }

  /** Called when a lesson opens a step: shows the tour controls for the tour, and starts it on its first step. */
  setLesson(isTour: boolean, step: number): void {
    const starting = isTour && !this.active;
    this.active = isTour;
    this.root.hidden = !isTour;
    if (!isTour) {
      this.pause();
      return;
    }
    if (step !== this.step) {
      this.step = step;
      this.t = Math.max(this.t, 0);
      if (this.t < this.startOf(step) || this.t >= this.startOf(step + 1)) this.t = this.startOf(step);
    }
    this.scrub.max = String(Math.round(this.total() / 1000));
    if (starting) {
      this.t = this.startOf(step);
      this.root.dataset.state = 'ready';
      if (!reducedMotion()) this.play();
    }
    this.sync();
    this.say(false);
  }

  /** The learner moved by hand (Next, the step list): the clock jumps to that step's start. */
  userNavigated(step: number): void {
    if (!this.active) return;
    this.t = this.startOf(step);
  }

  toggle(): void {
    if (this.playing) this.pause();
    else this.play();
  }

  private play(): void {
    if (!this.active) return;
    if (this.t >= this.total()) this.seek(0);
    this.playing = true;
    this.root.dataset.state = 'playing';
    window.clearInterval(this.timer);
    this.timer = window.setInterval(() => this.tick(), TICK_MS);
    this.sync();
  }

  private pause(): void {
    this.playing = false;
    window.clearInterval(this.timer);
    if (this.active && this.root.dataset.state !== 'ended') this.root.dataset.state = 'paused';
    this.sync();
  }

  private tick(): void {
    this.t += TICK_MS * this.hooks.rate;
    const total = this.total();
    if (this.t >= total) {
      this.t = total;
      this.root.dataset.lessonMs = String(Math.round(total));
      this.pause();
      this.root.dataset.state = 'ended';
      this.sync();
      return;
    }
    const step = this.stepAt(this.t);
    if (step !== this.step) {
      this.step = step;
      this.hooks.go(step);
    }
    this.sync();
  }

  private stepAt(t: number): number {
    let acc = 0;
    const n = this.hooks.stepCount();
    for (let i = 0; i < n; i++) {
      acc += this.hooks.stepSeconds(i) * 1000;
      if (t < acc) return i;
    }
    return n - 1;
  }

  private seek(ms: number): void {
    this.t = Math.max(0, Math.min(this.total(), ms));
    if (this.root.dataset.state === 'ended') this.root.dataset.state = 'paused';
    const step = this.stepAt(this.t);
    if (step !== this.step) {
      this.step = step;
      this.hooks.go(step);
    }
    this.sync();
  }

  private sync(): void {
    this.playBtn.textContent = this.playing ? 'Pause' : 'Play';
    this.playBtn.setAttribute('aria-label', this.playing ? 'Pause the tour (K)' : 'Play the tour (K)');
    const s = Math.floor(this.t / 1000);
    this.scrub.value = String(s);
    this.scrub.setAttribute('aria-valuetext', `${s} of ${Math.round(this.total() / 1000)} seconds`);
    this.clock.textContent = `${s} s / ${Math.round(this.total() / 1000)} s`;
    this.root.dataset.lessonTime = String(Math.round(this.t));
  }

  /** Reads the caption aloud when read-aloud is on (and only once per caption). */
  say(force: boolean): void {
    if (!this.speak.checked || typeof speechSynthesis === 'undefined') return;
    const text = this.hooks.caption();
    if (!text || (!force && text === this.lastSpoken)) return;
    this.lastSpoken = text;
    speechSynthesis.cancel();
    speechSynthesis.speak(new SpeechSynthesisUtterance(text));
  }
}
