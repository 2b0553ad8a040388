// Two-level BVH kernels (mirroring src/core/instances.ts and src/core/query/instances.ts exactly):
// - instanceRecords: each instance's world box (its BLAS root box carried through its 3x4 transform, Arvo's
//   per-axis min/max sums in the TS order, rounded outward to f32) written as a build record, so the TLAS is built by
//   the ordinary builders (build-binned.ts, build-median.ts, build-lbvh.ts) over instances instead of triangles.
// - traceInstances: per ray, the TLAS walk of the TS core (nearer child first, pops skip entries beyond the closest
//   hit so far) and, at a TLAS leaf, each instance's BLAS traversed by trace.ts's counted traversal with the ray moved
//   into object space by the inverse transform (same f64 expressions as objectSpaceRay), so answers AND counters equal
//   the TS core's closestHitInstances / anyHitInstances.
//
// Memory (laid out by the glue, src/wasm/instances.ts):
//   xf        12 f64 per instance (object -> world; instanceRecords) or the inverses (traceInstances)
//   blasOf    u32 per instance
//   blasTable 32 B per BLAS: nodes u32 | nodeCount u32 | prims u32 | tri u32 | sceneScale f64 | unused
//   rays      8 f64 per ray (origin, direction, tMin, tMax)
//   out       48 B per ray: t f64 | u f64 | v f64 | prim i32 | instance i32 | box u32 | tri u32 | nodes u32 | inst u32
//   stack     16 B per TLAS entry (node u32, entry t f64); blasStack: the BLAS traversal's stack (trace.ts)

import { REC_BYTES, REC_ID } from './build-common';
import { NODE_BYTES, W_LINK_OFF, W_META_OFF } from './layout';
import {
  boxEntry,
  counter,
  hitBarycentrics,
  lastHitSlot,
  lastHitT,
  lastHitU,
  lastHitV,
  setSceneScale,
  setupRay64,
  traverseOneCounted,
} from './trace';

const XF_BYTES: usize = 96;
const BLAS_BYTES: usize = 32;
const OUT_BYTES: usize = 48;
const U32: f64 = 5.960464477539063e-8;
const TWO_GAMMA3: f64 = 2.0 * ((3.0 * U32) / (1.0 - 3.0 * U32));
const MAX_F64: f64 = 1.7976931348623157e308;

function farLimit(best: f64): f64 {
  const lim = best + Math.abs(best) * TWO_GAMMA3;
  return lim < MAX_F64 ? lim : MAX_F64;
}

/** The f32 next to f, away from zero when f > 0 === up (mirrors nextF32Toward of src/core/build/common.ts). */
function nextF32Toward(f: f32, up: bool): f32 {
  if (f == 0) return up ? <f32>1.401298464324817e-45 : <f32>-1.401298464324817e-45;
  let bits = reinterpret<i32>(f);
  if (f > 0 == up) bits++;
  else bits--;
  return reinterpret<f32>(bits);
}
/** Largest f32 <= x. */
function f32Down(x: f64): f32 {
  const f = <f32>x;
  return <f64>f <= x ? f : nextF32Toward(f, false);
}
/** Smallest f32 >= x. */
function f32Up(x: f64): f32 {
  const f = <f32>x;
  return <f64>f >= x ? f : nextF32Toward(f, true);
}

/**
 * Build records of n instances: record i = the world box of instance i (transform at xf + 96 i, BLAS blasOf[i] whose
 * root box is the first node at blasTable[b].nodes), id i. Mirrors transformBox of the TS core.
 */
export function instanceRecords(xf: usize, blasOf: usize, blasTable: usize, n: u32, recs: usize): void {
  for (let i: u32 = 0; i < n; i++) {
    const m = xf + <usize>i * XF_BYTES;
    const b = load<u32>(blasOf + ((<usize>i) << 2));
    const box = <usize>load<u32>(blasTable + <usize>b * BLAS_BYTES);
    const r = recs + <usize>i * REC_BYTES;
    for (let a: usize = 0; a < 3; a++) {
      const row = m + a * 32;
      let lo = load<f64>(row, 24);
      let hi = lo;
      for (let j: usize = 0; j < 3; j++) {
        const s = load<f64>(row + j * 8);
        const p = s * <f64>load<f32>(box + j * 4);
        const q = s * <f64>load<f32>(box + 12 + j * 4);
        lo += p < q ? p : q;
        hi += p < q ? q : p;
      }
      store<f32>(r + a * 4, f32Down(lo));
      store<f32>(r + 16 + a * 4, f32Up(hi));
    }
    store<u32>(r, i, REC_ID);
    store<u32>(r, 0, 28);
  }
}

/** 2^-40: the singular ratio of invertTransform (src/core/instances.ts). */
const SINGULAR_RATIO: f64 = 9.094947017729282e-13;

/**
 * Checks n transforms (12 f64 each at xf) and writes their inverses at inv, in one pass: the same f64 expressions in
 * the same order as invertTransform of the TS core, so the inverses are bit-identical and the same transforms are
 * refused. Returns -1, or the first refused instance (the glue asks the TS core for the words of the refusal).
 */
export function invertTransforms(xf: usize, inv: usize, n: u32): i32 {
  for (let i: u32 = 0; i < n; i++) {
    const m = xf + <usize>i * XF_BYTES;
    const o = inv + <usize>i * XF_BYTES;
    for (let q: usize = 0; q < 12; q++) {
      if (!isFinite<f64>(load<f64>(m + (q << 3)))) return <i32>i;
    }
    const a = load<f64>(m),
      b = load<f64>(m, 8),
      c = load<f64>(m, 16),
      d = load<f64>(m, 32),
      e = load<f64>(m, 40),
      f = load<f64>(m, 48),
      g = load<f64>(m, 64),
      h = load<f64>(m, 72),
      k = load<f64>(m, 80);
    const A = e * k - f * h;
    const B = f * g - d * k;
    const C = d * h - e * g;
    const det = a * A + b * B + c * C;
    const rows = Math.sqrt(a * a + b * b + c * c) * Math.sqrt(d * d + e * e + f * f) * Math.sqrt(g * g + h * h + k * k);
    if (!(Math.abs(det) > rows * SINGULAR_RATIO) || !(rows < Infinity)) return <i32>i;
    const r = 1 / det;
    const i00 = A * r,
      i01 = (c * h - b * k) * r,
      i02 = (b * f - c * e) * r;
    const i10 = B * r,
      i11 = (a * k - c * g) * r,
      i12 = (c * d - a * f) * r;
    const i20 = C * r,
      i21 = (b * g - a * h) * r,
      i22 = (a * e - b * d) * r;
    const tx = load<f64>(m, 24),
      ty = load<f64>(m, 56),
      tz = load<f64>(m, 88);
    const t0 = -(i00 * tx + i01 * ty + i02 * tz);
    const t1 = -(i10 * tx + i11 * ty + i12 * tz);
    const t2 = -(i20 * tx + i21 * ty + i22 * tz);
    store<f64>(o, i00);
    store<f64>(o, i01, 8);
    store<f64>(o, i02, 16);
    store<f64>(o, t0, 24);
    store<f64>(o, i10, 32);
    store<f64>(o, i11, 40);
    store<f64>(o, i12, 48);
    store<f64>(o, t1, 56);
    store<f64>(o, i20, 64);
    store<f64>(o, i21, 72);
    store<f64>(o, i22, 80);
    store<f64>(o, t2, 88);
    for (let q: usize = 0; q < 12; q++) {
      if (!isFinite<f64>(load<f64>(o + (q << 3)))) return <i32>i;
    }
  }
  return -1;
}

/**
 * Rays [0, rayCount) through the instances (see the file comment for the layout). `inv` holds the inverse transforms.
 * anyHit != 0 stops at the first instance hit (then only the instance is meaningful). Returns the number of hits.
 */
export function traceInstances(
  tlas: usize,
  tlasCount: u32,
  tlasPrims: usize,
  inv: usize,
  blasOf: usize,
  blasTable: usize,
  rays: usize,
  rayCount: u32,
  out: usize,
  stack: usize,
  blasStack: usize,
  test: i32,
  anyHit: i32,
  tlasScale: f64,
): u32 {
  let hits: u32 = 0;
  const any = anyHit != 0;
  for (let r: u32 = 0; r < rayCount; r++) {
    const p = rays + <usize>r * 64;
    const wox = load<f64>(p),
      woy = load<f64>(p, 8),
      woz = load<f64>(p, 16),
      wdx = load<f64>(p, 24),
      wdy = load<f64>(p, 32),
      wdz = load<f64>(p, 40),
      tMin = load<f64>(p, 48),
      tMax = load<f64>(p, 56);
    let best = tMax;
    let bestInst: i32 = -1,
      bestPrim: i32 = -1;
    let bu: f64 = 0,
      bv: f64 = 0;
    let nBox: u32 = 0,
      nTri: u32 = 0,
      nNodes: u32 = 0,
      nInst: u32 = 0;
    setSceneScale(tlasScale);
    if (setupRay64(wox, woy, woz, wdx, wdy, wdz, tMin, tMax)) {
      let limit = farLimit(best);
      nBox = 1;
      if (tlasCount == 0) nBox = 0;
      else if (boxEntry(tlas, limit) != Infinity) {
        let node: u32 = 0;
        let sp: usize = 0;
        while (true) {
          nNodes++;
          const base = tlas + <usize>node * NODE_BYTES;
          const meta = load<u32>(base, W_META_OFF);
          const link = load<u32>(base, W_LINK_OFF);
          let descend: i32 = -1;
          if (meta >= 4) {
            const end = link + (meta >>> 2);
            let stop = false;
            for (let k: u32 = link; k < end; k++) {
              const inst = load<u32>(tlasPrims + ((<usize>k) << 2));
              nInst++;
              // objectSpaceRay of the TS core, same expressions.
              const m = inv + <usize>inst * XF_BYTES;
              const ox = load<f64>(m) * wox + load<f64>(m, 8) * woy + load<f64>(m, 16) * woz + load<f64>(m, 24);
              const oy = load<f64>(m, 32) * wox + load<f64>(m, 40) * woy + load<f64>(m, 48) * woz + load<f64>(m, 56);
              const oz = load<f64>(m, 64) * wox + load<f64>(m, 72) * woy + load<f64>(m, 80) * woz + load<f64>(m, 88);
              const dx = load<f64>(m) * wdx + load<f64>(m, 8) * wdy + load<f64>(m, 16) * wdz;
              const dy = load<f64>(m, 32) * wdx + load<f64>(m, 40) * wdy + load<f64>(m, 48) * wdz;
              const dz = load<f64>(m, 64) * wdx + load<f64>(m, 72) * wdy + load<f64>(m, 80) * wdz;
              const b = blasTable + <usize>load<u32>(blasOf + ((<usize>inst) << 2)) * BLAS_BYTES;
              const bNodes = <usize>load<u32>(b),
                bCount = load<u32>(b, 4),
                bPrims = <usize>load<u32>(b, 8),
                bTri = <usize>load<u32>(b, 12);
              setSceneScale(load<f64>(b, 16));
              if (setupRay64(ox, oy, oz, dx, dy, dz, tMin, best)) {
                traverseOneCounted(bNodes, bCount, bPrims, bTri, blasStack, test, best, any);
                nBox += <u32>counter(0);
                nTri += <u32>counter(1);
                nNodes += <u32>counter(2);
                const slot = lastHitSlot();
                if (slot >= 0) {
                  if (any) {
                    bestInst = <i32>inst;
                    stop = true;
                  } else {
                    const t = lastHitT();
                    // At a tie (t == best) the lower instance index wins.
                    if (bestInst < 0 || t < best || <i32>inst < bestInst) {
                      hitBarycentrics(bTri, test);
                      best = t;
                      bestInst = <i32>inst;
                      bestPrim = load<i32>(bPrims + ((<usize>slot) << 2));
                      bu = lastHitU();
                      bv = lastHitV();
                      limit = farLimit(best);
                    }
                  }
                }
              }
              // Back to the world ray for the TLAS box tests.
              setSceneScale(tlasScale);
              setupRay64(wox, woy, woz, wdx, wdy, wdz, tMin, tMax);
              if (stop) break;
            }
            if (stop) break;
          } else {
            const l = node + 1;
            const tl = boxEntry(tlas + <usize>l * NODE_BYTES, limit);
            const tr = boxEntry(tlas + <usize>link * NODE_BYTES, limit);
            nBox += 2;
            if (tl != Infinity) {
              const e = stack + (sp << 4);
              if (tr != Infinity) {
                if (tr < tl) {
                  store<u32>(e, l);
                  store<f64>(e, tl, 8);
                  descend = <i32>link;
                } else {
                  store<u32>(e, link);
                  store<f64>(e, tr, 8);
                  descend = <i32>l;
                }
                sp++;
              } else descend = <i32>l;
            } else if (tr != Infinity) descend = <i32>link;
          }
          if (descend >= 0) {
            node = <u32>descend;
            continue;
          }
          let found = false;
          while (sp > 0) {
            sp--;
            const e = stack + (sp << 4);
            if (load<f64>(e, 8) <= limit) {
              node = load<u32>(e);
              found = true;
              break;
            }
          }
          if (!found) break;
        }
      }
    }
    const o = out + <usize>r * OUT_BYTES;
    if (bestInst >= 0) hits++;
    store<f64>(o, bestInst >= 0 && !any ? best : bestInst >= 0 ? 0 : Infinity);
    store<f64>(o, bestInst >= 0 ? bu : 0, 8);
    store<f64>(o, bestInst >= 0 ? bv : 0, 16);
    store<i32>(o, bestPrim, 24);
    store<i32>(o, bestInst, 28);
    store<u32>(o, nBox, 32);
    store<u32>(o, nTri, 36);
    store<u32>(o, nNodes, 40);
    store<u32>(o, nInst, 44);
  }
  return hits;
}
