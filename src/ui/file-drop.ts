/**
 * Opening the user's own mesh: a drop zone and a file picker. Checks the size before reading (empty or over
 * the limit is refused at once, by name), reads the file in chunks with progress so the page stays
 * responsive, and hands the bytes to the app, which parses them in the worker. The file never leaves the
 * browser, and the zone says so.
 */
import './gallery.css';
import { checkFileBeforeReading, formatBytes, MAX_FILE_BYTES, MESH_EXTENSIONS } from '../scenes/files';

export interface FileDropCallbacks {
  /** The whole file has been read; `bytes` may be transferred to the worker. */
  onFile(fileName: string, bytes: ArrayBuffer): void;
  /** Reading progress, 0..1. */
  onReadProgress(fileName: string, fraction: number): void;
  /** The file was refused or could not be read; the message names it. */
  onError(message: string): void;
  /** A file is being dragged over the page, or one was chosen and is about to be read: the worker can get ready. */
  onFileComing?(): void;
}

/** Reads a File into one ArrayBuffer in chunks, reporting progress (falls back to arrayBuffer()). */
export async function readFileWithProgress(file: File, onProgress: (fraction: number) => void): Promise<ArrayBuffer> {
  if (typeof file.stream !== 'function') return file.arrayBuffer();
  const out = new Uint8Array(file.size);
  const reader = file.stream().getReader();
  let at = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    if (at + value.byteLength > out.length) throw new Error('the file grew while it was being read');
    out.set(value, at);
    at += value.byteLength;
    onProgress(out.length ? at / out.length : 1);
  }
  if (at !== out.length) throw new Error(`only ${at} of ${out.length} bytes could be read`);
  return out.buffer;
}

export class FileDrop {
  readonly root: HTMLElement;
  private readonly input: HTMLInputElement;

  constructor(private readonly callbacks: FileDropCallbacks) {
    this.root = document.createElement('section');
    this.root.className = 'drop-zone';
    this.root.setAttribute('data-testid', 'drop-zone');
    this.root.setAttribute('aria-label', 'Open your own mesh file');

    const heading = document.createElement('h2');
    heading.textContent = 'Your own mesh';
    const hint = document.createElement('p');
    hint.textContent = `Drop a file here, or choose one: ${MESH_EXTENSIONS.filter((e) => e !== '.gz').join(' ')} (ASCII or binary), or any of them gzipped (.gz). Up to ${formatBytes(MAX_FILE_BYTES)}.`;
    this.input = document.createElement('input');
    this.input.type = 'file';
    this.input.accept = MESH_EXTENSIONS.join(',');
    this.input.setAttribute('data-testid', 'file-input');
    this.input.setAttribute('aria-label', 'Choose a mesh file');
    this.input.addEventListener('change', () => {
      const file = this.input.files?.[0];
      // Clear the value so choosing the same file again still fires 'change'.
      if (file) void this.open(file).finally(() => (this.input.value = ''));
    });
    const privacy = document.createElement('p');
    privacy.className = 'privacy';
    privacy.setAttribute('data-testid', 'file-privacy');
    privacy.textContent =
      'Files never leave your browser: they are read and parsed on this computer, and nothing is uploaded.';
    this.root.append(heading, hint, this.input, privacy);

    this.root.addEventListener('dragenter', (e) => this.dragOver(e));
    this.root.addEventListener('dragover', (e) => this.dragOver(e));
    this.root.addEventListener('dragleave', () => this.root.classList.remove('dragging'));
    this.root.addEventListener('drop', (e) => {
      e.preventDefault();
      e.stopPropagation();
      this.root.classList.remove('dragging');
      this.dropped(e.dataTransfer);
    });
  }

  /** Also accept files dropped anywhere on `target` (e.g. the 3D view), instead of the browser opening them. */
  acceptDropsOn(target: HTMLElement | Document): void {
    target.addEventListener('dragover', (e) => {
      if ((e as DragEvent).dataTransfer?.types.includes('Files')) e.preventDefault();
    });
    target.addEventListener('drop', (e) => {
      const dt = (e as DragEvent).dataTransfer;
      if (!dt?.types.includes('Files')) return;
      e.preventDefault();
      this.dropped(dt);
    });
  }

  private dragOver(e: DragEvent): void {
    e.preventDefault();
    if (e.type === 'dragenter') this.callbacks.onFileComing?.();
    if (e.dataTransfer) e.dataTransfer.dropEffect = 'copy';
    this.root.classList.add('dragging');
  }

  private dropped(dt: DataTransfer | null): void {
    const files = dt ? Array.from(dt.files) : [];
    if (files.length === 0) {
      this.callbacks.onError('Nothing to open: drop a mesh file (not text or a link) on the drop zone.');
      return;
    }
    void this.open(files[0]);
  }

  /** Checks, reads and hands over one file. Exposed for the app (and keyboard users of other controls). */
  async open(file: File): Promise<void> {
    const refused = checkFileBeforeReading(file.name, file.size);
    if (refused) {
      this.callbacks.onError(refused);
      return;
    }
    this.callbacks.onFileComing?.();
    let bytes: ArrayBuffer;
    try {
      bytes = await readFileWithProgress(file, (f) => this.callbacks.onReadProgress(file.name, f));
    } catch (e) {
      this.callbacks.onError(
        `${file.name}: the file could not be read (${e instanceof Error ? e.message : String(e)}).`,
      );
      return;
    }
    this.callbacks.onFile(file.name, bytes);
  }
}
