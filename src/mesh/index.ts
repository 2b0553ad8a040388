/**
 * Mesh file parsing (browser-safe: no Node modules). Node-only helpers (builtin meshes, zlib,
 * reading files) are in ./node.ts.
 */
export { MeshFileError, type MeshFileErrorKind } from './errors';
export { DEFAULT_MAX_BYTES, parseMeshFile, type ParseMeshOptions } from './parse';
export { type Gunzip, GunzipLimitError, streamGunzip } from './gzip';
export { FORMAT_NAMES, type MeshFormat, formatFromExtension, isGzip, sniffFormat } from './sniff';
