// Refit: recompute every node box bottom-up after the vertices moved, keeping the topology.
// Children always sit after their parent (depth-first layout), so one reverse sweep over the nodes
// sees both children of a node before the node itself. Leaves read the gathered leaf-order triangle
// vertices (trace.ts gatherTriangles), which the glue refreshes from the new positions first.
// Min/max of f32 values are exact, so no outward rounding is needed here. Leaves compare with < and >,
// inner nodes use f32.min/f32.max (same -0/NaN behaviour as Math.min/max), exactly like src/core/refit.ts.

import { NODE_BYTES, W_LINK_OFF, W_META_OFF } from './layout';

export function refitNodes(nodes: usize, nodeCount: u32, tri: usize): void {
  for (let i: i32 = <i32>nodeCount - 1; i >= 0; i--) {
    const base = nodes + <usize>i * NODE_BYTES;
    const meta = load<u32>(base, W_META_OFF);
    const link = load<u32>(base, W_LINK_OFF);
    const count = meta >>> 2;
    let mnx: f32 = Infinity, mny: f32 = Infinity, mnz: f32 = Infinity;
    let mxx: f32 = -Infinity, mxy: f32 = -Infinity, mxz: f32 = -Infinity;
    if (count != 0) {
      const end = tri + <usize>(link + count) * 36;
      for (let p = tri + <usize>link * 36; p < end; p += 12) {
        const x = load<f32>(p), y = load<f32>(p, 4), z = load<f32>(p, 8);
        if (x < mnx) mnx = x;
        if (x > mxx) mxx = x;
        if (y < mny) mny = y;
        if (y > mxy) mxy = y;
        if (z < mnz) mnz = z;
        if (z > mxz) mxz = z;
      }
    } else {
      const a = base + NODE_BYTES;
      const b = nodes + <usize>link * NODE_BYTES;
      const amnx = load<f32>(a), bmnx = load<f32>(b);
      const amny = load<f32>(a, 4), bmny = load<f32>(b, 4);
      const amnz = load<f32>(a, 8), bmnz = load<f32>(b, 8);
      const amxx = load<f32>(a, 12), bmxx = load<f32>(b, 12);
      const amxy = load<f32>(a, 16), bmxy = load<f32>(b, 16);
      const amxz = load<f32>(a, 20), bmxz = load<f32>(b, 20);
      mnx = min<f32>(amnx, bmnx);
      mny = min<f32>(amny, bmny);
      mnz = min<f32>(amnz, bmnz);
      mxx = max<f32>(amxx, bmxx);
      mxy = max<f32>(amxy, bmxy);
      mxz = max<f32>(amxz, bmxz);
    }
    store<f32>(base, mnx);
    store<f32>(base, mny, 4);
    store<f32>(base, mnz, 8);
    store<f32>(base, mxx, 12);
    store<f32>(base, mxy, 16);
    store<f32>(base, mxz, 20);
  }
}
