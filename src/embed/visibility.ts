/**
 * When an embedded BVH Lab may draw and play. Off screen (IntersectionObserver against the top-level viewport) or
 * in a hidden tab (visibilitychange) it draws no frame and the player pauses; back in view it resumes if it was
 * playing. With ?autoplay=1 the timeline plays only while at least half the frame is visible. Under
 * prefers-reduced-motion nothing starts by itself.
 */
import type { StateStore } from '../app/state';
import type { Visualizer } from '../ui/app';
import { prefersReducedMotion } from '../ui/player';
import type { SceneView } from '../view/scene-view';
import type { EmbedOptions } from './options';

export class Visibility {
  /** Fraction of the frame inside the top-level viewport (1 until the observer says otherwise). */
  private ratio = 1;
  private hidden = document.visibilityState === 'hidden';
  /** The player was playing when the frame had to stop: play again once it may. */
  private resume = false;
  /** ?autoplay=1 asked to play, and it has not started yet. */
  private autoplayPending: boolean;
  /** ?autoplay=1: playing needs at least half the frame on screen (otherwise any part of it). */
  private readonly halfRule: boolean;
  private readonly view: SceneView;
  private readonly visualizer: Visualizer;

  constructor(parts: { options: EmbedOptions; view: SceneView; visualizer: Visualizer; store: StateStore }) {
    this.view = parts.view;
    this.visualizer = parts.visualizer;
    this.halfRule = parts.options.autoplay;
    this.autoplayPending = parts.options.autoplay && !prefersReducedMotion();
    if (typeof IntersectionObserver === 'function') {
      const io = new IntersectionObserver(
        (entries) => {
          const e = entries[entries.length - 1];
          this.ratio = e.isIntersecting ? e.intersectionRatio : 0;
          this.apply();
        },
        { threshold: [0, 0.01, 0.49, 0.5, 1] },
      );
      io.observe(document.documentElement);
    }
    document.addEventListener('visibilitychange', () => {
      this.hidden = document.visibilityState === 'hidden';
      this.apply();
    });
    // A timeline that arrives later (recorded after the load) is autoplayed once the frame may play.
    parts.store.subscribe(() => this.maybeAutoplay());
    document.body.addEventListener('bvhlab:timeline', () => this.maybeAutoplay());
  }

  /** Nothing of the frame is on screen, or the tab is hidden: no frames are drawn. */
  get suspended(): boolean {
    return this.hidden || this.ratio <= 0;
  }

  /** Whether the timeline may play now. */
  get mayPlay(): boolean {
    return !this.hidden && (this.halfRule ? this.ratio >= 0.5 : this.ratio > 0);
  }

  /** Plays now if the frame may play, else as soon as it may. */
  play(): void {
    if (this.mayPlay) this.visualizer.player.play();
    else this.resume = true;
  }

  pause(): void {
    this.resume = false;
    this.autoplayPending = false;
    this.visualizer.player.pause();
  }

  private apply(): void {
    const player = this.visualizer.player;
    if (player.playing && !this.mayPlay) {
      this.resume = true;
      player.pause();
    }
    this.view.setSuspended(this.suspended);
    if (this.resume && this.mayPlay) {
      this.resume = false;
      player.play();
    }
    this.maybeAutoplay();
  }

  private maybeAutoplay(): void {
    if (!this.autoplayPending || !this.mayPlay) return;
    if (this.visualizer.timelineLength() === 0) {
      // A build at a step is recorded on demand; a ray is recorded as soon as the state has one.
      void this.visualizer.ensureTimeline();
      return;
    }
    this.autoplayPending = false;
    this.visualizer.player.play();
  }
}
