/**
 * PLY files: binary little- and big-endian through three.js's PLYLoader; ASCII read here, in the same pass that
 * checks the body (PLYLoader splits the text into strings, which took about 7 s of the 9 s it took to drop the
 * 871k-triangle dragon on the page; this pass reads the same values, as PLYLoader would, in a fraction of that).
 *
 * PLYLoader is lenient: it silently drops faces that are not triangles or quads, reads past the end of
 * truncated binary data (RangeError), loops over huge list counts, and stores out-of-range indices.
 * So before calling it we check the header and walk the body once (cheap: no geometry is built),
 * which lets errors name the line (ASCII) or byte offset (binary) and the face or vertex at fault.
 */
import { PLYLoader } from 'three/examples/jsm/loaders/PLYLoader.js';
import type { Mesh } from '../core/types';
import { MeshFileError, describeThrown } from './errors';
import { checkMesh, mergeGeometryParts } from './geometry';
import { withQuietConsole } from './quiet';
import { PLY_TYPE_SIZES, readPlyScalar } from './ply-types';
import { firstNonTextByte } from './sniff';

const TYPE_SIZES = PLY_TYPE_SIZES;
const FLOAT_TYPES = new Set(['float', 'float32', 'double', 'float64']);
/** Position property names PLYLoader accepts (see its getAttributeDescriptor). */
const POSITION_NAMES = [
  ['x', 'px', 'posx'],
  ['y', 'py', 'posy'],
  ['z', 'pz', 'posz'],
];
const MAX_HEADER_BYTES = 1 << 20;

interface PlyProperty {
  name: string;
  type: string;
  list: boolean;
  countType: string;
}
interface PlyElement {
  name: string;
  count: number;
  properties: PlyProperty[];
}
export interface PlyHeader {
  format: 'ascii' | 'binary_little_endian' | 'binary_big_endian';
  elements: PlyElement[];
  /** Byte offset where the body starts. */
  bodyStart: number;
  /** Number of header lines (the body starts on line headerLines + 1). */
  headerLines: number;
  vertexCount: number;
  faceElement: PlyElement | null;
  faceListName: string;
}

/** Parses and checks the header. Throws MeshFileError (bad-header / truncated / binary-garbage / no-triangles). */
export function parsePlyHeader(fileName: string, bytes: Uint8Array): PlyHeader {
  if (!(bytes[0] === 0x70 && bytes[1] === 0x6c && bytes[2] === 0x79 && (bytes[3] === 0x0a || bytes[3] === 0x0d))) {
    throw new MeshFileError(fileName, 'bad-header', 'not a PLY file: it does not start with a "ply" line', { line: 1 });
  }
  const limit = Math.min(bytes.length, MAX_HEADER_BYTES);
  let end = -1;
  for (let i = 0; i + 10 <= limit; i++) {
    if (bytes[i] === 0x65 /* e */ && (i === 0 || bytes[i - 1] === 0x0a || bytes[i - 1] === 0x0d)) {
      let match = true;
      for (let k = 0; k < 10 && match; k++) match = bytes[i + k] === 'end_header'.charCodeAt(k);
      if (match) {
        end = i;
        break;
      }
    }
  }
  if (end < 0) {
    if (bytes.length < MAX_HEADER_BYTES) {
      throw new MeshFileError(
        fileName,
        'truncated',
        'PLY header has no end_header line (file truncated or not a PLY file)',
      );
    }
    throw new MeshFileError(
      fileName,
      'bad-header',
      `PLY header has no end_header line in the first ${MAX_HEADER_BYTES} bytes`,
    );
  }
  const garbage = firstNonTextByte(bytes, 0, end);
  if (garbage >= 0) {
    throw new MeshFileError(
      fileName,
      'binary-garbage',
      `binary byte 0x${bytes[garbage].toString(16)} inside the PLY header`,
      {
        byteOffset: garbage,
      },
    );
  }
  let bodyStart = end + 10;
  if (bytes[bodyStart] === 0x0d && bytes[bodyStart + 1] === 0x0a) bodyStart += 2;
  else if (bytes[bodyStart] === 0x0a || bytes[bodyStart] === 0x0d) bodyStart += 1;
  else if (bodyStart < bytes.length) {
    throw new MeshFileError(fileName, 'bad-header', 'end_header must be followed by a line break');
  }
  // PLYLoader finds the body as "end_header + one newline char, + 1 more if the first line ended in CRLF":
  // mixed line endings would make it read binary data off by one byte, so refuse them.
  const firstLineCrlf = bytes[3] === 0x0d && bytes[4] === 0x0a;
  if (end + 11 + (firstLineCrlf ? 1 : 0) !== bodyStart && bodyStart < bytes.length) {
    throw new MeshFileError(fileName, 'bad-header', 'mixed line endings in the PLY header (use all LF or all CRLF)');
  }

  const lines = new TextDecoder().decode(bytes.subarray(0, end)).split(/\r\n|\r|\n/);
  if (lines[0].trim() !== 'ply')
    throw new MeshFileError(fileName, 'bad-header', 'PLY files must start with "ply"', { line: 1 });
  let format: PlyHeader['format'] | null = null;
  const elements: PlyElement[] = [];
  for (let l = 1; l < lines.length; l++) {
    const words = lines[l].trim().split(/\s+/);
    const bad = (what: string) => new MeshFileError(fileName, 'bad-header', what, { line: l + 1 });
    switch (words[0]) {
      case '':
      case 'comment':
      case 'obj_info':
        break;
      case 'format':
        if (words[1] !== 'ascii' && words[1] !== 'binary_little_endian' && words[1] !== 'binary_big_endian') {
          throw bad(
            `unknown PLY format "${words[1] ?? ''}" (expected ascii, binary_little_endian or binary_big_endian)`,
          );
        }
        format = words[1];
        break;
      case 'element': {
        if (words.length !== 3 || !/^\d+$/.test(words[2])) throw bad(`malformed element line "${lines[l].trim()}"`);
        elements.push({ name: words[1], count: Number(words[2]), properties: [] });
        break;
      }
      case 'property': {
        const el = elements[elements.length - 1];
        if (!el) throw bad('property line before any element line');
        if (words[1] === 'list') {
          if (words.length !== 5 || !(words[2] in TYPE_SIZES) || !(words[3] in TYPE_SIZES)) {
            throw bad(`malformed list property "${lines[l].trim()}"`);
          }
          if (FLOAT_TYPES.has(words[2])) throw bad(`list count type must be an integer type, not ${words[2]}`);
          el.properties.push({ name: words[4], type: words[3], list: true, countType: words[2] });
        } else {
          if (words.length !== 3 || !(words[1] in TYPE_SIZES)) throw bad(`malformed property "${lines[l].trim()}"`);
          el.properties.push({ name: words[2], type: words[1], list: false, countType: '' });
        }
        break;
      }
      default:
        throw bad(`unknown PLY header line "${lines[l].trim().slice(0, 40)}"`);
    }
  }
  if (!format) throw new MeshFileError(fileName, 'bad-header', 'PLY header has no format line');
  const vertex = elements.find((e) => e.name === 'vertex');
  if (!vertex) throw new MeshFileError(fileName, 'bad-header', 'PLY header has no vertex element');
  for (const names of POSITION_NAMES) {
    const p = vertex.properties.find((q) => names.includes(q.name));
    if (!p) throw new MeshFileError(fileName, 'bad-header', `PLY vertex element has no ${names[0]} property`);
    if (p.list) throw new MeshFileError(fileName, 'bad-header', `PLY vertex property ${p.name} must not be a list`);
  }
  const face = elements.find((e) => e.name === 'face') ?? null;
  let faceListName = '';
  if (face) {
    const list =
      face.properties.find((p) => p.name === 'vertex_indices') ??
      face.properties.find((p) => p.name === 'vertex_index');
    if (!list) throw new MeshFileError(fileName, 'bad-header', 'PLY face element has no vertex_indices property');
    if (!list.list) throw new MeshFileError(fileName, 'bad-header', `PLY face property ${list.name} must be a list`);
    faceListName = list.name;
  }
  if (!face || face.count === 0) {
    throw new MeshFileError(
      fileName,
      'no-triangles',
      'PLY file has no faces (a point cloud has no triangles to build a BVH of)',
    );
  }
  return {
    format,
    elements,
    bodyStart,
    headerLines: lines.length,
    vertexCount: vertex.count,
    faceElement: face,
    faceListName,
  };
}

function countSummary(h: PlyHeader): string {
  return `header says ${h.vertexCount} vertices and ${h.faceElement!.count} faces`;
}

function faceSizeError(
  fileName: string,
  face: number,
  n: number,
  where: { line?: number; byteOffset?: number },
): MeshFileError {
  return n < 3
    ? new MeshFileError(
        fileName,
        'unsupported-polygon',
        `face ${face} has ${n} vertices (a face needs at least 3)`,
        where,
      )
    : new MeshFileError(
        fileName,
        'unsupported-polygon',
        `face ${face} has ${n} vertices; only triangles and quads can be triangulated`,
        where,
      );
}

/** Result of walking the body: how many triangles the loader should produce, and where vertices are. */
interface BodyScan {
  triangles: number;
  /** ASCII: 1-based line of each vertex (for error messages). */
  vertexLines: Int32Array | null;
  /** Binary: byte offset of vertex 0 and the vertex stride (0 if variable). */
  vertexStart: number;
  vertexStride: number;
  /** ASCII: the mesh read during the walk (positions as PLYLoader reads them; quads split as PLYLoader does). */
  mesh: Mesh | null;
}

/**
 * Index, among the vertex properties, of the property PLYLoader reads for one position axis: the first of `names`
 * that some property has, and of the properties with that name the last one (PLYLoader keys the values by name).
 */
function positionProperty(props: PlyProperty[], names: string[]): number {
  for (const name of names) {
    let at = -1;
    for (let i = 0; i < props.length; i++) if (props[i].name === name) at = i;
    if (at >= 0) return at;
  }
  return -1;
}

/** The typed arrays PLYLoader stores integer-typed positions in, by PLY type name. */
const INT_ARRAYS: Record<string, (new (n: number) => { [i: number]: number }) | undefined> = {
  int8: Int8Array,
  char: Int8Array,
  uint8: Uint8Array,
  uchar: Uint8Array,
  int16: Int16Array,
  short: Int16Array,
  uint16: Uint16Array,
  ushort: Uint16Array,
  int32: Int32Array,
  int: Int32Array,
  uint32: Uint32Array,
  uint: Uint32Array,
};

// Exact powers of ten (up to 1e22 every one is a double), for the decimal fast path.
const POW10 = Array.from({ length: 23 }, (_, i) => Number(`1e${i}`));

/**
 * The number PLYLoader's parseFloat gives for bytes[start, end), parsed in place: a decimal with at most 15 digits
 * and a scaled exponent within 22 is one correctly rounded multiplication or division (Clinger 1990), exactly what
 * parseFloat returns; anything else (more digits, other exponents, "inf", "nan", junk) goes to parseFloat itself.
 */
function parseDecimal(bytes: Uint8Array, start: number, end: number): number {
  let i = start;
  let neg = false;
  if (bytes[i] === 0x2d || bytes[i] === 0x2b) {
    neg = bytes[i] === 0x2d;
    i++;
  }
  let mant = 0;
  let digits = 0;
  let scale = 0;
  let any = false;
  for (; i < end; i++) {
    const d = bytes[i] - 0x30;
    if (d < 0 || d > 9) break;
    any = true;
    if (mant !== 0 || d !== 0) digits++;
    mant = mant * 10 + d;
  }
  if (i < end && bytes[i] === 0x2e) {
    for (i++; i < end; i++) {
      const d = bytes[i] - 0x30;
      if (d < 0 || d > 9) break;
      any = true;
      if (mant !== 0 || d !== 0) digits++;
      mant = mant * 10 + d;
      scale--;
    }
  }
  if (any && i < end && (bytes[i] === 0x65 || bytes[i] === 0x45)) {
    let j = i + 1;
    let eneg = false;
    if (bytes[j] === 0x2d || bytes[j] === 0x2b) {
      eneg = bytes[j] === 0x2d;
      j++;
    }
    let e = 0;
    let ed = 0;
    for (; j < end && ed < 6; j++, ed++) {
      const d = bytes[j] - 0x30;
      if (d < 0 || d > 9) break;
      e = e * 10 + d;
    }
    if (ed > 0 && ed < 6) {
      scale += eneg ? -e : e;
      i = j;
    }
  }
  if (any && i === end && digits <= 15 && scale >= -22 && scale <= 22) {
    const v = scale >= 0 ? mant * POW10[scale] : mant / POW10[-scale];
    return neg ? -v : v;
  }
  return parseFloat(new TextDecoder().decode(bytes.subarray(start, end)));
}

function isSpace(b: number): boolean {
  return b === 0x20 || b === 0x09 || b === 0x0a || b === 0x0d || b === 0x0b || b === 0x0c;
}

/** Walks an ASCII body token by token (as PLYLoader does), checking counts, list sizes and face indices. */
function scanAsciiBody(fileName: string, bytes: Uint8Array, h: PlyHeader): BodyScan {
  const garbage = firstNonTextByte(bytes, h.bodyStart);
  if (garbage >= 0) {
    throw new MeshFileError(
      fileName,
      'binary-garbage',
      `binary byte 0x${bytes[garbage].toString(16)} in an ASCII PLY body`,
      {
        byteOffset: garbage,
      },
    );
  }
  const n = bytes.length;
  let at = h.bodyStart;
  let line = h.headerLines + 1;
  let tokStart = 0;
  let tokLine = 0;
  // Advances to the next token; returns false at the end of the data.
  const next = (): boolean => {
    while (at < n && isSpace(bytes[at])) {
      if (bytes[at] === 0x0a || (bytes[at] === 0x0d && bytes[at + 1] !== 0x0a)) line++;
      at++;
    }
    if (at >= n) return false;
    tokStart = at;
    tokLine = line;
    while (at < n && !isSpace(bytes[at])) at++;
    return true;
  };
  const tokenText = () => new TextDecoder().decode(bytes.subarray(tokStart, Math.min(at, tokStart + 24)));
  // Parses the current token as a decimal integer (as PLY integer types are written), or NaN.
  const tokenInt = (): number => {
    let i = tokStart;
    let sign = 1;
    if (bytes[i] === 0x2d || bytes[i] === 0x2b) {
      if (bytes[i] === 0x2d) sign = -1;
      i++;
    }
    if (i >= at) return NaN;
    let v = 0;
    for (; i < at; i++) {
      const d = bytes[i] - 0x30;
      if (d < 0 || d > 9) return NaN;
      v = v * 10 + d;
    }
    return sign * v;
  };
  // Each value takes at least 2 bytes (a digit and a separator), so no more vertices than that can
  // exist: a header claiming billions cannot make us allocate for them.
  const vertexLines = new Int32Array(Math.min(h.vertexCount, Math.floor((n - at) / 2) + 1));
  let triangles = 0;
  // The mesh read on the way, sized by the same bound (two bytes per value at least) so a lying header cannot make
  // us allocate more than the data could hold.
  const vertexEl = h.elements.find((e) => e.name === 'vertex')!;
  const posProp = POSITION_NAMES.map((names) => positionProperty(vertexEl.properties, names));
  const posFloat = posProp.map((i) => FLOAT_TYPES.has(vertexEl.properties[i].type));
  // PLYLoader stores all three coordinates in a typed array of the x property's type (the first property with that
  // name): an integer type there truncates or wraps every coordinate. Do the same, so ASCII and binary files agree.
  const xName = vertexEl.properties[posProp[0]].name;
  const IntClass = INT_ARRAYS[vertexEl.properties.find((q) => q.name === xName)!.type];
  const conv = IntClass ? new IntClass(1) : null;
  const positions = new Float32Array(3 * vertexLines.length);
  const maxTriangles = Math.min(2 * h.faceElement!.count, Math.floor((n - at) / 4) + 1);
  const indices = new Uint32Array(3 * maxTriangles);
  const face = [0, 0, 0, 0];
  for (const el of h.elements) {
    const isVertex = el.name === 'vertex';
    const isFace = el === h.faceElement;
    for (let j = 0; j < el.count; j++) {
      for (let p = 0; p < el.properties.length; p++) {
        const prop = el.properties[p];
        if (!next()) {
          throw new MeshFileError(fileName, 'truncated', `${countSummary(h)}, but the data ends in ${el.name} ${j}`, {
            line,
          });
        }
        if (p === 0 && isVertex && j < vertexLines.length) vertexLines[j] = tokLine;
        if (isVertex && j < vertexLines.length) {
          for (let a = 0; a < 3; a++) {
            if (p !== posProp[a]) continue;
            // PLYLoader: parseFloat for float properties, parseInt for integer ones.
            let v = posFloat[a]
              ? parseDecimal(bytes, tokStart, at)
              : parseInt(new TextDecoder().decode(bytes.subarray(tokStart, at)), 10);
            if (conv !== null) {
              conv[0] = v;
              v = conv[0];
            }
            positions[3 * j + a] = v;
          }
        }
        if (!prop.list) continue;
        const count = tokenInt();
        if (!(count >= 0)) {
          throw new MeshFileError(
            fileName,
            'syntax',
            `${el.name} ${j}: list length "${tokenText()}" is not a non-negative integer`,
            {
              line: tokLine,
            },
          );
        }
        const isIndexList = isFace && prop.name === h.faceListName;
        if (isIndexList && (count < 3 || count > 4)) throw faceSizeError(fileName, j, count, { line: tokLine });
        for (let k = 0; k < count; k++) {
          if (!next()) {
            throw new MeshFileError(fileName, 'truncated', `${countSummary(h)}, but the data ends in ${el.name} ${j}`, {
              line,
            });
          }
          if (!isIndexList) continue;
          const v = tokenInt();
          if (Number.isNaN(v)) {
            throw new MeshFileError(fileName, 'syntax', `face ${j}: vertex index "${tokenText()}" is not an integer`, {
              line: tokLine,
            });
          }
          if (v < 0 || v >= h.vertexCount) {
            throw new MeshFileError(
              fileName,
              'index-out-of-range',
              `face ${j} references vertex ${v}, but there are only ${h.vertexCount} vertices (0..${h.vertexCount - 1})`,
              { line: tokLine },
            );
          }
          face[k] = v;
        }
        if (isIndexList && 3 * (triangles + count - 2) <= indices.length) {
          // PLYLoader's triangulation: (0, 1, 2), and (0, 2, 3) for a quad.
          const o = 3 * triangles;
          indices[o] = face[0];
          indices[o + 1] = face[1];
          indices[o + 2] = face[2];
          if (count === 4) {
            indices[o + 3] = face[0];
            indices[o + 4] = face[2];
            indices[o + 5] = face[3];
          }
        }
        if (isIndexList) triangles += count - 2;
      }
    }
  }
  // (The bounds above only cap allocation: a file that passed the walk has its vertices and triangles within them.)
  const mesh: Mesh = {
    positions: positions.length === 3 * h.vertexCount ? positions : positions.slice(0, 3 * h.vertexCount),
    indices: indices.length === 3 * triangles ? indices : indices.slice(0, 3 * triangles),
  };
  return { triangles, vertexLines, vertexStart: 0, vertexStride: 0, mesh };
}

/** Walks a binary body, checking that the data is long enough and that faces and indices are valid. */
function scanBinaryBody(fileName: string, bytes: Uint8Array, h: PlyHeader): BodyScan {
  const little = h.format === 'binary_little_endian';
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const n = bytes.length;
  const truncated = (el: PlyElement, j: number) =>
    new MeshFileError(
      fileName,
      'truncated',
      `truncated binary PLY: ${countSummary(h)}, but the data ends at byte ${n} (in ${el.name} ${j})`,
      {
        byteOffset: n,
      },
    );
  const readInt = (type: string, at: number): number => readPlyScalar(view, at, type, little);
  let at = h.bodyStart;
  let triangles = 0;
  let vertexStart = 0;
  let vertexStride = 0;
  for (const el of h.elements) {
    const fixed = el.properties.every((p) => !p.list);
    if (el.name === 'vertex') vertexStart = at;
    if (fixed) {
      const stride = el.properties.reduce((s, p) => s + TYPE_SIZES[p.type], 0);
      if (el.name === 'vertex') vertexStride = stride;
      if (at + stride * el.count > n) throw truncated(el, Math.floor((n - at) / Math.max(stride, 1)));
      at += stride * el.count;
      continue;
    }
    const isFace = el === h.faceElement;
    for (let j = 0; j < el.count; j++) {
      for (const prop of el.properties) {
        if (!prop.list) {
          at += TYPE_SIZES[prop.type];
          if (at > n) throw truncated(el, j);
          continue;
        }
        const countSize = TYPE_SIZES[prop.countType];
        if (at + countSize > n) throw truncated(el, j);
        const countAt = at;
        const count = readInt(prop.countType, at);
        at += countSize;
        const isIndexList = isFace && prop.name === h.faceListName;
        if (count < 0) {
          throw new MeshFileError(fileName, 'syntax', `${el.name} ${j} has a negative list length ${count}`, {
            byteOffset: countAt,
          });
        }
        if (isIndexList && (count < 3 || count > 4)) throw faceSizeError(fileName, j, count, { byteOffset: countAt });
        const itemSize = TYPE_SIZES[prop.type];
        if (at + count * itemSize > n) throw truncated(el, j);
        if (isIndexList) {
          triangles += count - 2;
          for (let k = 0; k < count; k++) {
            const v = readInt(prop.type, at + k * itemSize);
            if (!(Number.isInteger(v) && v >= 0 && v < h.vertexCount)) {
              throw new MeshFileError(
                fileName,
                'index-out-of-range',
                `face ${j} references vertex ${v}, but there are only ${h.vertexCount} vertices (0..${h.vertexCount - 1})`,
                { byteOffset: at + k * itemSize },
              );
            }
          }
        }
        at += count * itemSize;
      }
    }
  }
  return { triangles, vertexLines: null, vertexStart, vertexStride, mesh: null };
}

export function parsePly(fileName: string, bytes: Uint8Array): Mesh {
  const header = parsePlyHeader(fileName, bytes);
  const scan =
    header.format === 'ascii' ? scanAsciiBody(fileName, bytes, header) : scanBinaryBody(fileName, bytes, header);
  if (scan.mesh !== null) {
    return checkMesh(fileName, scan.mesh, { vertexLine: (v) => scan.vertexLines?.[v] });
  }
  const data =
    bytes.byteOffset === 0 && bytes.byteLength === bytes.buffer.byteLength ? bytes.buffer : bytes.slice().buffer;
  let geometry;
  try {
    geometry = withQuietConsole(() => new PLYLoader().parse(data as ArrayBuffer)).value;
  } catch (e) {
    throw new MeshFileError(fileName, 'loader-error', `PLYLoader failed: ${describeThrown(e)}`, { cause: e });
  }
  const mesh = mergeGeometryParts(fileName, [{ geometry, matrix: null }]);
  const got = mesh.indices ? mesh.indices.length / 3 : 0;
  if (got !== scan.triangles) {
    throw new MeshFileError(
      fileName,
      'loader-error',
      `PLYLoader produced ${got} triangles where the file has ${scan.triangles}`,
    );
  }
  return checkMesh(fileName, mesh, {
    vertexLine: (v) => (scan.vertexLines ? scan.vertexLines[v] : undefined),
    vertexByteOffset: (v) => (scan.vertexStride > 0 ? scan.vertexStart + v * scan.vertexStride : undefined),
  });
}
