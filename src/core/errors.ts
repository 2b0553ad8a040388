/** Errors the BVH core throws for bad input meshes (never from deep inside a builder). */

export type MeshErrorKind =
  | 'nan-vertex'
  | 'infinite-vertex'
  | 'position-count'
  | 'vertex-count'
  | 'index-count'
  | 'index-out-of-range'
  | 'non-integer-index';

/** A mesh is unusable: `kind` says why, `index` is the first bad vertex (for vertex kinds) or index position. */
export class MeshError extends Error {
  readonly kind: string;
  readonly index: number;
  constructor(kind: MeshErrorKind | string, index: number, message: string) {
    super(message);
    this.name = 'MeshError';
    this.kind = kind;
    this.index = index;
  }
}
