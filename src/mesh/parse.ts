/**
 * The mesh file entry point shared by the CLI (Node) and the browser worker: bytes in, core Mesh out.
 * Handles gzip (by magic bytes, not extension), size limits, format detection by extension and
 * content, and guarantees that every failure is a MeshFileError.
 */
import type { Mesh } from '../core/types';
import { MeshFileError, describeThrown } from './errors';
import { type Gunzip, GunzipLimitError, streamGunzip } from './gzip';
import { FORMAT_NAMES, type MeshFormat, formatFromExtension, isGzip, sniffFormat } from './sniff';

export const DEFAULT_MAX_BYTES = 512 * 1024 * 1024;

export interface ParseMeshOptions {
  /** Largest accepted (decompressed) size in bytes; default 512 MiB. */
  maxBytes?: number;
  /** Coarse progress, 0..1. */
  onProgress?(fraction: number): void;
  /** gzip implementation; defaults to DecompressionStream (Node callers may pass zlib's, see ./node.ts). */
  gunzip?: Gunzip;
  /** When given, the milliseconds spent decompressing and parsing are added to it (the page's load stages). */
  timings?: StageTimings;
}

/** Milliseconds per stage of reading a mesh, accumulated by whoever does the stage. */
export interface StageTimings {
  fetch: number;
  decompress: number;
  parse: number;
}

export function emptyStageTimings(): StageTimings {
  return { fetch: 0, decompress: 0, parse: 0 };
}

function mib(n: number): string {
  return `${(n / (1024 * 1024)).toFixed(n < 1024 * 1024 ? 3 : 0)} MiB`;
}

/** Decides which parser to use; a known extension contradicted by clear content is an error. */
function chooseFormat(fileName: string, bytes: Uint8Array): MeshFormat {
  const claimed = formatFromExtension(fileName); // ignores a trailing .gz
  const seen = sniffFormat(bytes);
  // Content is sniffed only by signs no other format shows (magic bytes, "solid", glTF JSON, "v x y z"
  // lines, an exact binary STL size), so a disagreement is a misnamed file, not a guess gone wrong.
  if (
    claimed &&
    seen &&
    claimed !== seen &&
    !(claimed === 'glb' && seen === 'gltf') &&
    !(claimed === 'gltf' && seen === 'glb')
  ) {
    throw new MeshFileError(
      fileName,
      'wrong-extension',
      `the extension says ${FORMAT_NAMES[claimed]}, but the content is ${FORMAT_NAMES[seen]}; rename the file`,
    );
  }
  const format = claimed ?? seen;
  if (!format) {
    throw new MeshFileError(
      fileName,
      'unknown-format',
      'unknown mesh format: expected .ply, .obj, .stl, .glb or .gltf (optionally .gz), and the content is none of these',
    );
  }
  return format;
}

async function parseByFormat(fileName: string, format: MeshFormat, bytes: Uint8Array): Promise<Mesh> {
  switch (format) {
    case 'ply':
      return (await import('./ply')).parsePly(fileName, bytes);
    case 'obj':
      return (await import('./obj')).parseObj(fileName, bytes);
    case 'stl':
      return (await import('./stl')).parseStl(fileName, bytes);
    case 'glb':
    case 'gltf':
      // The container decides, whatever the extension said (.gltf and .glb are often mixed up).
      return (await import('./gltf')).parseGltf(fileName, bytes, sniffFormat(bytes) === 'glb');
  }
}

/**
 * Parses a mesh file (.ply ASCII/binary, .obj, .stl ASCII/binary, .glb/.gltf, any of them gzipped).
 * Triangles keep file order (quads and polygons become consecutive triangles). Rejects with
 * MeshFileError, never anything else.
 */
export async function parseMeshFile(
  fileName: string,
  input: Uint8Array,
  options: ParseMeshOptions = {},
): Promise<Mesh> {
  const maxBytes = options.maxBytes ?? DEFAULT_MAX_BYTES;
  const progress = options.onProgress ?? (() => undefined);
  let bytes = input;
  progress(0);
  if (bytes.length === 0) throw new MeshFileError(fileName, 'empty', 'the file is empty (0 bytes)');
  const timings = options.timings;
  if (isGzip(bytes)) {
    const t0 = performance.now();
    try {
      bytes = await (options.gunzip ?? streamGunzip)(bytes, maxBytes);
      if (timings) timings.decompress += performance.now() - t0;
    } catch (e) {
      if (e instanceof GunzipLimitError) {
        throw new MeshFileError(fileName, 'too-large', `decompressed size exceeds the limit of ${mib(maxBytes)}`);
      }
      throw new MeshFileError(fileName, 'bad-gzip', `corrupt or truncated gzip data (${describeThrown(e)})`, {
        cause: e,
      });
    }
    if (bytes.length === 0) throw new MeshFileError(fileName, 'empty', 'the gzip stream decompresses to 0 bytes');
    if (isGzip(bytes)) throw new MeshFileError(fileName, 'unsupported', 'gzip inside gzip is not supported');
  } else if (/\.gz$/i.test(fileName)) {
    throw new MeshFileError(
      fileName,
      'bad-gzip',
      'the name ends in .gz but the content is not gzip (no 1f 8b magic bytes)',
    );
  }
  if (bytes.length > maxBytes) {
    throw new MeshFileError(
      fileName,
      'too-large',
      `the file is ${mib(bytes.length)}, over the limit of ${mib(maxBytes)}`,
    );
  }
  progress(0.2);
  const format = chooseFormat(fileName, bytes);
  let mesh: Mesh;
  const t1 = performance.now();
  try {
    mesh = await parseByFormat(fileName, format, bytes);
    if (timings) timings.parse += performance.now() - t1;
  } catch (e) {
    if (e instanceof MeshFileError) throw e;
    // Anything else (a loader bug, an out-of-memory RangeError) still surfaces as a MeshFileError.
    throw new MeshFileError(
      fileName,
      'loader-error',
      `could not parse the ${FORMAT_NAMES[format]} file: ${describeThrown(e)}`,
      {
        cause: e,
      },
    );
  }
  progress(1);
  return mesh;
}
