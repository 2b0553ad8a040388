/**
 * The scene gallery control: a grouped scene picker (real meshes, teaching scenes, scale scenes), the one-line
 * purpose of the highlighted scene, and a triangle-count field for the scale scenes. It renders what the app
 * says is current and reports choices through callbacks; it owns no state and loads nothing itself.
 */
import './gallery.css';
import {
  CATEGORY_TITLES,
  compactCount,
  findScene,
  parseTessellatedId,
  type SceneCategory,
  type SceneDescription,
} from '../scenes/registry';
import { MAX_TESSELLATED_TRIANGLES, MIN_TESSELLATED_TRIANGLES } from '../scenes/tessellated';
import { clampTriangles } from '../scenes/url';

export interface GalleryCallbacks {
  /** The user picked a scene (a canonical id findScene knows). */
  onSelect(sceneId: string): void;
  /** Something the user asked for was adjusted (a clamped triangle count). */
  onNotice(message: string): void;
}

const FILE_OPTION = '__file__';
/** Keys that move a closed picker's choice without opening it (and letters, which jump to a scene). */
const MOVE_KEYS = new Set(['ArrowUp', 'ArrowDown', 'ArrowLeft', 'ArrowRight', 'Home', 'End', 'PageUp', 'PageDown']);
const fmt = new Intl.NumberFormat('en-US');

export class Gallery {
  readonly root: HTMLElement;
  private readonly select: HTMLSelectElement;
  private readonly extraGroup: HTMLOptGroupElement;
  private readonly trianglesRow: HTMLElement;
  private readonly triangles: HTMLInputElement;
  private currentShape: string | null = null;
  /** The picker's value for the scene on screen (what Escape or leaving the picker goes back to). */
  private shownValue = '';
  /** Set while a key that moves the choice is being handled: the change it makes only previews. */
  private moving = false;
  private readonly pendingHint: HTMLElement;

  constructor(scenes: readonly SceneDescription[], callbacks: GalleryCallbacks) {
    this.root = document.createElement('section');
    this.root.className = 'gallery';
    this.root.setAttribute('aria-label', 'Scene gallery');
    this.root.setAttribute('data-testid', 'gallery');

    const label = document.createElement('label');
    label.className = 'gallery-pick';
    const caption = document.createElement('span');
    caption.textContent = 'Scene';
    this.select = document.createElement('select');
    this.select.setAttribute('data-testid', 'scene-select');
    const groups = new Map<SceneCategory, HTMLOptGroupElement>();
    for (const s of scenes) {
      let group = groups.get(s.category);
      if (!group) {
        group = document.createElement('optgroup');
        group.label = CATEGORY_TITLES[s.category];
        groups.set(s.category, group);
        this.select.append(group);
      }
      group.append(this.option(s));
    }
    // Holds the entries that are not in the list: a scale scene at a custom count, the user's file.
    this.extraGroup = document.createElement('optgroup');
    this.extraGroup.label = 'Other';
    this.extraGroup.hidden = true;
    this.select.append(this.extraGroup);
    // A scene changes only on an explicit choice: a click in the list, or Enter. Arrow keys (and letters) on the
    // closed picker only move the choice, so arrowing past the 871k dragon does not load it.
    this.pendingHint = document.createElement('p');
    this.pendingHint.className = 'hint';
    this.pendingHint.setAttribute('role', 'status');
    this.pendingHint.setAttribute('data-testid', 'scene-pending');
    const commit = () => {
      this.pendingHint.textContent = '';
      if (this.select.value !== FILE_OPTION && this.select.value !== this.shownValue) {
        callbacks.onSelect(this.select.value);
      }
    };
    const revert = () => {
      this.select.value = this.shownValue;
      this.pendingHint.textContent = '';
    };
    this.select.addEventListener('keydown', (e) => {
      if (e.key === 'Enter') {
        if (this.select.value !== this.shownValue) {
          e.preventDefault();
          commit();
        }
      } else if (e.key === 'Escape') {
        if (this.select.value !== this.shownValue) e.preventDefault();
        revert();
      } else if (MOVE_KEYS.has(e.key) || (e.key.length === 1 && !e.ctrlKey && !e.metaKey && !e.altKey)) {
        this.moving = true;
        setTimeout(() => (this.moving = false), 0);
      }
    });
    this.select.addEventListener('change', () => {
      if (!this.moving) {
        commit();
        return;
      }
      const title = this.select.selectedOptions[0]?.textContent ?? '';
      this.pendingHint.textContent =
        this.select.value === this.shownValue ? '' : `Press Enter to load “${title}” (Escape keeps this scene).`;
    });
    this.select.addEventListener('blur', revert);
    label.append(caption, this.select);

    this.trianglesRow = document.createElement('label');
    this.trianglesRow.className = 'gallery-triangles';
    const tCaption = document.createElement('span');
    tCaption.textContent = 'Triangles';
    this.triangles = document.createElement('input');
    this.triangles.type = 'number';
    this.triangles.min = String(MIN_TESSELLATED_TRIANGLES);
    this.triangles.max = String(MAX_TESSELLATED_TRIANGLES);
    this.triangles.step = '1000';
    this.triangles.setAttribute('data-testid', 'scene-triangles');
    this.triangles.title = `From ${fmt.format(MIN_TESSELLATED_TRIANGLES)} to ${fmt.format(MAX_TESSELLATED_TRIANGLES)}`;
    this.triangles.addEventListener('change', () => {
      const requested = Number(this.triangles.value);
      if (!this.currentShape || !Number.isFinite(requested) || this.triangles.value === '') return;
      const { triangles, notice } = clampTriangles(this.currentShape, requested);
      if (notice) callbacks.onNotice(notice);
      callbacks.onSelect(`${this.currentShape}-${compactCount(triangles)}`);
    });
    this.trianglesRow.append(tCaption, this.triangles);
    this.trianglesRow.hidden = true;

    this.root.append(label, this.pendingHint, this.trianglesRow);
  }

  private option(s: SceneDescription): HTMLOptionElement {
    const o = document.createElement('option');
    o.value = s.id;
    o.textContent = s.title;
    o.title = s.purpose;
    return o;
  }

  /** Shows `sceneId` as the current scene. */
  setScene(sceneId: string): void {
    this.clearExtra();
    const scene = findScene(sceneId);
    if (scene && !Array.from(this.select.options).some((o) => o.value === scene.id)) {
      this.extraGroup.append(this.option(scene));
      this.extraGroup.hidden = false;
    }
    this.select.value = scene ? scene.id : '';
    this.shownValue = this.select.value;
    this.pendingHint.textContent = '';
    const t = scene ? parseTessellatedId(scene.id) : null;
    this.currentShape = t ? t.shape : null;
    this.trianglesRow.hidden = !t;
    if (t) this.triangles.value = String(t.triangles);
  }

  /** Shows the user's file as the current scene (it has no id and no URL). */
  setFile(fileName: string): void {
    this.clearExtra();
    const o = document.createElement('option');
    o.value = FILE_OPTION;
    o.textContent = `Your file: ${fileName}`;
    this.extraGroup.append(o);
    this.extraGroup.hidden = false;
    this.select.value = FILE_OPTION;
    this.shownValue = FILE_OPTION;
    this.currentShape = null;
    this.trianglesRow.hidden = true;
  }

  private clearExtra(): void {
    this.extraGroup.replaceChildren();
    this.extraGroup.hidden = true;
  }
}
