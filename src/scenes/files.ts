/**
 * What the page promises about the user's own files: which formats it opens, how big they may be, and the
 * plain-language checks made before any byte is read (so an empty or oversized file is refused at once).
 * Shared by the page (src/ui/file-drop.ts) and the worker (./load.ts); no heavy imports.
 */

/** Largest file accepted, and the largest size after gzip decompression: 256 MiB. */
export const MAX_FILE_BYTES = 256 * 1024 * 1024;

/** The extensions the picker offers (any of them may also be gzipped: name.ext.gz). */
export const MESH_EXTENSIONS: readonly string[] = ['.obj', '.stl', '.ply', '.glb', '.gltf', '.gz'];

/** "3.4 MB", "812 KB", "17 bytes" (binary units, as the limit is stated). */
export function formatBytes(n: number): string {
  if (n < 1024) return `${n} byte${n === 1 ? '' : 's'}`;
  if (n < 1024 * 1024) return `${(n / 1024).toFixed(n < 10 * 1024 ? 1 : 0)} KB`;
  return `${(n / (1024 * 1024)).toFixed(n < 10 * 1024 * 1024 ? 1 : 0)} MB`;
}

/** A message naming the file when it cannot be opened at all (empty or too large), else null. */
export function checkFileBeforeReading(fileName: string, size: number, maxBytes = MAX_FILE_BYTES): string | null {
  if (size === 0) return `${fileName}: the file is empty (0 bytes).`;
  if (size > maxBytes) {
    return `${fileName}: the file is ${formatBytes(size)}, over the ${formatBytes(maxBytes)} limit for files opened in the page.`;
  }
  return null;
}
