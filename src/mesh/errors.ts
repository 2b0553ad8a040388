/**
 * The one error type of mesh file parsing. Every failure while reading a mesh file (bad bytes, bad
 * structure, bad numbers, loader exceptions, core validation) surfaces as a MeshFileError whose
 * message names the file and the problem, plus the line or byte offset when it is known.
 */

export type MeshFileErrorKind =
  | 'empty'
  | 'too-large'
  | 'bad-gzip'
  | 'unknown-format'
  | 'wrong-extension'
  | 'binary-garbage'
  | 'bad-header'
  | 'syntax'
  | 'truncated'
  | 'non-finite'
  | 'index-out-of-range'
  | 'unsupported-polygon'
  | 'unsupported'
  | 'no-triangles'
  | 'invalid-mesh'
  | 'loader-error'
  | 'io';

export interface MeshFileErrorDetails {
  /** 1-based line number in the (decompressed) text, when known. */
  line?: number;
  /** Byte offset in the (decompressed) data, when known. */
  byteOffset?: number;
  cause?: unknown;
}

export class MeshFileError extends Error {
  readonly fileName: string;
  readonly kind: MeshFileErrorKind;
  readonly line: number | undefined;
  readonly byteOffset: number | undefined;

  constructor(fileName: string, kind: MeshFileErrorKind, problem: string, details: MeshFileErrorDetails = {}) {
    const where =
      details.line !== undefined
        ? ` line ${details.line}`
        : details.byteOffset !== undefined
          ? ` byte ${details.byteOffset}`
          : '';
    super(`${fileName}${where}: ${problem}`, details.cause !== undefined ? { cause: details.cause } : undefined);
    this.name = 'MeshFileError';
    this.fileName = fileName;
    this.kind = kind;
    this.line = details.line;
    this.byteOffset = details.byteOffset;
  }
}

/** A short, single-line description of an unknown thrown value (for wrapping loader exceptions). */
export function describeThrown(e: unknown): string {
  const text = e instanceof Error ? e.message : String(e);
  const oneLine = text.replace(/\s+/g, ' ').trim();
  return oneLine.length > 200 ? oneLine.slice(0, 200) + '…' : oneLine || 'unknown error';
}
