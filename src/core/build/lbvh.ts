/**
 * LBVH builder (Lauterbach et al. 2009; Karras 2012, "Maximizing parallelism in the construction of BVHs, octrees,
 * and k-d trees"): 30-bit Morton codes of the centroids (10 bits per axis, quantized in the root centroid bounds),
 * a stable LSD radix sort, then each node splits its code range at the highest bit where its first and last codes
 * differ (the first code with that bit set starts the right child, found by binary search).
 * Equal codes (coincident or very close centroids) are split at the middle of the range: index order, as the sort
 * is stable. Depth is bounded by 30 + log2(n / maxLeafSize). Sequential here; Karras' formulation builds every
 * inner node independently, which is what makes it the GPU builder of choice.
 *
 * The WASM core mirrors every step (src/wasm/assembly/build-lbvh.ts: same f64 quantization, same stable sort, same
 * splits), so both cores build the same tree word for word (tests/unit/wasm-parity.test.ts).
 */
import type { BVH, Mesh } from '../types';
import { BuildState, computePrimData, emptyBVH, type PrimData, type ResolvedOptions } from './common';
import { boundsBottomUp, boundsOfList } from './presort';

const nodeBox = new Float64Array(6);
const hist = new Uint32Array(3 * 1024);

/** Spreads the low 10 bits of v so bit k lands at bit 3k. */
function expandBits(v: number): number {
  v = (v * 0x00010001) & 0xff0000ff;
  v = (v * 0x00000101) & 0x0f00f00f;
  v = (v * 0x00000011) & 0xc30c30c3;
  v = (v * 0x00000005) & 0x49249249;
  return v >>> 0;
}

export function buildLbvh(mesh: Mesh, opts: ResolvedOptions, primData?: PrimData): BVH {
  const pd = primData ?? computePrimData(mesh);
  const n = pd.n;
  if (n === 0) return emptyBVH(opts);
  const b = pd.bounds;
  let c0x = Infinity,
    c0y = Infinity,
    c0z = Infinity,
    c1x = -Infinity,
    c1y = -Infinity,
    c1z = -Infinity;
  for (let t = 0; t < n; t++) {
    const o = 6 * t;
    const cx = 0.5 * (b[o] + b[o + 3]);
    const cy = 0.5 * (b[o + 1] + b[o + 4]);
    const cz = 0.5 * (b[o + 2] + b[o + 5]);
    c0x = Math.min(c0x, cx);
    c1x = Math.max(c1x, cx);
    c0y = Math.min(c0y, cy);
    c1y = Math.max(c1y, cy);
    c0z = Math.min(c0z, cz);
    c1z = Math.max(c1z, cz);
  }
  const sx = c1x > c0x ? 1024 / (c1x - c0x) : 0;
  const sy = c1y > c0y ? 1024 / (c1y - c0y) : 0;
  const sz = c1z > c0z ? 1024 / (c1z - c0z) : 0;
  let kIn = new Uint32Array(n);
  let iIn = new Uint32Array(n);
  let kOut = new Uint32Array(n);
  let iOut = new Uint32Array(n);
  hist.fill(0);
  for (let t = 0; t < n; t++) {
    const o = 6 * t;
    let qx = ((0.5 * (b[o] + b[o + 3]) - c0x) * sx) | 0;
    let qy = ((0.5 * (b[o + 1] + b[o + 4]) - c0y) * sy) | 0;
    let qz = ((0.5 * (b[o + 2] + b[o + 5]) - c0z) * sz) | 0;
    if (qx > 1023) qx = 1023;
    if (qy > 1023) qy = 1023;
    if (qz > 1023) qz = 1023;
    // x in the highest bit of each triple: bit b of the code belongs to axis 2 - (b % 3).
    const code = ((expandBits(qx) << 2) | (expandBits(qy) << 1) | expandBits(qz)) >>> 0;
    kIn[t] = code;
    iIn[t] = t;
    hist[code & 0x3ff]++;
    hist[1024 + ((code >>> 10) & 0x3ff)]++;
    hist[2048 + (code >>> 20)]++;
  }
  for (let pass = 0; pass < 3; pass++) {
    const h = pass * 1024;
    let sum = 0;
    for (let i = 0; i < 1024; i++) {
      const c = hist[h + i];
      hist[h + i] = sum;
      sum += c;
    }
    const shift = pass * 10;
    for (let i = 0; i < n; i++) {
      const k = kIn[i];
      const pos = hist[h + ((k >>> shift) & 0x3ff)]++;
      kOut[pos] = k;
      iOut[pos] = iIn[i];
    }
    [kIn, kOut] = [kOut, kIn];
    [iIn, iOut] = [iOut, iIn];
  }
  const codes = kIn;
  const st = new BuildState(n, opts, pd, iIn);
  const rec = opts.recorder;
  const maxLeaf = opts.maxLeafSize;
  st.push(0, n, -1, 0);
  while (st.sp > 0) {
    const s = --st.sp;
    const first = st.stFirst[s];
    const count = st.stCount[s];
    const parent = st.stParent[s];
    const depth = st.stDepth[s];
    const node = st.allocNode(parent, depth);
    if (rec !== null) {
      boundsOfList(pd, st.idx, first, count, nodeBox);
      rec.nodeCreated(node, parent, depth, nodeBox, first, count);
    }
    if (count <= maxLeaf) {
      st.makeLeaf(node, first, count);
      if (rec !== null) rec.leafMade(node, first, count, depth);
      continue;
    }
    const last = first + count - 1;
    const cf = codes[first];
    const diff = (cf ^ codes[last]) >>> 0;
    let nLeft: number;
    let axis: number;
    if (diff === 0) {
      nLeft = count >> 1;
      axis = 0;
    } else {
      const bit = 31 - Math.clz32(diff);
      // Codes share all bits above `bit` and are sorted: the ones with `bit` clear come first.
      let lo = first + 1;
      let hi = last;
      while (lo < hi) {
        const mid = (lo + hi) >>> 1;
        if ((codes[mid] >>> bit) & 1) hi = mid;
        else lo = mid + 1;
      }
      nLeft = lo - first;
      axis = 2 - (bit % 3);
    }
    st.makeInner(node, axis);
    if (rec !== null) rec.splitChosen(node, axis, NaN, NaN, NaN, diff === 0 ? 'fallback-median' : 'morton');
    st.push(first + nLeft, count - nLeft, node, depth + 1);
    st.push(first, nLeft, node, depth + 1);
  }
  const bvh = st.finish(opts);
  boundsBottomUp(bvh, pd);
  return bvh;
}
