/**
 * The recorded ray's step events as the instancing simulation sends them (one Float64Array, EVENT_FLOATS numbers per
 * event, transferred) and its page module reads them. Level 0 = the TLAS (or the walk between instances), 1 = inside
 * the entered instance's BLAS (node ids and triangles of that mesh, object space).
 *   box      a = node, b = parent, c = hit, x = entry t          order  a = node, b = first child, c = second
 *   push/pop a = node, b = stack depth                            prune  a = node, b = reason (0 missed, 1 beyond the
 *   node     a = node, b = stack depth                                   closest hit), c = instances / triangles skipped
 *   leaf     a = node, b = first, c = count                       triangle  a = node, b = prim, c = hit, x = t
 *   best     a = prim, x = t (closer hit inside this instance)   blasDone  a = prim, b = hit, x = t, y, z = box and
 *                                                                          triangle tests of this BLAS walk
 *   enter    a = instance, b = BLAS, c = index of its transform (12 f64) in the ray's transform list, x y z = the
 *            object-space ray origin
 *   leave    a = instance, b = 1 when it gave the new closest hit, c = its prim, x = t
 *   done     a = instance, b = prim, c = hit, x = t, y = box tests, z = triangle tests, w = instances entered (totals)
 */
/** Floats per recorded step event: kind, level (0 TLAS, 1 BLAS), a, b, c, x, y, z, w. */
export const EVENT_FLOATS = 9;
/** Step event kinds (fields above). */
export const EV = {
  box: 0,
  order: 1,
  push: 2,
  pop: 3,
  prune: 4,
  node: 5,
  leaf: 6,
  triangle: 7,
  best: 8,
  blasDone: 9,
  enter: 10,
  leave: 11,
  done: 12,
} as const;
