/**
 * Exact geometric predicates on f64 inputs: the SIGN of orient3d, orient2d and a plane's value at a point, always
 * the sign of the exact real-number result for the given doubles. Used where a wrong sign would be a wrong answer:
 * the triangle-triangle test (tri-tri.ts) and frustum culling (cull.ts).
 *
 * Each predicate is a floating-point filter (Shewchuk 1997, "Adaptive Precision Floating-Point Arithmetic and Fast
 * Robust Geometric Predicates": evaluate in f64, trust the sign when |result| exceeds an a-priori bound on the
 * rounding error) with an exact fallback in BigInt integer arithmetic: every double is m * 2^e with an integer m,
 * so scaling all inputs of one predicate by 2^-min(e) makes them integers and the polynomial exact. The fallback
 * allocates (BigInts), but it runs only when the filter cannot decide: near-degenerate inputs (coplanar, touching,
 * shared vertices), which real meshes reach rarely and the hard cases reach on purpose.
 *
 * The error bounds are a little wider than Shewchuk's (about 18u for orient3d where his is 7u, u = 2^-53): a wider
 * bound only sends more cases to the exact path. Results whose magnitudes are near underflow skip the filter
 * (relative bounds fail for subnormals). Inputs must be finite.
 */

/** Filter constants: |computed| > BOUND * permanent proves the sign. */
export const ORIENT3D_BOUND = 2e-15;
export const ORIENT2D_BOUND = 1e-15;
export const PLANE_BOUND = 1e-15;
/** Below this permanent the relative bound may not hold (underflow): decide exactly. */
export const TINY = 1e-250;

/** Counts of exact fallbacks, for tests and benchmarks (how often the filter could not decide). */
export const exactStats = { orient3d: 0, orient2d: 0, plane: 0 };

const dv = new DataView(new ArrayBuffer(8));
const mant: bigint[] = [];
const expo: number[] = [];
const scaled: bigint[] = [];

/** Splits finite x into mant[i] * 2^expo[i] (mant a signed integer; 0 gets exponent +Infinity). */
function decompose(x: number, i: number): void {
  if (x === 0) {
    mant[i] = 0n;
    expo[i] = Infinity;
    return;
  }
  dv.setFloat64(0, x);
  const hi = dv.getUint32(0);
  const lo = dv.getUint32(4);
  const e = (hi >>> 20) & 0x7ff;
  let m = (BigInt(hi & 0xfffff) << 32n) | BigInt(lo);
  let ex: number;
  if (e === 0) ex = -1074;
  else {
    m |= 1n << 52n;
    ex = e - 1075;
  }
  mant[i] = hi >>> 31 ? -m : m;
  expo[i] = ex;
}

/** Makes scaled[0..n) integers proportional (by one power of two) to values[0..n). */
function scaleAll(values: ArrayLike<number>, n: number): void {
  let emin = Infinity;
  for (let i = 0; i < n; i++) {
    decompose(values[i], i);
    if (expo[i] < emin) emin = expo[i];
  }
  for (let i = 0; i < n; i++) scaled[i] = mant[i] === 0n ? 0n : mant[i] << BigInt(expo[i] - emin);
}

function sign(b: bigint): number {
  return b > 0n ? 1 : b < 0n ? -1 : 0;
}

const buf12 = new Float64Array(12);

/** Exact sign of det[a - d; b - d; c - d] (rows), from integer-scaled coordinates. */
function orient3dExact(): number {
  exactStats.orient3d++;
  scaleAll(buf12, 12);
  const s = scaled;
  const adx = s[0] - s[9];
  const ady = s[1] - s[10];
  const adz = s[2] - s[11];
  const bdx = s[3] - s[9];
  const bdy = s[4] - s[10];
  const bdz = s[5] - s[11];
  const cdx = s[6] - s[9];
  const cdy = s[7] - s[10];
  const cdz = s[8] - s[11];
  return sign(adx * (bdy * cdz - bdz * cdy) + bdx * (cdy * adz - cdz * ady) + cdx * (ady * bdz - adz * bdy));
}

/**
 * Sign (-1, 0, 1) of det[a - d; b - d; c - d] = (a - d) . ((b - d) x (c - d)), six times the signed volume of the
 * tetrahedron abcd: 0 exactly when the four points are coplanar; swapping two points flips it.
 */
export function orient3d(
  ax: number,
  ay: number,
  az: number,
  bx: number,
  by: number,
  bz: number,
  cx: number,
  cy: number,
  cz: number,
  dx: number,
  dy: number,
  dz: number,
): number {
  const adx = ax - dx;
  const ady = ay - dy;
  const adz = az - dz;
  const bdx = bx - dx;
  const bdy = by - dy;
  const bdz = bz - dz;
  const cdx = cx - dx;
  const cdy = cy - dy;
  const cdz = cz - dz;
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
  // Two equal points make two rows of the determinant equal (or one zero): exactly 0, no big integers needed. This
  // is the common undecided case (triangles of one mesh sharing vertices).
  if (
    (ax === dx && ay === dy && az === dz) ||
    (bx === dx && by === dy && bz === dz) ||
    (cx === dx && cy === dy && cz === dz) ||
    (ax === bx && ay === by && az === bz) ||
    (ax === cx && ay === cy && az === cz) ||
    (bx === cx && by === cy && bz === cz)
  ) {
    return 0;
  }
  const b = buf12;
  b[0] = ax;
  b[1] = ay;
  b[2] = az;
  b[3] = bx;
  b[4] = by;
  b[5] = bz;
  b[6] = cx;
  b[7] = cy;
  b[8] = cz;
  b[9] = dx;
  b[10] = dy;
  b[11] = dz;
  return orient3dExact();
}

const buf6 = new Float64Array(6);

/** Sign of det[a - c; b - c] = (ax - cx)(by - cy) - (ay - cy)(bx - cx): positive when a, b, c turn counterclockwise. */
export function orient2d(ax: number, ay: number, bx: number, by: number, cx: number, cy: number): number {
  const l = (ax - cx) * (by - cy);
  const r = (ay - cy) * (bx - cx);
  const det = l - r;
  const perm = Math.abs(l) + Math.abs(r);
  if (perm > TINY && perm < Infinity) {
    const bound = ORIENT2D_BOUND * perm;
    if (det > bound) return 1;
    if (det < -bound) return -1;
  }
  if ((ax === cx && ay === cy) || (bx === cx && by === cy) || (ax === bx && ay === by)) return 0;
  exactStats.orient2d++;
  const b = buf6;
  b[0] = ax;
  b[1] = ay;
  b[2] = bx;
  b[3] = by;
  b[4] = cx;
  b[5] = cy;
  scaleAll(b, 6);
  const s = scaled;
  return sign((s[0] - s[4]) * (s[3] - s[5]) - (s[1] - s[5]) * (s[2] - s[4]));
}

const buf4 = new Float64Array(4);
const buf3 = new Float64Array(3);

/** Sign of a*x + b*y + c*z + d, exact. */
export function planeSign(a: number, b: number, c: number, d: number, x: number, y: number, z: number): number {
  const ax = a * x;
  const by = b * y;
  const cz = c * z;
  const v = ax + by + cz + d;
  const perm = Math.abs(ax) + Math.abs(by) + Math.abs(cz) + Math.abs(d);
  if (perm > TINY && perm < Infinity) {
    const bound = PLANE_BOUND * perm;
    if (v > bound) return 1;
    if (v < -bound) return -1;
  }
  return planeSignExact(a, b, c, d, x, y, z);
}

function planeSignExact(a: number, b: number, c: number, d: number, x: number, y: number, z: number): number {
  exactStats.plane++;
  // Coefficients scaled by 2^-ea, the point by 2^-ex: a*x = A*X * 2^(ea + ex) and d = D * 2^ea.
  buf3[0] = x;
  buf3[1] = y;
  buf3[2] = z;
  let ex = Infinity;
  for (let i = 0; i < 3; i++) {
    decompose(buf3[i], i);
    if (expo[i] < ex) ex = expo[i];
  }
  if (ex === Infinity) ex = 0;
  const X = mant[0] === 0n ? 0n : mant[0] << BigInt(expo[0] - ex);
  const Y = mant[1] === 0n ? 0n : mant[1] << BigInt(expo[1] - ex);
  const Z = mant[2] === 0n ? 0n : mant[2] << BigInt(expo[2] - ex);
  buf4[0] = a;
  buf4[1] = b;
  buf4[2] = c;
  buf4[3] = d;
  scaleAll(buf4, 4);
  const s = scaled[0] * X + scaled[1] * Y + scaled[2] * Z;
  const D = scaled[3];
  // Compare at the scale 2^(ea + min(ex, 0)).
  return ex >= 0 ? sign((s << BigInt(ex)) + D) : sign(s + (D << BigInt(-ex)));
}
