/**
 * The "?" overlay: every key the page answers to, where it works, in one dialog (a native <dialog>: focus moves
 * into it, Escape closes it and focus returns to where it was). Opened by "?" anywhere outside a text field, and by
 * the "Keys" button in the view's corner.
 */
import { el } from './dom';

/** [keys, what they do] by where the focus is. The list the dialog shows; the page's handlers are the truth. */
export const KEY_GROUPS: readonly { where: string; keys: readonly [string, string][] }[] = [
  {
    where: 'Anywhere (outside text fields, menus, check boxes and radio buttons, which keep their usual keys)',
    keys: [
      ['Space', 'play or pause the steps (also on a focused button: Enter presses buttons)'],
      ['← / →', 'step back / forward (Shift: 10 steps)'],
      ['Home / End', 'first / last step'],
      ['D', 'describe the view in words (read out by a screen reader)'],
      ['?', 'this list of keys'],
    ],
  },
  {
    where: 'In the 3D view (Tab to it: it shows a blue ring)',
    keys: [
      ['← → ↑ ↓', 'turn the camera around the scene'],
      ['+ / −', 'zoom in / out'],
      ['Space, D, ?', 'as anywhere'],
      [
        'Pointer or touch',
        'tap or click to aim the ray, drag to turn, pinch to zoom, drag the white dot to move the origin',
      ],
    ],
  },
  {
    where: 'In the tree view',
    keys: [
      ['↑ / ↓', 'parent / left child'],
      ['← / →', 'neighbour on the same level'],
      ['Home', 'the root'],
      ['Enter', 'select the node (its box is outlined in white)'],
      ['Escape', 'clear the selection'],
    ],
  },
  {
    where: 'In the scene picker',
    keys: [
      ['↑ / ↓', 'move through the scenes (nothing loads yet)'],
      ['Enter', 'load the scene shown'],
      ['Escape or Tab away', 'keep the scene on screen'],
    ],
  },
  {
    where: 'In the mode switch (radio buttons) and on sliders',
    keys: [['← → ↑ ↓', 'change the mode, or move the slider (their usual keys)']],
  },
];

export class KeysDialog {
  readonly root: HTMLDialogElement;

  constructor() {
    this.root = el('dialog', { class: 'keys-dialog', 'aria-labelledby': 'keys-title', 'data-testid': 'keys-dialog' });
    const head = el('div', { class: 'keys-head' });
    const close = el('button', { type: 'button', 'data-testid': 'keys-close' }, 'Close');
    close.addEventListener('click', () => this.root.close());
    head.append(el('h2', { id: 'keys-title' }, 'Keys'), close);
    this.root.append(head);
    for (const g of KEY_GROUPS) {
      this.root.append(el('h3', {}, g.where));
      const dl = el('dl', { class: 'keys-list' });
      for (const [k, what] of g.keys) dl.append(el('dt', {}, k), el('dd', {}, what));
      this.root.append(dl);
    }
    // A click on the backdrop (outside the dialog's box) closes it.
    this.root.addEventListener('click', (e) => {
      if (e.target === this.root) this.root.close();
    });
  }

  get open(): boolean {
    return this.root.open;
  }

  show(): void {
    if (this.root.open) return;
    // Focus goes back where it was when the dialog closes (Escape, Close, the backdrop).
    const back = document.activeElement as HTMLElement | null;
    this.root.addEventListener('close', () => back?.focus(), { once: true });
    this.root.showModal();
  }
}
