// Collision and nearest-point kernels, mirroring src/core/query/collide.ts and nearest.ts step for step (same
// traversal order, same f64 expressions in the same order, so the same doubles and the same counters):
// - transformB: B's leaf-order triangles (f32) and node boxes carried into A's space by the 3x4 transform, as
//   collide.ts's transformTriangles / transformBoxes (identity = plain f64 copies, no margin, as collide's null);
// - collidePairs: the simultaneous descent of collide.ts; the narrow phase runs the FILTERED predicates of
//   src/core/query/exact.ts only: a pair whose answer needs a sign the filter cannot certify (touching, coplanar,
//   degenerate) is written out as UNCERTAIN and the glue (src/wasm/proximity.ts) decides it with the TS exact test,
//   so the final pairs are the TS core's exactly;
// - nearestPoints: nearest.ts's branch and bound for a batch of points; trianglesWithin: its range query.
//
// Memory (laid out by the glue): nodes 32 B/node; triA f32 9 per leaf primitive; triB64 f64 9 per leaf primitive;
// boxesB f64 6 per node; stack u32 pairs; out u32 triples (kA, kB, flag) in traversal order.

const ORIENT3D_BOUND: f64 = 2e-15;
const TINY: f64 = 1e-250;
const TRANSFORM_BOUND: f64 = 2e-15;
const TINY_MARGIN: f64 = 1e-300;
const UNSURE: i32 = 2;

let boxPairTests: u32 = 0;
let trianglePairTests: u32 = 0;
let nearBoxTests: u32 = 0;
let nearTriTests: u32 = 0;

/** 0 box pair tests, 1 triangle pair tests (collidePairs); 2 box tests, 3 triangle tests (nearestPoints). */
export function proximityCounter(i: i32): f64 {
  if (i == 0) return <f64>boxPairTests;
  if (i == 1) return <f64>trianglePairTests;
  if (i == 2) return <f64>nearBoxTests;
  return <f64>nearTriTests;
}

/** Applies the 3x4 transform at xf to triangles (f32, 9 per primitive) and boxes (node format) of B. */
export function transformB(
  xf: usize,
  identity: i32,
  tri: usize,
  triCount: u32,
  nodes: usize,
  nodeCount: u32,
  triOut: usize,
  boxOut: usize,
): i32 {
  const t0 = load<f64>(xf),
    t1 = load<f64>(xf, 8),
    t2 = load<f64>(xf, 16),
    t3 = load<f64>(xf, 24);
  const t4 = load<f64>(xf, 32),
    t5 = load<f64>(xf, 40),
    t6 = load<f64>(xf, 48),
    t7 = load<f64>(xf, 56);
  const t8 = load<f64>(xf, 64),
    t9 = load<f64>(xf, 72),
    t10 = load<f64>(xf, 80),
    t11 = load<f64>(xf, 88);
  if (identity != 0) {
    const nf = triCount * 9;
    for (let k: u32 = 0; k < nf; k++) store<f64>(triOut + <usize>k * 8, <f64>load<f32>(tri + <usize>k * 4));
  } else {
    const nv = triCount * 3;
    for (let v: u32 = 0; v < nv; v++) {
      const s = tri + <usize>v * 12;
      const x = <f64>load<f32>(s),
        y = <f64>load<f32>(s, 4),
        z = <f64>load<f32>(s, 8);
      const d = triOut + <usize>v * 24;
      const ox = t0 * x + t1 * y + t2 * z + t3;
      const oy = t4 * x + t5 * y + t6 * z + t7;
      const oz = t8 * x + t9 * y + t10 * z + t11;
      store<f64>(d, ox);
      store<f64>(d, oy, 8);
      store<f64>(d, oz, 16);
      if (!isFinite(ox + oy + oz)) return <i32>v;
    }
  }
  for (let i: u32 = 0; i < nodeCount; i++) {
    const o = nodes + <usize>i * 32;
    const q = boxOut + <usize>i * 48;
    if (identity != 0) {
      for (let k: usize = 0; k < 6; k++) store<f64>(q + 8 * k, <f64>load<f32>(o + 4 * k));
      continue;
    }
    for (let r: i32 = 0; r < 3; r++) {
      const row = xf + <usize>(32 * r);
      let lo = load<f64>(row, 24);
      let hi = lo;
      let mag = Math.abs(lo);
      for (let c: i32 = 0; c < 3; c++) {
        const m = load<f64>(row + 8 * c);
        const p = m * <f64>load<f32>(o + 4 * c);
        const s = m * <f64>load<f32>(o + 12 + 4 * c);
        if (p < s) {
          lo += p;
          hi += s;
        } else {
          lo += s;
          hi += p;
        }
        mag += Math.abs(p) > Math.abs(s) ? Math.abs(p) : Math.abs(s);
      }
      const margin = TRANSFORM_BOUND * mag + TINY_MARGIN;
      store<f64>(q + 8 * r, lo - margin);
      store<f64>(q + 24 + 8 * r, hi + margin);
    }
  }
  return -1;
}

// The six vertices of the pair under test (T1 = 0..2, T2 = 3..5), x y z f64 each.
const P: usize = memory.data(18 * 8);

function px(i: i32, ax: i32): f64 {
  return load<f64>(P + <usize>(8 * (3 * i + ax)));
}

/** orient3d of exact.ts, filter only: 1 or -1 when certain, UNSURE otherwise. */
function o3(i: i32, j: i32, k: i32, l: i32): i32 {
  const dx = px(l, 0),
    dy = px(l, 1),
    dz = px(l, 2);
  const adx = px(i, 0) - dx,
    ady = px(i, 1) - dy,
    adz = px(i, 2) - dz;
  const bdx = px(j, 0) - dx,
    bdy = px(j, 1) - dy,
    bdz = px(j, 2) - dz;
  const cdx = px(k, 0) - dx,
    cdy = px(k, 1) - dy,
    cdz = px(k, 2) - dz;
  const bc = bdy * cdz - bdz * cdy;
  const ca = cdy * adz - cdz * ady;
  const ab = ady * bdz - adz * bdy;
  const det = adx * bc + bdx * ca + cdx * ab;
  const perm =
    Math.abs(adx) * (Math.abs(bdy * cdz) + Math.abs(bdz * cdy)) +
    Math.abs(bdx) * (Math.abs(cdy * adz) + Math.abs(cdz * ady)) +
    Math.abs(cdx) * (Math.abs(ady * bdz) + Math.abs(adz * bdy));
  if (perm > TINY && perm < Infinity) {
    const bound = ORIENT3D_BOUND * perm;
    if (det > bound) return 1;
    if (det < -bound) return -1;
  }
  return UNSURE;
}

function boxesDisjoint(): bool {
  for (let ax = 0; ax < 3; ax++) {
    const a0 = px(0, ax),
      a1 = px(1, ax),
      a2 = px(2, ax);
    const b0 = px(3, ax),
      b1 = px(4, ax),
      b2 = px(5, ax);
    const aMin = a0 < a1 ? (a0 < a2 ? a0 : a2) : a1 < a2 ? a1 : a2;
    const aMax = a0 > a1 ? (a0 > a2 ? a0 : a2) : a1 > a2 ? a1 : a2;
    const bMin = b0 < b1 ? (b0 < b2 ? b0 : b2) : b1 < b2 ? b1 : b2;
    const bMax = b0 > b1 ? (b0 > b2 ? b0 : b2) : b1 > b2 ? b1 : b2;
    if (aMax < bMin || bMax < aMin) return true;
  }
  return false;
}

/** segTriProper of tri-tri.ts for certain nonzero plane signs sp, sq: 0, 1 or UNSURE. */
function segTri(p: i32, q: i32, a: i32, sp: i32, sq: i32): i32 {
  if (sp * sq > 0) return 0;
  const v1 = o3(p, q, a, a + 1);
  const v2 = o3(p, q, a + 1, a + 2);
  const v3 = o3(p, q, a + 2, a);
  if (v1 == UNSURE || v2 == UNSURE || v3 == UNSURE) return UNSURE;
  return (v1 > 0 || v2 > 0 || v3 > 0) && (v1 < 0 || v2 < 0 || v3 < 0) ? 0 : 1;
}

/** trianglesIntersect of tri-tri.ts with certain signs only: 0 apart, 1 intersecting, UNSURE. */
function triTri(ta: usize, tb: usize): i32 {
  for (let k = 0; k < 9; k++) {
    store<f64>(P + <usize>(8 * k), <f64>load<f32>(ta + <usize>(4 * k)));
    store<f64>(P + <usize>(72 + 8 * k), load<f64>(tb + <usize>(8 * k)));
  }
  if (boxesDisjoint()) return 0;
  const a0 = o3(3, 4, 5, 0),
    a1 = o3(3, 4, 5, 1),
    a2 = o3(3, 4, 5, 2);
  if (a0 != UNSURE && a1 != UNSURE && a2 != UNSURE && a0 * a1 > 0 && a1 * a2 > 0) return 0;
  const b0 = o3(0, 1, 2, 3),
    b1 = o3(0, 1, 2, 4),
    b2 = o3(0, 1, 2, 5);
  if (b0 != UNSURE && b1 != UNSURE && b2 != UNSURE && b0 * b1 > 0 && b1 * b2 > 0) return 0;
  // Certain signs are never 0, so both triangles span planes and no segment lies in the other's plane.
  if (a0 == UNSURE || a1 == UNSURE || a2 == UNSURE || b0 == UNSURE || b1 == UNSURE || b2 == UNSURE) return UNSURE;
  let unsure = false;
  let r = segTri(0, 1, 3, a0, a1);
  if (r == 1) return 1;
  unsure = unsure || r == UNSURE;
  r = segTri(1, 2, 3, a1, a2);
  if (r == 1) return 1;
  unsure = unsure || r == UNSURE;
  r = segTri(2, 0, 3, a2, a0);
  if (r == 1) return 1;
  unsure = unsure || r == UNSURE;
  r = segTri(3, 4, 0, b0, b1);
  if (r == 1) return 1;
  unsure = unsure || r == UNSURE;
  r = segTri(4, 5, 0, b1, b2);
  if (r == 1) return 1;
  unsure = unsure || r == UNSURE;
  r = segTri(5, 3, 0, b2, b0);
  if (r == 1) return 1;
  unsure = unsure || r == UNSURE;
  return unsure ? UNSURE : 0;
}

function halfArea(n: usize): f64 {
  const dx = <f64>load<f32>(n, 12) - <f64>load<f32>(n);
  const dy = <f64>load<f32>(n, 16) - <f64>load<f32>(n, 4);
  const dz = <f64>load<f32>(n, 20) - <f64>load<f32>(n, 8);
  return dx * dy + dy * dz + dz * dx;
}

function overlap(na: usize, qb: usize): bool {
  return !(
    <f64>load<f32>(na, 12) < load<f64>(qb) ||
    load<f64>(qb, 24) < <f64>load<f32>(na) ||
    <f64>load<f32>(na, 16) < load<f64>(qb, 8) ||
    load<f64>(qb, 32) < <f64>load<f32>(na, 4) ||
    <f64>load<f32>(na, 20) < load<f64>(qb, 16) ||
    load<f64>(qb, 40) < <f64>load<f32>(na, 8)
  );
}

// Lazy transform state of one collidePairs call (B's boxes and triangles are carried into A's space the first time
// the traversal touches them, as collide.ts does: a stamp per node / triangle equal to `curEpoch` marks them done).
let curXf: usize = 0;
let curIdentity: i32 = 0;
let curEpoch: u32 = 0;
let curNodesB: usize = 0;
let curTriBf: usize = 0;
let curTriB: usize = 0;
let curBoxesB: usize = 0;
let curBoxStamp: usize = 0;
let curTriStamp: usize = 0;

function ensureBox(i: u32): void {
  const st = curBoxStamp + <usize>i * 4;
  if (load<u32>(st) == curEpoch) return;
  store<u32>(st, curEpoch);
  const o = curNodesB + <usize>i * 32;
  const q = curBoxesB + <usize>i * 48;
  if (curIdentity != 0) {
    for (let k: usize = 0; k < 6; k++) store<f64>(q + 8 * k, <f64>load<f32>(o + 4 * k));
    return;
  }
  for (let r: i32 = 0; r < 3; r++) {
    const row = curXf + <usize>(32 * r);
    let lo = load<f64>(row, 24);
    let hi = lo;
    let mag = Math.abs(lo);
    for (let c: i32 = 0; c < 3; c++) {
      const m = load<f64>(row + 8 * c);
      const p = m * <f64>load<f32>(o + 4 * c);
      const s = m * <f64>load<f32>(o + 12 + 4 * c);
      if (p < s) {
        lo += p;
        hi += s;
      } else {
        lo += s;
        hi += p;
      }
      mag += Math.abs(p) > Math.abs(s) ? Math.abs(p) : Math.abs(s);
    }
    const margin = TRANSFORM_BOUND * mag + TINY_MARGIN;
    store<f64>(q + 8 * r, lo - margin);
    store<f64>(q + 24 + 8 * r, hi + margin);
  }
}

function ensureTri(j: u32): void {
  const st = curTriStamp + <usize>j * 4;
  if (load<u32>(st) == curEpoch) return;
  store<u32>(st, curEpoch);
  const src = curTriBf + <usize>j * 36;
  const dst = curTriB + <usize>j * 72;
  if (curIdentity != 0) {
    for (let k: usize = 0; k < 9; k++) store<f64>(dst + 8 * k, <f64>load<f32>(src + 4 * k));
    return;
  }
  const xf = curXf;
  for (let v: usize = 0; v < 3; v++) {
    const x = <f64>load<f32>(src + 12 * v),
      y = <f64>load<f32>(src + 12 * v, 4),
      z = <f64>load<f32>(src + 12 * v, 8);
    store<f64>(dst + 24 * v, load<f64>(xf) * x + load<f64>(xf, 8) * y + load<f64>(xf, 16) * z + load<f64>(xf, 24));
    store<f64>(
      dst + 24 * v,
      load<f64>(xf, 32) * x + load<f64>(xf, 40) * y + load<f64>(xf, 48) * z + load<f64>(xf, 56),
      8,
    );
    store<f64>(
      dst + 24 * v,
      load<f64>(xf, 64) * x + load<f64>(xf, 72) * y + load<f64>(xf, 80) * z + load<f64>(xf, 88),
      16,
    );
  }
}

/**
 * Collision broad + narrow phase (B's boxes and triangles transformed lazily from triBf / nodesB, see ensureBox,
 * ensureTri; stamps hold 1 u32 per node / triangle, all != epoch at the first call of a layout). Writes (kA, kB, flag) u32 triples to out (flag 1 = intersecting, 2 = undecided)
 * in traversal order; stops at the first certain pair when firstOnly. Returns the number of triples, or -1 when
 * outCap triples did not suffice (the glue grows out and calls again).
 */
export function collidePairs(
  nodesA: usize,
  triA: usize,
  nodesB: usize,
  triBf: usize,
  triB: usize,
  boxesB: usize,
  boxStamp: usize,
  triStamp: usize,
  epoch: u32,
  xf: usize,
  identity: i32,
  stack: usize,
  out: usize,
  outCap: u32,
  firstOnly: i32,
): i32 {
  curXf = xf;
  curIdentity = identity;
  curEpoch = epoch;
  curNodesB = nodesB;
  curTriBf = triBf;
  curTriB = triB;
  curBoxesB = boxesB;
  curBoxStamp = boxStamp;
  curTriStamp = triStamp;
  ensureBox(0);
  let nBox: u32 = 1;
  let nTri: u32 = 0;
  let count: u32 = 0;
  let sp: usize = 0;
  if (overlap(nodesA, boxesB)) {
    store<u32>(stack, 0);
    store<u32>(stack, 0, 4);
    sp = 1;
  }
  let stop = false;
  while (sp > 0 && !stop) {
    sp--;
    const a = load<u32>(stack + sp * 8);
    const b = load<u32>(stack + sp * 8, 4);
    const na = nodesA + <usize>a * 32;
    const nb = nodesB + <usize>b * 32;
    const metaA = load<u32>(na, 28);
    const metaB = load<u32>(nb, 28);
    if (metaA >= 4 && metaB >= 4) {
      const fa0 = load<u32>(na, 24);
      const ea = fa0 + (metaA >>> 2);
      const fb0 = load<u32>(nb, 24);
      const eb = fb0 + (metaB >>> 2);
      for (let i = fa0; i < ea && !stop; i++) {
        for (let j = fb0; j < eb; j++) {
          nTri++;
          ensureTri(j);
          const r = triTri(triA + <usize>i * 36, triB + <usize>j * 72);
          if (r != 0) {
            if (count == outCap) {
              boxPairTests = nBox;
              trianglePairTests = nTri;
              return -1;
            }
            const o = out + <usize>count * 12;
            store<u32>(o, i);
            store<u32>(o, j, 4);
            store<u32>(o, <u32>r, 8);
            count++;
            if (r == 1 && firstOnly != 0) {
              stop = true;
              break;
            }
          }
        }
      }
      continue;
    }
    const splitA = metaB >= 4 || (metaA < 4 && halfArea(na) >= halfArea(nb));
    if (splitA) {
      const qb = boxesB + <usize>b * 48;
      const right = load<u32>(na, 24);
      nBox += 2;
      if (overlap(nodesA + <usize>right * 32, qb)) {
        store<u32>(stack + sp * 8, right);
        store<u32>(stack + sp * 8, b, 4);
        sp++;
      }
      if (overlap(na + 32, qb)) {
        store<u32>(stack + sp * 8, a + 1);
        store<u32>(stack + sp * 8, b, 4);
        sp++;
      }
    } else {
      const right = load<u32>(nb, 24);
      nBox += 2;
      ensureBox(right);
      ensureBox(b + 1);
      if (overlap(na, boxesB + <usize>right * 48)) {
        store<u32>(stack + sp * 8, a);
        store<u32>(stack + sp * 8, right, 4);
        sp++;
      }
      if (overlap(na, boxesB + <usize>(b + 1) * 48)) {
        store<u32>(stack + sp * 8, a);
        store<u32>(stack + sp * 8, b + 1, 4);
        sp++;
      }
    }
  }
  boxPairTests = nBox;
  trianglePairTests = nTri;
  return <i32>count;
}

// ---- nearest point (nearest.ts) ----

const SLACK: f64 = 9.313225746154785e-10; // 2^-30
const SLACK_SQ: f64 = 1.0 + 9.094947017729282e-13; // 1 + 2^-40
let cpX: f64 = 0;
let cpY: f64 = 0;
let cpZ: f64 = 0;

function closestOnSegment(ax: f64, ay: f64, az: f64, bx: f64, by: f64, bz: f64, qx: f64, qy: f64, qz: f64): f64 {
  const ex = bx - ax;
  const ey = by - ay;
  const ez = bz - az;
  const len2 = ex * ex + ey * ey + ez * ez;
  let t = len2 > 0 ? ((qx - ax) * ex + (qy - ay) * ey + (qz - az) * ez) / len2 : 0;
  if (!(t > 0)) t = 0;
  else if (t > 1) t = 1;
  const x = ax + t * ex;
  const y = ay + t * ey;
  const z = az + t * ez;
  cpX = x;
  cpY = y;
  cpZ = z;
  return (qx - x) * (qx - x) + (qy - y) * (qy - y) + (qz - z) * (qz - z);
}

/** closestPointOnTriangle of nearest.ts (same branches, same expressions); the point goes to cpX/Y/Z. */
function closestOnTriangle(v: usize, qx: f64, qy: f64, qz: f64): f64 {
  const ax = <f64>load<f32>(v),
    ay = <f64>load<f32>(v, 4),
    az = <f64>load<f32>(v, 8);
  const bx = <f64>load<f32>(v, 12),
    by = <f64>load<f32>(v, 16),
    bz = <f64>load<f32>(v, 20);
  const cx = <f64>load<f32>(v, 24),
    cy = <f64>load<f32>(v, 28),
    cz = <f64>load<f32>(v, 32);
  const abx = bx - ax,
    aby = by - ay,
    abz = bz - az;
  const acx = cx - ax,
    acy = cy - ay,
    acz = cz - az;
  let x: f64, y: f64, z: f64;
  const nx = aby * acz - abz * acy;
  const ny = abz * acx - abx * acz;
  const nz = abx * acy - aby * acx;
  if (nx == 0 && ny == 0 && nz == 0) {
    let best = closestOnSegment(ax, ay, az, bx, by, bz, qx, qy, qz);
    let bX = cpX,
      bY = cpY,
      bZ = cpZ;
    let d = closestOnSegment(bx, by, bz, cx, cy, cz, qx, qy, qz);
    if (d < best) {
      best = d;
      bX = cpX;
      bY = cpY;
      bZ = cpZ;
    }
    d = closestOnSegment(cx, cy, cz, ax, ay, az, qx, qy, qz);
    if (d < best) {
      best = d;
      bX = cpX;
      bY = cpY;
      bZ = cpZ;
    }
    cpX = bX;
    cpY = bY;
    cpZ = bZ;
    return best;
  }
  const apx = qx - ax,
    apy = qy - ay,
    apz = qz - az;
  const d1 = abx * apx + aby * apy + abz * apz;
  const d2 = acx * apx + acy * apy + acz * apz;
  const bpx = qx - bx,
    bpy = qy - by,
    bpz = qz - bz;
  const d3 = abx * bpx + aby * bpy + abz * bpz;
  const d4 = acx * bpx + acy * bpy + acz * bpz;
  const cpx = qx - cx,
    cpy = qy - cy,
    cpz = qz - cz;
  const d5 = abx * cpx + aby * cpy + abz * cpz;
  const d6 = acx * cpx + acy * cpy + acz * cpz;
  const vc = d1 * d4 - d3 * d2;
  const vb = d5 * d2 - d1 * d6;
  const va = d3 * d6 - d5 * d4;
  if (d1 <= 0 && d2 <= 0) {
    x = ax;
    y = ay;
    z = az;
  } else if (d3 >= 0 && d4 <= d3) {
    x = bx;
    y = by;
    z = bz;
  } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const den = d1 - d3;
    const t = den > 0 ? d1 / den : 0;
    x = ax + t * abx;
    y = ay + t * aby;
    z = az + t * abz;
  } else if (d6 >= 0 && d5 <= d6) {
    x = cx;
    y = cy;
    z = cz;
  } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const den = d2 - d6;
    const t = den > 0 ? d2 / den : 0;
    x = ax + t * acx;
    y = ay + t * acy;
    z = az + t * acz;
  } else if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const den = d4 - d3 + (d5 - d6);
    const t = den > 0 ? (d4 - d3) / den : 0;
    x = bx + t * (cx - bx);
    y = by + t * (cy - by);
    z = bz + t * (cz - bz);
  } else {
    const denom = va + vb + vc;
    let s = denom > 0 ? vb / denom : 0;
    let t = denom > 0 ? vc / denom : 0;
    if (!(s > 0)) s = 0;
    if (!(t > 0)) t = 0;
    if (s + t > 1) {
      const sum = s + t;
      s /= sum;
      t /= sum;
    }
    x = ax + abx * s + acx * t;
    y = ay + aby * s + acy * t;
    z = az + abz * s + acz * t;
  }
  cpX = x;
  cpY = y;
  cpZ = z;
  return (qx - x) * (qx - x) + (qy - y) * (qy - y) + (qz - z) * (qz - z);
}

function boxDistance2(n: usize, qx: f64, qy: f64, qz: f64): f64 {
  let d: f64 = 0;
  let t = <f64>load<f32>(n) - qx;
  if (t > 0) d += t * t;
  else {
    t = qx - <f64>load<f32>(n, 12);
    if (t > 0) d += t * t;
  }
  t = <f64>load<f32>(n, 4) - qy;
  if (t > 0) d += t * t;
  else {
    t = qy - <f64>load<f32>(n, 16);
    if (t > 0) d += t * t;
  }
  t = <f64>load<f32>(n, 8) - qz;
  if (t > 0) d += t * t;
  else {
    t = qz - <f64>load<f32>(n, 20);
    if (t > 0) d += t * t;
  }
  return d;
}

function pruneBound(r2: f64, slack: f64): f64 {
  if (r2 == Infinity) return Infinity;
  const l = Math.sqrt(r2) + slack;
  return l * l * SLACK_SQ;
}

/**
 * Nearest point for each of `count` points (3 f64 each) within sqrt(r2): out gets 5 f64 per point (prim or -1,
 * distance, x, y, z). prims maps leaf order to input order; scale = sceneScale of the tree. stack: 12 B per entry.
 */
export function nearestPoints(
  nodes: usize,
  nodeCount: u32,
  prims: usize,
  tri: usize,
  points: usize,
  count: u32,
  r2: f64,
  scale: f64,
  stack: usize,
  out: usize,
): void {
  let nBox: u32 = 0;
  let nTri: u32 = 0;
  for (let q: u32 = 0; q < count; q++) {
    const qx = load<f64>(points + <usize>q * 24);
    const qy = load<f64>(points + <usize>q * 24, 8);
    const qz = load<f64>(points + <usize>q * 24, 16);
    let best2 = r2;
    let bestPrim: i32 = -1;
    let bx: f64 = 0,
      by: f64 = 0,
      bz: f64 = 0;
    if (nodeCount > 0 && r2 >= 0) {
      let m = scale;
      const a = Math.max(Math.max(Math.abs(qx), Math.abs(qy)), Math.abs(qz));
      if (a > m) m = a;
      const slack = SLACK * m + 1e-300;
      let limit = pruneBound(best2, slack);
      nBox++;
      const d0 = boxDistance2(nodes, qx, qy, qz);
      if (d0 <= limit) {
        let node: u32 = 0;
        let sp: usize = 0;
        while (true) {
          const o = nodes + <usize>node * 32;
          const meta = load<u32>(o, 28);
          if (meta >= 4) {
            const first = load<u32>(o, 24);
            const end = first + (meta >>> 2);
            for (let k = first; k < end; k++) {
              nTri++;
              const d2 = closestOnTriangle(tri + <usize>k * 36, qx, qy, qz);
              const prim = load<i32>(prims + <usize>k * 4);
              if (d2 < best2 || (d2 == best2 && (bestPrim < 0 || prim < bestPrim))) {
                best2 = d2;
                bestPrim = prim;
                bx = cpX;
                by = cpY;
                bz = cpZ;
                limit = pruneBound(best2, slack);
              }
            }
          } else {
            const left = node + 1;
            const right = load<u32>(o, 24);
            const dl = boxDistance2(nodes + <usize>left * 32, qx, qy, qz);
            const dr = boxDistance2(nodes + <usize>right * 32, qx, qy, qz);
            nBox += 2;
            const inL = dl <= limit;
            const inR = dr <= limit;
            if (inL && inR) {
              const e = stack + sp * 12;
              if (dr < dl) {
                store<u32>(e, left);
                store<f64>(e, dl, 4);
                node = right;
              } else {
                store<u32>(e, right);
                store<f64>(e, dr, 4);
                node = left;
              }
              sp++;
              continue;
            }
            if (inL) {
              node = left;
              continue;
            }
            if (inR) {
              node = right;
              continue;
            }
          }
          let next: i32 = -1;
          while (sp > 0) {
            sp--;
            const e = stack + sp * 12;
            if (load<f64>(e, 4) <= limit) {
              next = <i32>load<u32>(e);
              break;
            }
          }
          if (next < 0) break;
          node = <u32>next;
        }
      }
    }
    const r = out + <usize>q * 40;
    store<f64>(r, <f64>bestPrim);
    store<f64>(r, bestPrim >= 0 ? Math.sqrt(best2) : Infinity, 8);
    store<f64>(r, bestPrim >= 0 ? bx : NaN, 16);
    store<f64>(r, bestPrim >= 0 ? by : NaN, 24);
    store<f64>(r, bestPrim >= 0 ? bz : NaN, 32);
  }
  nearBoxTests = nBox;
  nearTriTests = nTri;
}

/**
 * The range query of nearest.ts (trianglesWithin) for one point: every triangle whose squared distance from
 * (qx, qy, qz) is <= r2, by the same branch and bound with the bound fixed at r2 (the same boxes opened, the same
 * triangles tested, so the same counters). Writes the input-order ids to out (room for every triangle: the glue
 * sizes it) in traversal order and returns their number; proximityCounter(2) and (3) give the box and triangle tests.
 */
export function trianglesWithin(
  nodes: usize,
  nodeCount: u32,
  prims: usize,
  tri: usize,
  qx: f64,
  qy: f64,
  qz: f64,
  r2: f64,
  scale: f64,
  stack: usize,
  out: usize,
): u32 {
  let nBox: u32 = 0;
  let nTri: u32 = 0;
  let found: u32 = 0;
  if (nodeCount > 0 && r2 >= 0) {
    let m = scale;
    const a = Math.max(Math.max(Math.abs(qx), Math.abs(qy)), Math.abs(qz));
    if (a > m) m = a;
    const limit = pruneBound(r2, SLACK * m + 1e-300);
    nBox++;
    if (boxDistance2(nodes, qx, qy, qz) <= limit) {
      let node: u32 = 0;
      let sp: usize = 0;
      while (true) {
        const o = nodes + <usize>node * 32;
        const meta = load<u32>(o, 28);
        if (meta >= 4) {
          const first = load<u32>(o, 24);
          const end = first + (meta >>> 2);
          for (let k = first; k < end; k++) {
            nTri++;
            if (closestOnTriangle(tri + <usize>k * 36, qx, qy, qz) <= r2) {
              store<u32>(out + ((<usize>found) << 2), load<u32>(prims + <usize>k * 4));
              found++;
            }
          }
        } else {
          const left = node + 1;
          const right = load<u32>(o, 24);
          const dl = boxDistance2(nodes + <usize>left * 32, qx, qy, qz);
          const dr = boxDistance2(nodes + <usize>right * 32, qx, qy, qz);
          nBox += 2;
          const inL = dl <= limit;
          const inR = dr <= limit;
          if (inL && inR) {
            // The order the TS core visits them in (nearer first), though the bound never tightens here.
            const e = stack + sp * 12;
            if (dr < dl) {
              store<u32>(e, left);
              store<f64>(e, dl, 4);
              node = right;
            } else {
              store<u32>(e, right);
              store<f64>(e, dr, 4);
              node = left;
            }
            sp++;
            continue;
          }
          if (inL) {
            node = left;
            continue;
          }
          if (inR) {
            node = right;
            continue;
          }
        }
        if (sp == 0) break;
        sp--;
        node = load<u32>(stack + sp * 12);
      }
    }
  }
  nearBoxTests = nBox;
  nearTriTests = nTri;
  return found;
}
