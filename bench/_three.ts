import { loadAsciiPly } from './ply-ascii';
import * as THREE from 'three';
import { MeshBVH, SAH, CENTER } from 'three-mesh-bvh';
import { buildBVH } from '../src/core/index';
const m = loadAsciiPly(process.argv[2]);
const out: Record<string, number[]> = {};
for (let r = 0; r < 4; r++) {
  for (const [name, strat] of [['three SAH', SAH], ['three CENTER', CENTER], ['binned', -1], ['median', -2]] as const) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(m.positions, 3));
    g.setIndex(new THREE.BufferAttribute(m.indices.slice(), 1));
    const c0 = process.cpuUsage();
    if (strat === -1) buildBVH(m, { strategy: 'sah-binned' });
    else if (strat === -2) buildBVH(m, { strategy: 'median' });
    else new MeshBVH(g, { strategy: strat });
    const cu = process.cpuUsage(c0);
    (out[name] ??= []).push((cu.user + cu.system) / 1000);
  }
}
for (const [k, v] of Object.entries(out)) console.log(k, v.map((x) => x.toFixed(0)).join(' '));
