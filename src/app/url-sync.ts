/**
 * The URL follows the app state: every change is written with history.replaceState (no reload, no history entry
 * per step; at most a few writes a second while a timeline plays), except a change of scene picked by the user,
 * which gets its own entry so Back returns to the previous scene. Back and Forward read the URL into the state.
 * Page options (embed, controls, autoplay, origin) stay in the URL as they were.
 */
import { stateFromSearch, stateToSearch, type AppState, type StateStore } from './state';

/** Shortest time between two URL writes while the state keeps changing (a playing timeline). */
const WRITE_INTERVAL_MS = 250;

export class UrlSync {
  private timer = 0;
  private lastWrite = 0;
  private pushNext = false;

  constructor(
    private readonly store: StateStore,
    /** Shows the problems of a URL read on Back / Forward. */
    private readonly onProblems: (problems: string[]) => void,
  ) {
    store.subscribe((s) => this.changed(s));
    window.addEventListener('popstate', () => {
      const { state, problems } = stateFromSearch(location.search);
      this.onProblems(problems);
      store.set(state);
    });
  }

  /** The next state change is a navigation (a scene picked in the gallery): it gets its own history entry. */
  navigation(): void {
    this.pushNext = true;
  }

  /** The URL of a state, as a full address (for "Copy link" and "Open in BVH Lab"), without page options. */
  static linkOf(s: Readonly<AppState>, base: string = location.href): string {
    const u = new URL(base);
    u.search = stateToSearch(s);
    u.hash = '';
    return u.toString();
  }

  /** Writes the URL now (the state read from it at start-up may have been adjusted). */
  writeNow(): void {
    window.clearTimeout(this.timer);
    this.timer = 0;
    this.write(this.store.get(), false);
  }

  private changed(s: Readonly<AppState>): void {
    if (this.pushNext) {
      this.pushNext = false;
      window.clearTimeout(this.timer);
      this.timer = 0;
      this.write(s, true);
      return;
    }
    if (this.timer) return;
    const wait = Math.max(0, this.lastWrite + WRITE_INTERVAL_MS - performance.now());
    this.timer = window.setTimeout(() => {
      this.timer = 0;
      this.write(this.store.get(), false);
    }, wait);
  }

  private write(s: Readonly<AppState>, push: boolean): void {
    this.lastWrite = performance.now();
    const search = stateToSearch(s, location.search);
    if (search === location.search) return;
    const url = `${location.pathname}${search}${location.hash}`;
    if (push) history.pushState(null, '', url);
    else history.replaceState(null, '', url);
  }
}
