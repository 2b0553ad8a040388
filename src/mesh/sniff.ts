/**
 * Format detection for mesh files: by extension and by content (magic bytes and text patterns),
 * so a wrongly named file gets a clear "this is really a PLY file" error instead of garbage.
 */

export type MeshFormat = 'ply' | 'obj' | 'stl' | 'glb' | 'gltf';

export const FORMAT_NAMES: Record<MeshFormat, string> = {
  ply: 'PLY',
  obj: 'OBJ',
  stl: 'STL',
  glb: 'glTF binary (GLB)',
  gltf: 'glTF JSON',
};

/** gzip streams start with the bytes 1f 8b (RFC 1952). */
export function isGzip(bytes: Uint8Array): boolean {
  return bytes.length >= 2 && bytes[0] === 0x1f && bytes[1] === 0x8b;
}

/** The file name without a trailing .gz (case-insensitive). */
export function stripGzExtension(fileName: string): string {
  return fileName.replace(/\.gz$/i, '');
}

/** The format a file name claims by its extension (after stripping .gz), or null. */
export function formatFromExtension(fileName: string): MeshFormat | null {
  const m = /\.([a-z0-9]+)$/i.exec(stripGzExtension(fileName));
  if (!m) return null;
  const ext = m[1].toLowerCase();
  return ext === 'ply' || ext === 'obj' || ext === 'stl' || ext === 'glb' || ext === 'gltf' ? ext : null;
}

/**
 * Offset of the first byte in [start, end) that cannot occur in a text file (NUL and C0 control
 * characters other than tab, LF, VT, FF, CR), or -1. Bytes >= 0x80 are allowed (UTF-8 comments).
 */
export function firstNonTextByte(bytes: Uint8Array, start = 0, end = bytes.length): number {
  for (let i = start; i < end; i++) {
    const b = bytes[i];
    if (b < 0x20 && b !== 0x09 && b !== 0x0a && b !== 0x0b && b !== 0x0c && b !== 0x0d) return i;
    if (b === 0x7f) return i;
  }
  return -1;
}

function startsWithAscii(bytes: Uint8Array, text: string, at = 0): boolean {
  if (bytes.length < at + text.length) return false;
  for (let i = 0; i < text.length; i++) if (bytes[at + i] !== text.charCodeAt(i)) return false;
  return true;
}

function firstNonSpace(bytes: Uint8Array): number {
  let i = 0;
  while (i < bytes.length && (bytes[i] === 0x20 || bytes[i] === 0x09 || bytes[i] === 0x0a || bytes[i] === 0x0d)) i++;
  // A UTF-8 byte order mark is not content either.
  if (i === 0 && bytes.length >= 3 && bytes[0] === 0xef && bytes[1] === 0xbb && bytes[2] === 0xbf)
    return firstNonSpace(bytes.subarray(3)) + 3;
  return i;
}

/** True when a binary STL's 84-byte header and triangle count match the file length exactly. */
export function isExactBinaryStl(bytes: Uint8Array): boolean {
  if (bytes.length < 84) return false;
  const n = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength).getUint32(80, true);
  return 84 + 50 * n === bytes.length;
}

/**
 * The format the content shows, or null when it shows none. Binary STL has no magic number, so it is
 * only recognised by its exact length (84 + 50 n bytes).
 */
export function sniffFormat(bytes: Uint8Array): MeshFormat | null {
  if (startsWithAscii(bytes, 'glTF')) return 'glb';
  if (startsWithAscii(bytes, 'ply') && (bytes[3] === 0x0a || bytes[3] === 0x0d)) return 'ply';
  if (isExactBinaryStl(bytes)) return 'stl';
  const s = firstNonSpace(bytes);
  const headEnd = Math.min(bytes.length, s + 65536);
  const textual = firstNonTextByte(bytes, s, headEnd) < 0;
  if (!textual) return null;
  if (startsWithAscii(bytes, 'solid', s)) return 'stl';
  const head = new TextDecoder().decode(bytes.subarray(s, headEnd));
  if (head.startsWith('{') && /"asset"\s*:/.test(head)) return 'gltf';
  if (/^[ \t]*v[ \t]+[-+.\d]/m.test(head) && !head.startsWith('{')) return 'obj';
  return null;
}
