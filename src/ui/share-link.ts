/**
 * "Copy link to this view": the address of the current app state (src/app/state.ts), without the page's embed
 * options, copied to the clipboard and shown in a field (selectable where the clipboard is not available).
 */
import type { StateStore } from '../app/state';
import { UrlSync } from '../app/url-sync';
import { el } from './dom';

export class ShareLink {
  readonly root: HTMLElement;
  readonly button: HTMLButtonElement;
  private readonly field: HTMLInputElement;
  private readonly status: HTMLElement;

  constructor(private readonly store: StateStore) {
    this.root = el('div', { class: 'share-link' });
    this.button = el('button', { type: 'button', 'data-testid': 'copy-link' }, 'Copy link to this view');
    this.field = el('input', {
      type: 'text',
      readonly: '',
      'aria-label': 'Link to this view',
      'data-testid': 'share-url',
    });
    this.field.hidden = true;
    this.status = el('span', { class: 'hint', role: 'status', 'data-testid': 'copy-status' });
    this.button.addEventListener('click', () => void this.copy());
    this.root.append(this.button, this.status, this.field);
    store.subscribe(() => {
      if (!this.field.hidden) this.field.value = this.link();
    });
  }

  /** The full address of this view (the app's own page, whatever page embeds it). */
  link(): string {
    return UrlSync.linkOf(this.store.get());
  }

  async copy(): Promise<void> {
    const url = this.link();
    this.field.value = url;
    this.field.hidden = false;
    try {
      await navigator.clipboard.writeText(url);
      this.status.textContent = 'Link copied.';
    } catch {
      this.field.select();
      this.status.textContent = 'Copy the selected link (the clipboard is not available here).';
    }
  }
}
