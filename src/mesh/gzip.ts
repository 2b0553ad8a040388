/**
 * gzip decompression for mesh files, with a size cap so a small "zip bomb" cannot exhaust memory.
 * The default uses the web-standard DecompressionStream (browsers, workers, and Node >= 18);
 * Node callers can pass the zlib-based gunzip from ./node.ts instead.
 */

/** Decompresses `bytes`; must reject with GunzipLimitError when the output exceeds `maxBytes`. */
export type Gunzip = (bytes: Uint8Array, maxBytes: number) => Promise<Uint8Array>;

/** Thrown by a Gunzip when the decompressed size would exceed its limit. */
export class GunzipLimitError extends Error {
  constructor(readonly maxBytes: number) {
    super(`decompressed data exceeds ${maxBytes} bytes`);
    this.name = 'GunzipLimitError';
  }
}

export const streamGunzip: Gunzip = async (bytes, maxBytes) => {
  const stream = new Blob([bytes as Uint8Array<ArrayBuffer>]).stream().pipeThrough(new DecompressionStream('gzip'));
  const reader = stream.getReader();
  const chunks: Uint8Array[] = [];
  let total = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    total += value.byteLength;
    if (total > maxBytes) {
      await reader.cancel().catch(() => undefined);
      throw new GunzipLimitError(maxBytes);
    }
    chunks.push(value);
  }
  return concatChunks(chunks, total);
};

export function concatChunks(chunks: Uint8Array[], total: number): Uint8Array {
  if (chunks.length === 1) return chunks[0];
  const out = new Uint8Array(total);
  let at = 0;
  for (const c of chunks) {
    out.set(c, at);
    at += c.byteLength;
  }
  return out;
}
