/** src/mesh: every class of bad file gets a MeshFileError naming the file, the problem and where. */
import { gzipSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';
import { MeshFileError, type MeshFileErrorKind, parseMeshFile, streamGunzip } from '../../src/mesh/index';
import { loadMeshFile, zlibGunzip } from '../../src/mesh/node';
import {
  boxQuads,
  gltfTwoInstances,
  objText,
  plyAscii,
  plyBinary,
  stlAscii,
  stlBinary,
  triangulate,
} from './mesh-fixtures';

const { vertices, quads } = boxQuads([0, 0, 0], [1, 1, 1]);
const triangles = triangulate(quads);
const enc = new TextEncoder();
const text = (s: string) => enc.encode(s);
/** Header lines of plyAscii's output: the first vertex is on line 11. */
const PLY_FIRST_VERTEX_LINE = 11;

interface Expected {
  kind: MeshFileErrorKind;
  message: RegExp;
  line?: number;
  byteOffset?: number;
}

async function expectError(fileName: string, bytes: Uint8Array, want: Expected, options = {}): Promise<MeshFileError> {
  let caught: unknown;
  try {
    await parseMeshFile(fileName, bytes, options);
  } catch (e) {
    caught = e;
  }
  expect(caught).toBeInstanceOf(MeshFileError);
  const err = caught as MeshFileError;
  expect(err.fileName).toBe(fileName);
  expect(err.message.startsWith(fileName)).toBe(true);
  expect(err.message).not.toMatch(/\n/);
  expect({ kind: err.kind, message: err.message }).toEqual({
    kind: want.kind,
    message: expect.stringMatching(want.message),
  });
  if (want.line !== undefined) expect(err.line).toBe(want.line);
  if (want.byteOffset !== undefined) expect(err.byteOffset).toBe(want.byteOffset);
  return err;
}

describe('mesh file errors', () => {
  it('empty file', async () => {
    await expectError('empty.ply', new Uint8Array(0), { kind: 'empty', message: /empty \(0 bytes\)/ });
    await expectError('empty.obj.gz', gzipSync(new Uint8Array(0)), {
      kind: 'empty',
      message: /decompresses to 0 bytes/,
    });
  });

  it('truncated binary STL: expected 84 + 50*n bytes', async () => {
    const full = stlBinary(vertices, triangles);
    await expectError('cut.stl', full.subarray(0, full.length - 7), {
      kind: 'truncated',
      message: /header says 12 triangles, so expected 84 \+ 50\*12 = 684 bytes, but the file has 677/,
      byteOffset: 677,
    });
    await expectError('tiny.stl', full.subarray(0, 50), { kind: 'truncated', message: /at least 84 bytes.*has 50/ });
  });

  it('truncated binary PLY: header counts vs the byte where the data ends', async () => {
    const full = plyBinary(vertices, quads);
    const cut = full.subarray(0, full.length - 10);
    await expectError('cut.ply', cut, {
      kind: 'truncated',
      message: new RegExp(
        `header says 8 vertices and 6 faces, but the data ends at byte ${cut.length} \\(in face 5\\)`,
      ),
      byteOffset: cut.length,
    });
    // Cut inside the vertex block.
    const header = new TextDecoder().decode(full).indexOf('end_header') + 11;
    await expectError('cutv.ply', full.subarray(0, header + 30), {
      kind: 'truncated',
      message: /ends at byte \d+ \(in vertex 2\)/,
    });
  });

  it('truncated ASCII PLY names the element and line', async () => {
    const lines = new TextDecoder().decode(plyAscii(vertices, quads)).split('\n');
    await expectError('cut.ply', text(lines.slice(0, 16).join('\n')), {
      kind: 'truncated',
      message: /header says 8 vertices and 6 faces, but the data ends in vertex 6/,
      line: 16,
    });
  });

  it('truncated ASCII STL (no endsolid)', async () => {
    const full = new TextDecoder().decode(stlAscii(vertices, triangles));
    await expectError('cut.stl', text(full.slice(0, full.lastIndexOf('endsolid'))), {
      kind: 'truncated',
      message: /ends inside the solid started on line 1/,
    });
  });

  it('wrong extension: content of another format', async () => {
    await expectError('really-ply.stl', plyAscii(vertices, quads), {
      kind: 'wrong-extension',
      message: /extension says STL, but the content is PLY/,
    });
    await expectError('really-obj.ply.gz', gzipSync(objText(vertices, quads)), {
      kind: 'wrong-extension',
      message: /extension says PLY, but the content is OBJ/,
    });
  });

  it('unknown format', async () => {
    await expectError('notes.txt', text('hello, this is not a mesh\n'), {
      kind: 'unknown-format',
      message: /unknown mesh format/,
    });
    await expectError('noise.bin', new Uint8Array([7, 1, 200, 3, 0, 9]), {
      kind: 'unknown-format',
      message: /unknown mesh format/,
    });
  });

  it('binary garbage in text formats names the byte offset', async () => {
    const obj = objText(vertices, quads).slice();
    obj[40] = 0;
    await expectError('bin.obj', obj, {
      kind: 'binary-garbage',
      message: /binary byte 0x0 in an OBJ text file/,
      byteOffset: 40,
    });
    const ply = plyAscii(vertices, quads).slice();
    ply[ply.length - 5] = 3;
    await expectError('bin.ply', ply, {
      kind: 'binary-garbage',
      message: /ASCII PLY body/,
      byteOffset: ply.length - 5,
    });
    const header = plyAscii(vertices, quads).slice();
    header[20] = 1;
    await expectError('hdr.ply', header, { kind: 'binary-garbage', message: /inside the PLY header/, byteOffset: 20 });
  });

  it('NaN and infinite coordinates name the vertex (and line / byte)', async () => {
    const bad = vertices.map((v) => [...v]) as typeof vertices;
    bad[3] = [0, NaN, 1];
    await expectError('nan.ply', plyAscii(bad, quads), {
      kind: 'non-finite',
      message: /vertex 3 has a non-finite coordinate \(y = NaN/,
      line: PLY_FIRST_VERTEX_LINE + 3,
    });
    const binary = plyBinary(bad, quads);
    const err = await expectError('nan-bin.ply', binary, {
      kind: 'non-finite',
      message: /vertex 3 has a non-finite coordinate/,
    });
    const bodyStart = new TextDecoder().decode(binary).indexOf('end_header') + 11;
    expect(err.byteOffset).toBe(bodyStart + 3 * 12);
    await expectError('nan.stl', stlBinary(bad, triangles), {
      kind: 'non-finite',
      message: /vertex \d+ has a non-finite coordinate/,
    });
    const huge = vertices.map((v) => [...v]) as typeof vertices;
    huge[5] = [1e300, 0, 0];
    await expectError('huge.ply', plyBinary(huge, quads, true, 'double'), {
      kind: 'non-finite',
      message: /vertex 5 .*beyond float32 range/,
    });
    const objLines = new TextDecoder().decode(objText(vertices, quads)).split('\n');
    objLines[3] = 'v 1 inf 0';
    await expectError('inf.obj', text(objLines.join('\n')), {
      kind: 'non-finite',
      message: /vertex 2 has a non-finite coordinate "inf"/,
      line: 4,
    });
    const stlLines = new TextDecoder().decode(stlAscii(vertices, triangles)).split('\n');
    stlLines[4] = '      vertex 0 1e39 0';
    await expectError('inf.stl', text(stlLines.join('\n')), {
      kind: 'non-finite',
      message: /facet 0 vertex 1 has a bad coordinate "1e39"/,
      line: 5,
    });
  });

  it('indices out of range name the face and line (or byte)', async () => {
    const faces = quads.map((q) => [...q]);
    faces[4] = [0, 1, 99];
    await expectError('range.ply', plyAscii(vertices, faces), {
      kind: 'index-out-of-range',
      message: /face 4 references vertex 99, but there are only 8 vertices \(0\.\.7\)/,
      line: PLY_FIRST_VERTEX_LINE + 8 + 4,
    });
    await expectError('range-bin.ply', plyBinary(vertices, faces), {
      kind: 'index-out-of-range',
      message: /face 4 references vertex 99/,
    });
    const objLines = new TextDecoder().decode(objText(vertices, quads)).split('\n');
    const firstFace = objLines.findIndex((l) => l.startsWith('f '));
    objLines[firstFace + 2] = 'f 1 2 9';
    await expectError('range.obj', text(objLines.join('\n')), {
      kind: 'index-out-of-range',
      message: /face 2 references vertex 9, but only 8 vertices are defined/,
      line: firstFace + 3,
    });
    objLines[firstFace + 2] = 'f 1 2 -9';
    await expectError('neg.obj', text(objLines.join('\n')), {
      kind: 'index-out-of-range',
      message: /references vertex -9/,
    });
    objLines[firstFace + 2] = 'f 1 2 x';
    await expectError('word.obj', text(objLines.join('\n')), {
      kind: 'syntax',
      message: /face 2: "x" is not a vertex index/,
    });
  });

  it('faces that cannot be triangulated', async () => {
    await expectError('penta.ply', plyAscii(vertices, [[0, 1, 2, 3, 4]]), {
      kind: 'unsupported-polygon',
      message: /face 0 has 5 vertices; only triangles and quads/,
    });
    await expectError(
      'line.ply',
      plyBinary(vertices, [
        [0, 1, 2],
        [0, 1],
      ]),
      { kind: 'unsupported-polygon', message: /face 1 has 2 vertices/ },
    );
    await expectError('line.obj', text('v 0 0 0\nv 1 0 0\nf 1 2\n'), {
      kind: 'unsupported-polygon',
      message: /face 0 has 2 vertices/,
      line: 3,
    });
  });

  it('files without triangles', async () => {
    await expectError(
      'points.ply',
      text(
        'ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n',
      ),
      {
        kind: 'no-triangles',
        message: /no faces/,
      },
    );
    await expectError('verts.obj', text('v 0 0 0\nv 1 0 0\nv 0 1 0\n'), { kind: 'no-triangles', message: /no faces/ });
    await expectError('zero.stl', stlBinary(vertices, []), { kind: 'no-triangles', message: /0 triangles/ });
    await expectError('nofacet.stl', text('solid empty\nendsolid empty\n'), {
      kind: 'no-triangles',
      message: /no facets/,
    });
  });

  it('size limits: plain and decompressed (zip bombs stop early)', async () => {
    await expectError(
      'big.ply',
      plyAscii(vertices, quads),
      { kind: 'too-large', message: /over the limit of 0\.000 MiB/ },
      { maxBytes: 100 },
    );
    const bomb = gzipSync(new Uint8Array(4 << 20));
    for (const gunzip of [streamGunzip, zlibGunzip]) {
      await expectError(
        'bomb.ply.gz',
        bomb,
        { kind: 'too-large', message: /decompressed size exceeds the limit of 1 MiB/ },
        { maxBytes: 1 << 20, gunzip },
      );
    }
  });

  it('corrupt gzip and .gz names without gzip content', async () => {
    const gz = gzipSync(plyAscii(vertices, quads));
    for (const gunzip of [streamGunzip, zlibGunzip]) {
      await expectError(
        'cut.ply.gz',
        gz.subarray(0, gz.length - 12),
        { kind: 'bad-gzip', message: /corrupt or truncated gzip/ },
        { gunzip },
      );
    }
    await expectError('plain.ply.gz', plyAscii(vertices, quads), { kind: 'bad-gzip', message: /not gzip/ });
  });

  it('bad PLY headers name the line', async () => {
    const lines = new TextDecoder().decode(plyAscii(vertices, quads)).split('\n');
    const withLine = (i: number, s: string) => text([...lines.slice(0, i), s, ...lines.slice(i + 1)].join('\n'));
    await expectError('fmt.ply', withLine(1, 'format binary_middle_endian 1.0'), {
      kind: 'bad-header',
      message: /unknown PLY format/,
      line: 2,
    });
    await expectError('prop.ply', withLine(4, 'property quaternion x'), {
      kind: 'bad-header',
      message: /malformed property/,
      line: 5,
    });
    await expectError('word.ply', withLine(2, 'colour red'), {
      kind: 'bad-header',
      message: /unknown PLY header line/,
      line: 3,
    });
    await expectError('count.ply', withLine(3, 'element vertex many'), {
      kind: 'bad-header',
      message: /malformed element line/,
      line: 4,
    });
    await expectError('garbage.ply', new Uint8Array([9, 200, 13, 0, 1]), {
      kind: 'bad-header',
      message: /not a PLY file/,
      line: 1,
    });
    await expectError('noend.ply', text('ply\nformat ascii 1.0\nelement vertex 0\n'), {
      kind: 'truncated',
      message: /no end_header/,
    });
    await expectError('huge-count.ply', withLine(3, 'element vertex 4000000000'), {
      kind: 'truncated',
      message: /header says 4000000000 vertices and 6 faces, but the data ends in vertex 18/,
    });
  });

  it('glTF problems: external buffers, bad JSON, compressed meshes', async () => {
    const doc = JSON.parse(new TextDecoder().decode(gltfTwoInstances(vertices, triangles, [1, 0, 0], false)));
    doc.buffers[0].uri = 'https://example.com/mesh.bin';
    await expectError('ext.gltf', text(JSON.stringify(doc)), { kind: 'unsupported', message: /external file/ });
    await expectError('bad.gltf', text('{"asset": {"version": "2.0"}, "meshes": ['), {
      kind: 'syntax',
      message: /invalid glTF JSON/,
    });
    const glb = gltfTwoInstances(vertices, triangles, [1, 0, 0], true);
    await expectError('cut.glb', glb.subarray(0, glb.length - 20), { kind: 'truncated', message: /truncated GLB/ });
    doc.buffers[0].uri = JSON.parse(
      new TextDecoder().decode(gltfTwoInstances(vertices, triangles, [1, 0, 0], false)),
    ).buffers[0].uri;
    doc.extensionsRequired = ['KHR_draco_mesh_compression'];
    doc.extensionsUsed = ['KHR_draco_mesh_compression'];
    await expectError('draco.gltf', text(JSON.stringify(doc)), { kind: 'loader-error', message: /GLTFLoader failed/ });
  });

  it('missing files (Node)', async () => {
    await expect(loadMeshFile('/nonexistent/dir/mesh.ply')).rejects.toThrow(/mesh\.ply: no such file/);
  });
});
