import { buildBVH, closestHit, bruteForceClosestHit, anyHit, computeMetrics } from '../src/core/index';
import type { Strategy } from '../src/core/index';
import bunny from 'bunny';
const pos = new Float32Array((bunny.positions as number[][]).flat());
const ind = new Uint32Array((bunny.cells as number[][]).flat());
const mesh = { positions: pos, indices: ind };
for (const s of ['median', 'sah-binned', 'sah-sweep', 'lbvh'] as Strategy[]) {
  const bvh = buildBVH(mesh, { strategy: s });
  const m = computeMetrics(bvh);
  let bad = 0;
  const h = { t: 0, prim: 0, u: 0, v: 0 }, g = { t: 0, prim: 0, u: 0, v: 0 };
  for (let i = 0; i < 3000; i++) {
    const r = { ox: Math.random() * 20 - 10, oy: Math.random() * 20 - 5, oz: 10, dx: Math.random() - 0.5, dy: Math.random() - 0.5, dz: -1, tMin: 0, tMax: Infinity };
    closestHit(bvh, mesh, r, h); bruteForceClosestHit(mesh, r, g);
    if (h.prim !== g.prim || h.t !== g.t || anyHit(bvh, mesh, r) !== (g.prim >= 0)) bad++;
  }
  console.log(s, bvh.strategy, 'bad', bad, m.nodes, m.maxDepth, m.sahCost.toFixed(3));
}
