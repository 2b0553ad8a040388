// Lane-wise f32 min/max with Math.min/Math.max's signed-zero rule (-0 below +0) for NaN-free inputs, in three
// instructions each: V8 lowers f32x4.min/max (which also propagate NaN) to a much longer sequence on x86, while
// pmin/pmax are one minps/maxps. pmin(a, b) and pmin(b, a) differ only when a and b are zeros of opposite sign;
// OR of the two then gives -0, AND of the two pmax gives +0. Callers guarantee finite values (validated meshes).

export function minSignedZero(a: v128, b: v128): v128 {
  return v128.or(f32x4.pmin(a, b), f32x4.pmin(b, a));
}

export function maxSignedZero(a: v128, b: v128): v128 {
  return v128.and(f32x4.pmax(a, b), f32x4.pmax(b, a));
}
