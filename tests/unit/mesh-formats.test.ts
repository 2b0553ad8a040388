/** src/mesh: every supported format parses generated fixtures to the right triangles, in file order. */
import { gzipSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';
import type { Mesh } from '../../src/core/types';
import { MeshFileError, parseMeshFile, sniffFormat, streamGunzip } from '../../src/mesh/index';
import { loadBuiltinMesh, zlibGunzip } from '../../src/mesh/node';
import {
  type Vec3,
  boundsOf,
  boxQuads,
  gltfTwoInstances,
  objText,
  plyAscii,
  plyBinary,
  stlAscii,
  stlBinary,
  triangulate,
} from './mesh-fixtures';

const { vertices, quads } = boxQuads([-1, -2, -3], [4, 5, 6]);
const triangles = triangulate(quads);
const BOX_BOUNDS = [-1, -2, -3, 4, 5, 6];

/** The three corners of triangle t of a parsed mesh. */
function corners(mesh: Mesh, t: number): Vec3[] {
  const out: Vec3[] = [];
  for (let k = 0; k < 3; k++) {
    const v = mesh.indices ? mesh.indices[3 * t + k] : 3 * t + k;
    out.push([mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2]]);
  }
  return out;
}

function triangleCount(mesh: Mesh): number {
  return mesh.indices ? mesh.indices.length / 3 : mesh.positions.length / 9;
}

/** Asserts the mesh holds exactly `expected` triangles (as vertex triples), in this order. */
function expectTriangles(mesh: Mesh, expected: number[][], verts: Vec3[] = vertices, offset: Vec3 = [0, 0, 0]): void {
  expect(triangleCount(mesh)).toBe(expected.length);
  expected.forEach((tri, t) => {
    expect(corners(mesh, t)).toEqual(tri.map((i) => verts[i].map((c, a) => c + offset[a])));
  });
}

const FIXTURES: [string, () => Uint8Array][] = [
  ['box.ply (ascii)', () => plyAscii(vertices, quads)],
  ['box.ply (binary little-endian)', () => plyBinary(vertices, quads, true)],
  ['box.ply (binary big-endian, double)', () => plyBinary(vertices, quads, false, 'double')],
  ['box.obj', () => objText(vertices, quads)],
  ['box.stl (ascii)', () => stlAscii(vertices, triangles)],
  ['box.stl (binary)', () => stlBinary(vertices, triangles)],
];

describe('parseMeshFile formats', () => {
  for (const [label, make] of FIXTURES) {
    const fileName = label.split(' ')[0];
    it(`${label}: 12 triangles in file order, exact bounds`, async () => {
      const mesh = await parseMeshFile(fileName, make());
      expectTriangles(mesh, triangles);
      expect(boundsOf(mesh.positions)).toEqual(BOX_BOUNDS);
    });
    it(`${label}.gz: same result through DecompressionStream and zlib`, async () => {
      const gz = gzipSync(make());
      for (const gunzip of [streamGunzip, zlibGunzip]) {
        const mesh = await parseMeshFile(fileName + '.gz', gz, { gunzip });
        expectTriangles(mesh, triangles);
      }
    });
  }

  it('PLY keeps the index buffer (8 shared vertices), STL and OBJ are non-indexed', async () => {
    const ply = await parseMeshFile('a.ply', plyAscii(vertices, quads));
    expect(ply.positions.length).toBe(8 * 3);
    expect(ply.indices).not.toBeNull();
    expect((await parseMeshFile('a.stl', stlBinary(vertices, triangles))).indices).toBeNull();
    expect((await parseMeshFile('a.obj', objText(vertices, quads))).indices).toBeNull();
  });

  it('OBJ: several objects merge in file order; pentagons fan-triangulate; negative indices resolve', async () => {
    expectTriangles(await parseMeshFile('g.obj', objText(vertices, quads, { objects: [1, 3, 2] })), triangles);
    expectTriangles(await parseMeshFile('n.obj', objText(vertices, quads, { negative: true })), triangles);
    const pentagon: Vec3[] = [
      [0, 0, 0],
      [2, 0, 0],
      [3, 1, 0],
      [1, 3, 0],
      [-1, 1, 0],
    ];
    const mesh = await parseMeshFile('p.obj', objText(pentagon, [[0, 1, 2, 3, 4]]));
    expectTriangles(mesh, triangulate([[0, 1, 2, 3, 4]]), pentagon);
  });

  it('PLY: mixed triangles and quads keep their order (a quad becomes two consecutive triangles)', async () => {
    const faces = [quads[0], [0, 1, 5], quads[1], [2, 3, 7]];
    for (const bytes of [plyAscii(vertices, faces), plyBinary(vertices, faces)]) {
      expectTriangles(await parseMeshFile('m.ply', bytes), triangulate(faces));
    }
  });

  it('PLY: extra vertex properties and extra elements are skipped correctly', async () => {
    const text = [
      'ply',
      'format ascii 1.0',
      'element vertex 3',
      'property float x',
      'property float nx',
      'property float y',
      'property float z',
      'property list uchar float weights',
      'element face 1',
      'property uchar flags',
      'property list uchar int vertex_indices',
      'element edge 1',
      'property int vertex1',
      'property int vertex2',
      'end_header',
      '0 9 0 0 2 0.5 0.5',
      '1 9 0 0 0',
      '0 9 1 0 1 7',
      '5 3 0 1 2',
      '0 1',
      '',
    ].join('\n');
    const mesh = await parseMeshFile('extra.ply', new TextEncoder().encode(text));
    expect(Array.from(mesh.positions)).toEqual([0, 0, 0, 1, 0, 0, 0, 1, 0]);
    expect(Array.from(mesh.indices!)).toEqual([0, 1, 2]);
  });

  it('CRLF line endings work for ASCII PLY, OBJ and STL', async () => {
    const crlf = (b: Uint8Array) => new TextEncoder().encode(new TextDecoder().decode(b).replace(/\n/g, '\r\n'));
    expectTriangles(await parseMeshFile('a.ply', crlf(plyAscii(vertices, quads))), triangles);
    expectTriangles(await parseMeshFile('a.obj', crlf(objText(vertices, quads))), triangles);
    expectTriangles(await parseMeshFile('a.stl', crlf(stlAscii(vertices, triangles))), triangles);
  });

  it('binary STL whose 80-byte header starts with "solid" is still read as binary', async () => {
    const mesh = await parseMeshFile('s.stl', stlBinary(vertices, triangles, 'solid but actually binary'));
    expectTriangles(mesh, triangles);
  });

  it('glTF (GLB and JSON with a data: buffer): node transforms applied, instances merged, textures ignored', async () => {
    for (const binary of [true, false]) {
      const mesh = await parseMeshFile(
        binary ? 'two.glb' : 'two.gltf',
        gltfTwoInstances(vertices, triangles, [10, 0, 0], binary),
      );
      expect(triangleCount(mesh)).toBe(24);
      expect(boundsOf(mesh.positions)).toEqual([-1, -2, -3, 14, 5, 6]);
      const first = { positions: mesh.positions, indices: mesh.indices!.subarray(0, 36) };
      const second = { positions: mesh.positions, indices: mesh.indices!.subarray(36) };
      expectTriangles(first, triangles);
      expectTriangles(second, triangles, vertices, [10, 0, 0]);
    }
  });

  it('content decides when the extension is unknown or missing', async () => {
    expect(sniffFormat(plyAscii(vertices, quads))).toBe('ply');
    expect(sniffFormat(stlAscii(vertices, triangles))).toBe('stl');
    expect(sniffFormat(stlBinary(vertices, triangles))).toBe('stl');
    expect(sniffFormat(objText(vertices, quads))).toBe('obj');
    expect(sniffFormat(gltfTwoInstances(vertices, triangles, [1, 0, 0], true))).toBe('glb');
    expect(sniffFormat(gltfTwoInstances(vertices, triangles, [1, 0, 0], false))).toBe('gltf');
    expectTriangles(await parseMeshFile('mesh.txt', plyBinary(vertices, quads)), triangles);
    expectTriangles(await parseMeshFile('upload', objText(vertices, quads)), triangles);
    // gzip is recognised by its magic bytes, whatever the name says.
    expectTriangles(await parseMeshFile('box.ply', gzipSync(plyAscii(vertices, quads))), triangles);
  });

  it('reports progress from 0 to 1', async () => {
    const seen: number[] = [];
    await parseMeshFile('a.ply', plyAscii(vertices, quads), { onProgress: (f) => seen.push(f) });
    expect(seen[0]).toBe(0);
    expect(seen[seen.length - 1]).toBe(1);
    expect([...seen].sort((a, b) => a - b)).toEqual(seen);
  });

  it('builtin meshes load with their published triangle counts', async () => {
    const bunny = await loadBuiltinMesh('bunny');
    expect(triangleCount(bunny)).toBe(3674);
    const dragon = await loadBuiltinMesh('dragon-11k');
    expect(triangleCount(dragon)).toBe(11102);
    await expect(loadBuiltinMesh('teapot')).rejects.toBeInstanceOf(MeshFileError);
  });
});
