/** Reading the user's file on the page: chunked, with progress that ends at 1, and the bytes intact. */
import { describe, expect, it } from 'vitest';
import { readFileWithProgress } from '../../src/ui/file-drop';

describe('readFileWithProgress', () => {
  it('returns every byte and reports rising progress ending at 1', async () => {
    const data = new Uint8Array(1_000_000);
    for (let i = 0; i < data.length; i++) data[i] = (i * 31 + 7) & 255;
    // Several parts, so the stream delivers several chunks whatever the runtime's chunk size.
    const parts = [0, 1, 2, 3].map((k) => data.subarray(k * 250_000, (k + 1) * 250_000));
    const file = new File(parts, 'big.bin');
    const seen: number[] = [];
    const out = new Uint8Array(await readFileWithProgress(file, (f) => seen.push(f)));
    expect(out.length).toBe(data.length);
    expect(Buffer.compare(out, data)).toBe(0);
    expect(seen.length).toBeGreaterThan(1);
    expect(seen.at(-1)).toBe(1);
    for (let i = 1; i < seen.length; i++) expect(seen[i]).toBeGreaterThan(seen[i - 1]);
  });

  it('reads an empty file as zero bytes', async () => {
    const out = await readFileWithProgress(new File([], 'empty.obj'), () => undefined);
    expect(out.byteLength).toBe(0);
  });
});
