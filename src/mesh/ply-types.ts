/**
 * PLY scalar types: their byte sizes and how to read one from binary data. Shared by the PLY checker in
 * ply.ts and the benchmarks' fast PLY reader (bench/meshes.ts).
 */

export const PLY_TYPE_SIZES: Readonly<Record<string, number>> = {
  char: 1,
  uchar: 1,
  int8: 1,
  uint8: 1,
  short: 2,
  ushort: 2,
  int16: 2,
  uint16: 2,
  int: 4,
  uint: 4,
  int32: 4,
  uint32: 4,
  float: 4,
  float32: 4,
  double: 8,
  float64: 8,
};

/** Reads one scalar of PLY type `type` (a key of PLY_TYPE_SIZES) at byte `at`. */
export function readPlyScalar(view: DataView, at: number, type: string, little: boolean): number {
  switch (PLY_TYPE_SIZES[type]) {
    case 1:
      return type === 'char' || type === 'int8' ? view.getInt8(at) : view.getUint8(at);
    case 2:
      return type === 'short' || type === 'int16' ? view.getInt16(at, little) : view.getUint16(at, little);
    case 4:
      if (type === 'float' || type === 'float32') return view.getFloat32(at, little);
      return type === 'int' || type === 'int32' ? view.getInt32(at, little) : view.getUint32(at, little);
    default:
      return view.getFloat64(at, little);
  }
}
