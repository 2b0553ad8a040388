/**
 * STL files (binary and ASCII) through three.js's STLLoader.
 *
 * Binary STL is an 80-byte header, a u32 triangle count n and n 50-byte records, so a file must be
 * exactly 84 + 50 n bytes; STLLoader would throw a RangeError on a short file, so we check the size
 * first. ASCII STL is checked line by line (facet / outer loop / 3 vertices / endloop / endfacet)
 * because STLLoader skips malformed facets with only a console message.
 */
import type { BufferGeometry } from 'three';
import { STLLoader } from 'three/examples/jsm/loaders/STLLoader.js';
import type { Mesh } from '../core/types';
import { MeshFileError, describeThrown } from './errors';
import { checkMesh, mergeGeometryParts } from './geometry';
import { withQuietConsole } from './quiet';
import { firstNonTextByte, isExactBinaryStl } from './sniff';

const HEADER_BYTES = 84;
const RECORD_BYTES = 50;
/** The number syntax STLLoader's vertex pattern accepts. */
const FLOAT_PATTERN = /^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$/;

function leadingSpace(bytes: Uint8Array): number {
  let s = 0;
  while (s < bytes.length && (bytes[s] === 0x20 || bytes[s] === 0x09 || bytes[s] === 0x0a || bytes[s] === 0x0d)) s++;
  return s;
}

/** ASCII STL when it starts with "solid" and its beginning is text; binary otherwise (or when sized exactly). */
function looksAscii(bytes: Uint8Array): boolean {
  if (isExactBinaryStl(bytes)) return false;
  const s = leadingSpace(bytes);
  const solid = 'solid';
  for (let k = 0; k < solid.length; k++) if (bytes[s + k] !== solid.charCodeAt(k)) return false;
  return firstNonTextByte(bytes, s, Math.min(bytes.length, s + 1024)) < 0;
}

function toArrayBuffer(bytes: Uint8Array): ArrayBuffer {
  return (
    bytes.byteOffset === 0 && bytes.byteLength === bytes.buffer.byteLength ? bytes.buffer : bytes.slice().buffer
  ) as ArrayBuffer;
}

function runLoader(fileName: string, data: ArrayBuffer): { geometry: BufferGeometry; messages: string[] } {
  try {
    const { value, messages } = withQuietConsole(() => new STLLoader().parse(data));
    return { geometry: value, messages };
  } catch (e) {
    throw new MeshFileError(fileName, 'loader-error', `STLLoader failed: ${describeThrown(e)}`, { cause: e });
  }
}

function parseBinaryStl(fileName: string, bytes: Uint8Array): Mesh {
  if (bytes.length < HEADER_BYTES) {
    throw new MeshFileError(
      fileName,
      'truncated',
      `truncated binary STL: a binary STL needs at least ${HEADER_BYTES} bytes (80-byte header + triangle count), the file has ${bytes.length}`,
    );
  }
  const n = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength).getUint32(80, true);
  const expected = HEADER_BYTES + RECORD_BYTES * n;
  if (bytes.length < expected) {
    throw new MeshFileError(
      fileName,
      'truncated',
      `truncated binary STL: header says ${n} triangles, so expected 84 + 50*${n} = ${expected} bytes, but the file has ${bytes.length}`,
      { byteOffset: bytes.length },
    );
  }
  if (n === 0) throw new MeshFileError(fileName, 'no-triangles', 'binary STL header says 0 triangles');
  // Trailing bytes after the last record are ignored; the loader is given exactly the records.
  const { geometry } = runLoader(fileName, toArrayBuffer(bytes.subarray(0, expected)));
  const mesh = mergeGeometryParts(fileName, [{ geometry, matrix: null }]);
  return checkMesh(fileName, mesh, {
    vertexByteOffset: (v) => HEADER_BYTES + RECORD_BYTES * ((v / 3) | 0) + 12 + 12 * (v % 3),
  });
}

/** Checks the structure of an ASCII STL; returns the triangle count and each triangle's line. */
function scanAsciiStl(fileName: string, text: string): { triangles: number; facetLines: number[] } {
  const lines = text.split(/\r\n|\r|\n/);
  const facetLines: number[] = [];
  // state: 0 outside solid, 1 in solid, 2 after facet normal, 3 in outer loop, 4 after endloop
  let state = 0;
  let vertsInLoop = 0;
  let solidLine = 0;
  for (let i = 0; i < lines.length; i++) {
    const words = lines[i].trim().split(/\s+/);
    // Keywords are case-sensitive, as STLLoader's patterns are.
    const w = words[0];
    if (w === '') continue;
    const lineNo = i + 1;
    const expect = (what: string) =>
      new MeshFileError(fileName, 'syntax', `expected ${what} in ASCII STL, found "${lines[i].trim().slice(0, 40)}"`, {
        line: lineNo,
      });
    const numbers = (from: number, what: string) => {
      if (words.length < from + 3)
        throw new MeshFileError(fileName, 'syntax', `${what} needs 3 numbers`, { line: lineNo });
      for (let k = from; k < from + 3; k++) {
        const word = words[k];
        const x = FLOAT_PATTERN.test(word) ? Number(word) : NaN;
        if (!Number.isFinite(x) || !Number.isFinite(Math.fround(x))) {
          throw new MeshFileError(
            fileName,
            FLOAT_PATTERN.test(word) || /^[-+]?(nan|inf)/i.test(word) ? 'non-finite' : 'syntax',
            `${what} has a bad coordinate "${words[k].slice(0, 24)}" (not a finite float32 number)`,
            { line: lineNo },
          );
        }
      }
    };
    switch (state) {
      case 0:
        if (w !== 'solid') throw expect('"solid"');
        solidLine = lineNo;
        state = 1;
        break;
      case 1:
        if (w === 'endsolid') state = 0;
        else if (w === 'facet' && words[1] === 'normal') {
          numbers(2, `facet ${facetLines.length} normal`);
          facetLines.push(lineNo);
          state = 2;
        } else throw expect('"facet normal" or "endsolid"');
        break;
      case 2:
        if (w !== 'outer' || words[1] !== 'loop') throw expect('"outer loop"');
        vertsInLoop = 0;
        state = 3;
        break;
      case 3:
        if (w === 'vertex') {
          if (vertsInLoop === 3) {
            throw new MeshFileError(
              fileName,
              'unsupported-polygon',
              `facet ${facetLines.length - 1} has more than 3 vertices`,
              {
                line: lineNo,
              },
            );
          }
          numbers(1, `facet ${facetLines.length - 1} vertex ${vertsInLoop}`);
          vertsInLoop++;
        } else if (w === 'endloop') {
          if (vertsInLoop !== 3) {
            throw new MeshFileError(
              fileName,
              'unsupported-polygon',
              `facet ${facetLines.length - 1} has ${vertsInLoop} vertices (needs 3)`,
              {
                line: lineNo,
              },
            );
          }
          state = 4;
        } else throw expect('"vertex" or "endloop"');
        break;
      case 4:
        if (w !== 'endfacet') throw expect('"endfacet"');
        state = 1;
        break;
    }
  }
  if (state !== 0) {
    throw new MeshFileError(
      fileName,
      'truncated',
      `ASCII STL ends inside the solid started on line ${solidLine} (no "endsolid")`,
      {
        line: lines.length,
      },
    );
  }
  return { triangles: facetLines.length, facetLines };
}

function parseAsciiStl(fileName: string, bytes: Uint8Array): Mesh {
  const garbage = firstNonTextByte(bytes);
  if (garbage >= 0) {
    throw new MeshFileError(
      fileName,
      'binary-garbage',
      `binary byte 0x${bytes[garbage].toString(16)} in an ASCII STL file`,
      {
        byteOffset: garbage,
      },
    );
  }
  const text = new TextDecoder().decode(bytes);
  const scan = scanAsciiStl(fileName, text);
  if (scan.triangles === 0) throw new MeshFileError(fileName, 'no-triangles', 'the ASCII STL file has no facets');
  // STLLoader looks for "solid" only within the first 5 bytes: give it the text from "solid" on.
  const { geometry } = runLoader(fileName, toArrayBuffer(bytes.subarray(leadingSpace(bytes))));
  const mesh = mergeGeometryParts(fileName, [{ geometry, matrix: null }]);
  const got = mesh.positions.length / 9;
  if (got !== scan.triangles) {
    throw new MeshFileError(
      fileName,
      'loader-error',
      `STLLoader produced ${got} triangles where the file has ${scan.triangles}`,
    );
  }
  return checkMesh(fileName, mesh, { vertexLine: (v) => scan.facetLines[(v / 3) | 0] + 2 + (v % 3) });
}

export function parseStl(fileName: string, bytes: Uint8Array): Mesh {
  return looksAscii(bytes) ? parseAsciiStl(fileName, bytes) : parseBinaryStl(fileName, bytes);
}
