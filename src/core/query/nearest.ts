/**
 * Nearest point on a mesh to a query point, and the range query (every triangle within a radius).
 *
 * Branch and bound (the search of Arya & Mount's nearest-neighbour trees, on boxes): the search radius starts at
 * maxDistance (default Infinity) and shrinks to each closer triangle's distance; a box farther from the point than
 * the radius is pruned, with its subtree; the nearer child is visited first and the farther one waits on a stack,
 * pruned when popped if the radius has shrunk past it.
 *
 * Exactly the brute force's answer: both compute a triangle's distance with the same function
 * (closestPointOnTriangle) on the same f32 vertices in the same f64 arithmetic, ties go to the lowest triangle index,
 * and a box is pruned only when its computed distance exceeds the radius by `slack` (2^-30 of the coordinates'
 * magnitude), which dwarfs the rounding of both the box distance and a triangle's distance: so no box holding a
 * triangle that could win or tie is ever pruned.
 */
import type { NearestRecorder } from '../record/query-recorders';
import type { BVH, Mesh } from '../types';
import { leafTrianglesOf, trianglesUnder } from './leaf-triangles';
import { sceneScale } from './traverse';

/** The closest point found: input-order triangle `prim` (-1 when none), its `distance` and the point (x, y, z). */
export interface NearestHit {
  prim: number;
  distance: number;
  x: number;
  y: number;
  z: number;
}

export interface NearestCounters {
  boxTests: number;
  triangleTests: number;
}

export interface NearestOptions {
  /** Only triangles at most this far count (default Infinity). */
  maxDistance?: number;
  recorder?: NearestRecorder | null;
  counters?: NearestCounters | null;
}

const SLACK = 2 ** -30;
const SLACK_SQ = 1 + 2 ** -40;

/** Closest point of segment (a, b) to p into out[0..3); returns the squared distance. */
function closestOnSegment(
  ax: number,
  ay: number,
  az: number,
  bx: number,
  by: number,
  bz: number,
  px: number,
  py: number,
  pz: number,
  out: Float64Array,
): number {
  const ex = bx - ax;
  const ey = by - ay;
  const ez = bz - az;
  const len2 = ex * ex + ey * ey + ez * ez;
  let t = len2 > 0 ? ((px - ax) * ex + (py - ay) * ey + (pz - az) * ez) / len2 : 0;
  if (!(t > 0)) t = 0;
  else if (t > 1) t = 1;
  const x = ax + t * ex;
  const y = ay + t * ey;
  const z = az + t * ez;
  out[0] = x;
  out[1] = y;
  out[2] = z;
  return (px - x) * (px - x) + (py - y) * (py - y) + (pz - z) * (pz - z);
}

const seg = new Float64Array(3);

/**
 * Closest point of triangle v[o .. o+9) to p (Ericson 2005, "Real-Time Collision Detection" 5.1.5: the Voronoi
 * region of p), into out[0..3); returns the squared distance. Every division is guarded and the interior weights are
 * clamped, so the point is always on the triangle, also for zero-area and needle triangles (a zero-area triangle is
 * handled as its three edges).
 */
export function closestPointOnTriangle(
  v: ArrayLike<number>,
  o: number,
  px: number,
  py: number,
  pz: number,
  out: Float64Array,
): number {
  const ax = v[o];
  const ay = v[o + 1];
  const az = v[o + 2];
  const bx = v[o + 3];
  const by = v[o + 4];
  const bz = v[o + 5];
  const cx = v[o + 6];
  const cy = v[o + 7];
  const cz = v[o + 8];
  const abx = bx - ax;
  const aby = by - ay;
  const abz = bz - az;
  const acx = cx - ax;
  const acy = cy - ay;
  const acz = cz - az;
  let x: number;
  let y: number;
  let z: number;
  const nx = aby * acz - abz * acy;
  const ny = abz * acx - abx * acz;
  const nz = abx * acy - aby * acx;
  if (nx === 0 && ny === 0 && nz === 0) {
    let best = closestOnSegment(ax, ay, az, bx, by, bz, px, py, pz, out);
    let d = closestOnSegment(bx, by, bz, cx, cy, cz, px, py, pz, seg);
    if (d < best) {
      best = d;
      out[0] = seg[0];
      out[1] = seg[1];
      out[2] = seg[2];
    }
    d = closestOnSegment(cx, cy, cz, ax, ay, az, px, py, pz, seg);
    if (d < best) {
      best = d;
      out[0] = seg[0];
      out[1] = seg[1];
      out[2] = seg[2];
    }
    return best;
  }
  const apx = px - ax;
  const apy = py - ay;
  const apz = pz - az;
  const d1 = abx * apx + aby * apy + abz * apz;
  const d2 = acx * apx + acy * apy + acz * apz;
  const bpx = px - bx;
  const bpy = py - by;
  const bpz = pz - bz;
  const d3 = abx * bpx + aby * bpy + abz * bpz;
  const d4 = acx * bpx + acy * bpy + acz * bpz;
  const cpx = px - cx;
  const cpy = py - cy;
  const cpz = pz - cz;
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
    // Rounding (needle triangles) can push the weights just outside the triangle: clamp them back onto it.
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
  out[0] = x;
  out[1] = y;
  out[2] = z;
  return (px - x) * (px - x) + (py - y) * (py - y) + (pz - z) * (pz - z);
}

/** Squared distance from p to box f32[o .. o+6) (0 inside). */
function boxDistance2(f: Float32Array, o: number, px: number, py: number, pz: number): number {
  let d = 0;
  let t = f[o] - px;
  if (t > 0) d += t * t;
  else {
    t = px - f[o + 3];
    if (t > 0) d += t * t;
  }
  t = f[o + 1] - py;
  if (t > 0) d += t * t;
  else {
    t = py - f[o + 4];
    if (t > 0) d += t * t;
  }
  t = f[o + 2] - pz;
  if (t > 0) d += t * t;
  else {
    t = pz - f[o + 5];
    if (t > 0) d += t * t;
  }
  return d;
}

/** The pruning bound for a squared radius r2: boxes with a squared distance above it cannot hold a winner. */
function pruneBound(r2: number, slack: number): number {
  if (r2 === Infinity) return Infinity;
  const l = Math.sqrt(r2) + slack;
  return l * l * SLACK_SQ;
}

function slackFor(bvh: BVH, px: number, py: number, pz: number): number {
  let m = sceneScale(bvh);
  const a = Math.max(Math.abs(px), Math.abs(py), Math.abs(pz));
  if (a > m) m = a;
  return SLACK * m + 1e-300;
}

let stackNode = new Int32Array(256);
let stackD = new Float64Array(256);
let under = new Uint32Array(0);
const pt = new Float64Array(3);
let found = new Uint32Array(256);
let foundCount = 0;

function growStack(): void {
  const n = new Int32Array(stackNode.length * 2);
  n.set(stackNode);
  stackNode = n;
  const d = new Float64Array(stackD.length * 2);
  d.set(stackD);
  stackD = d;
}

function checkPoint(px: number, py: number, pz: number): void {
  if (!Number.isFinite(px) || !Number.isFinite(py) || !Number.isFinite(pz)) {
    throw new RangeError(`query point (${px}, ${py}, ${pz}) is not finite`);
  }
}

/**
 * Shared branch and bound. mode 0: nearest (the radius shrinks; fills hit); mode 1: range (fixed radius; collects
 * every triangle with squared distance <= r2 into `found`).
 */
function search(
  bvh: BVH,
  mesh: Mesh,
  px: number,
  py: number,
  pz: number,
  r2: number,
  range: boolean,
  hit: NearestHit | null,
  options: NearestOptions | undefined,
): void {
  checkPoint(px, py, pz);
  const rec = options?.recorder ?? null;
  let best2 = r2;
  let bestPrim = -1;
  let bx = 0;
  let by = 0;
  let bz = 0;
  let nBox = 0;
  let nTri = 0;
  foundCount = 0;
  if (bvh.nodeCount > 0 && r2 >= 0) {
    const f32 = bvh.f32;
    const u32 = bvh.u32;
    const prims = bvh.primIndices;
    const tris = leafTrianglesOf(bvh, mesh);
    if (rec !== null) {
      if (under.length < bvh.nodeCount) under = new Uint32Array(bvh.nodeCount);
      trianglesUnder(bvh, under);
    }
    const slack = slackFor(bvh, px, py, pz);
    let limit = pruneBound(best2, slack);
    nBox = 1;
    const d0 = boxDistance2(f32, 0, px, py, pz);
    let node = 0;
    let sp = 0;
    if (rec !== null) rec.boxTested(0, -1, Math.sqrt(d0), Math.sqrt(best2), d0 <= limit);
    if (d0 > limit) {
      if (rec !== null) rec.pruned(0, Math.sqrt(d0), Math.sqrt(best2), under[0]);
    } else {
      for (;;) {
        const o = 8 * node;
        const meta = u32[o + 7];
        if (meta >= 4) {
          const first = u32[o + 6];
          const end = first + (meta >>> 2);
          if (rec !== null) rec.leafEntered(node, first, meta >>> 2);
          for (let k = first; k < end; k++) {
            nTri++;
            const d2 = closestPointOnTriangle(tris, 9 * k, px, py, pz, pt);
            const prim = prims[k];
            if (rec !== null) rec.triangleTested(node, prim, Math.sqrt(d2));
            if (range) {
              if (d2 <= r2) {
                if (foundCount === found.length) {
                  const g = new Uint32Array(found.length * 2);
                  g.set(found);
                  found = g;
                }
                found[foundCount++] = prim;
              }
            } else if (d2 < best2 || (d2 === best2 && (bestPrim < 0 || prim < bestPrim))) {
              best2 = d2;
              bestPrim = prim;
              bx = pt[0];
              by = pt[1];
              bz = pt[2];
              limit = pruneBound(best2, slack);
              if (rec !== null) rec.radiusShrunk(prim, Math.sqrt(d2), bx, by, bz);
            }
          }
        } else {
          const left = node + 1;
          const right = u32[o + 6];
          const dl = boxDistance2(f32, 8 * left, px, py, pz);
          const dr = boxDistance2(f32, 8 * right, px, py, pz);
          nBox += 2;
          const inL = dl <= limit;
          const inR = dr <= limit;
          if (rec !== null) {
            const r = Math.sqrt(best2);
            rec.boxTested(left, node, Math.sqrt(dl), r, inL);
            rec.boxTested(right, node, Math.sqrt(dr), r, inR);
            if (!inL) rec.pruned(left, Math.sqrt(dl), r, under[left]);
            if (!inR) rec.pruned(right, Math.sqrt(dr), r, under[right]);
          }
          if (inL && inR) {
            if (sp === stackNode.length) growStack();
            // Nearer child first; the other waits with its distance.
            if (dr < dl) {
              stackNode[sp] = left;
              stackD[sp++] = dl;
              node = right;
            } else {
              stackNode[sp] = right;
              stackD[sp++] = dr;
              node = left;
            }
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
        let next = -1;
        while (sp > 0) {
          sp--;
          if (stackD[sp] <= limit) {
            next = stackNode[sp];
            break;
          }
          if (rec !== null) rec.pruned(stackNode[sp], Math.sqrt(stackD[sp]), Math.sqrt(best2), under[stackNode[sp]]);
        }
        if (next < 0) break;
        node = next;
      }
    }
  }
  const c = options?.counters;
  if (c !== null && c !== undefined) {
    c.boxTests += nBox;
    c.triangleTests += nTri;
  }
  if (hit !== null) {
    hit.prim = bestPrim;
    hit.distance = bestPrim >= 0 ? Math.sqrt(best2) : Infinity;
    hit.x = bestPrim >= 0 ? bx : NaN;
    hit.y = bestPrim >= 0 ? by : NaN;
    hit.z = bestPrim >= 0 ? bz : NaN;
  }
  if (rec !== null) {
    if (range) rec.done(-1, Math.sqrt(r2), nBox, nTri, foundCount);
    else rec.done(bestPrim, bestPrim >= 0 ? Math.sqrt(best2) : Infinity, nBox, nTri, bestPrim >= 0 ? 1 : 0);
  }
}

function checkRadius(name: string, r: number): void {
  if (Number.isNaN(r) || r < 0) throw new RangeError(`${name} is ${r}, expected a number >= 0 (or Infinity)`);
}

/**
 * The closest point of the mesh to (px, py, pz) within options.maxDistance: fills `hit` and returns true, or
 * prim -1, distance Infinity, point NaN and false when no triangle is that near (or the mesh is empty).
 */
export function nearestPoint(
  bvh: BVH,
  mesh: Mesh,
  px: number,
  py: number,
  pz: number,
  hit: NearestHit,
  options?: NearestOptions,
): boolean {
  const r = options?.maxDistance ?? Infinity;
  checkRadius('maxDistance', r);
  search(bvh, mesh, px, py, pz, r * r, false, hit, options);
  return hit.prim >= 0;
}

/** Input-order indices, ascending, of every triangle whose squared distance from p is <= radius^2. */
export function trianglesWithin(
  bvh: BVH,
  mesh: Mesh,
  px: number,
  py: number,
  pz: number,
  radius: number,
  options?: NearestOptions,
): Uint32Array {
  checkRadius('radius', radius);
  search(bvh, mesh, px, py, pz, radius * radius, true, null, options);
  return found.slice(0, foundCount).sort();
}
