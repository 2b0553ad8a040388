import { gzipSync } from 'node:zlib';
import { parseMeshFile } from '../../src/mesh/index';
import { loadBuiltinMesh } from '../../src/mesh/node';
import * as F from './mesh-fixtures';
const { vertices, quads } = F.boxQuads([-1, -2, -3], [4, 5, 6]);
const tris = F.triangulate(quads);
const cases: [string, Uint8Array][] = [
  ['a.ply', F.plyAscii(vertices, quads)],
  ['b.ply', F.plyBinary(vertices, quads)],
  ['bb.ply', F.plyBinary(vertices, quads, false, 'double')],
  ['c.obj', F.objText(vertices, quads, { objects: [2, 4] })],
  ['cn.obj', F.objText(vertices, quads, { negative: true })],
  ['d.stl', F.stlAscii(vertices, tris)],
  ['e.stl', F.stlBinary(vertices, tris)],
  ['f.glb', F.gltfTwoInstances(vertices, tris, [10, 0, 0], true)],
  ['g.gltf', F.gltfTwoInstances(vertices, tris, [10, 0, 0], false)],
  ['h.ply.gz', gzipSync(F.plyAscii(vertices, quads))],
];
for (const [name, bytes] of cases) {
  try {
    const m = await parseMeshFile(name, bytes);
    const n = m.indices ? m.indices.length / 3 : m.positions.length / 9;
    console.log(name, n, F.boundsOf(m.positions).join(','));
  } catch (e) { console.log(name, 'ERR', (e as Error).message, (e as Error).stack); }
}
for (const id of ['bunny', 'dragon-11k']) {
  const t0 = performance.now();
  const m = await loadBuiltinMesh(id);
  console.log(id, m.indices!.length / 3, (performance.now() - t0).toFixed(0), 'ms');
}
