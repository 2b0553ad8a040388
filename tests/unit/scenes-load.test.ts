/**
 * loadMeshFromFile and loadSceneMesh, the worker's entry points for geometry: good input gives the mesh,
 * bad input rejects with an error whose message starts with the file name and says what is wrong.
 * (The parsers themselves are tested in the src/mesh tests; this checks the scene layer's error path.)
 */
import { describe, expect, it } from 'vitest';
import { MeshFileError } from '../../src/mesh/index';
import { checkFileBeforeReading, MAX_FILE_BYTES } from '../../src/scenes/files';
import { loadMeshFromFile, loadSceneMesh } from '../../src/scenes/load';

const text = (s: string) => new TextEncoder().encode(s).buffer as ArrayBuffer;
const OBJ = 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\n';

async function rejection(p: Promise<unknown>): Promise<Error> {
  try {
    await p;
  } catch (e) {
    return e as Error;
  }
  throw new Error('expected a rejection');
}

describe('loadMeshFromFile', () => {
  it('parses a small OBJ and reports progress up to 1', async () => {
    const seen: number[] = [];
    const mesh = await loadMeshFromFile('tri.obj', text(OBJ), (f) => seen.push(f));
    expect(mesh.indices ? mesh.indices.length / 3 : mesh.positions.length / 9).toBe(2);
    expect(seen.at(-1)).toBe(1);
  });

  it.each([
    ['empty.obj', '', /^empty\.obj: .*empty/],
    ['bad.obj', 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n', /^bad\.obj\b.*(vertex|index|range)/i],
    ['nan.obj', 'v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n', /^nan\.obj\b/],
    ['notes.txt', 'hello, this is not a mesh\n', /^notes\.txt\b/],
    ['fake.ply.gz', 'ply\nformat ascii 1.0\n', /^fake\.ply\.gz\b.*gzip/],
  ])('rejects %s with a MeshFileError naming the file', async (name, body, pattern) => {
    const err = await rejection(loadMeshFromFile(name, text(body)));
    expect(err).toBeInstanceOf(MeshFileError);
    expect((err as MeshFileError).fileName).toBe(name);
    expect(err.message).toMatch(pattern);
  });

  it('rejects binary garbage with the file name', async () => {
    const bytes = new Uint8Array(4096);
    for (let i = 0; i < bytes.length; i++) bytes[i] = (i * 2654435761) >>> 24;
    const err = await rejection(loadMeshFromFile('noise.stl', bytes.buffer));
    expect(err.message.startsWith('noise.stl')).toBe(true);
  });

  it('names a nameless file', async () => {
    const err = await rejection(loadMeshFromFile('  ', text('')));
    expect(err.message.startsWith('unnamed file')).toBe(true);
  });
});

describe('checks made on the page before reading', () => {
  it('refuses empty and oversized files by name, and lets others through', () => {
    expect(checkFileBeforeReading('a.ply', 0)).toBe('a.ply: the file is empty (0 bytes).');
    expect(checkFileBeforeReading('big.ply', MAX_FILE_BYTES + 1)).toMatch(
      /^big\.ply: the file is 256 MB, over the 256 MB limit/,
    );
    expect(checkFileBeforeReading('ok.ply', 1234)).toBeNull();
  });
});

describe('loadSceneMesh', () => {
  it('loads a gallery scene by id, and rejects an unknown id by name', async () => {
    const mesh = await loadSceneMesh('flat-2d');
    expect(mesh.positions.length).toBeGreaterThan(0);
    const err = await rejection(loadSceneMesh('no-such-scene'));
    expect(err.message).toContain('"no-such-scene"');
  });
});
