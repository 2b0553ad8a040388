/**
 * The frame loop of moving scenes: calls `tick` once per animation frame ONLY while the scene is playing, the page
 * is visible (visibilitychange) and the view is on screen (IntersectionObserver). Paused, hidden or scrolled away,
 * no animation frame is even requested, so nothing is drawn.
 */
export class FrameLoop {
  private playing = false;
  private visible = typeof document === 'undefined' || document.visibilityState !== 'hidden';
  private onScreen = true;
  private raf = 0;
  private readonly observer: IntersectionObserver | null;
  private readonly onVisibility = () => {
    this.visible = document.visibilityState !== 'hidden';
    this.schedule();
  };

  constructor(
    element: HTMLElement,
    private readonly tick: () => void,
  ) {
    document.addEventListener('visibilitychange', this.onVisibility);
    this.observer =
      typeof IntersectionObserver === 'undefined'
        ? null
        : new IntersectionObserver((entries) => {
            this.onScreen = entries[entries.length - 1].isIntersecting;
            this.schedule();
          });
    this.observer?.observe(element);
  }

  /** Whether the loop would run now. */
  get running(): boolean {
    return this.playing && this.visible && this.onScreen;
  }
  get isPlaying(): boolean {
    return this.playing;
  }

  setPlaying(playing: boolean): void {
    this.playing = playing;
    this.schedule();
  }

  private schedule(): void {
    if (this.running) {
      if (this.raf === 0) this.raf = requestAnimationFrame(this.frame);
    } else if (this.raf !== 0) {
      cancelAnimationFrame(this.raf);
      this.raf = 0;
    }
  }

  private readonly frame = (): void => {
    this.raf = 0;
    if (!this.running) return;
    this.tick();
    this.schedule();
  };

  dispose(): void {
    this.playing = false;
    this.schedule();
    document.removeEventListener('visibilitychange', this.onVisibility);
    this.observer?.disconnect();
  }
}
