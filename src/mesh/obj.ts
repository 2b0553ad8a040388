/**
 * Wavefront OBJ files through three.js's OBJLoader (polygons are fan-triangulated by the loader).
 *
 * OBJLoader does not check anything: an out-of-range or unparsable index silently becomes NaN
 * positions, and short "v" lines become NaN coordinates. A line-by-line pre-scan (the same tokenizing
 * the loader does) finds those problems with their line numbers first.
 */
import type { Group, Mesh as ThreeMesh } from 'three';
import { OBJLoader } from 'three/examples/jsm/loaders/OBJLoader.js';
import type { Mesh } from '../core/types';
import { MeshFileError, describeThrown } from './errors';
import { checkMesh, mergeGeometryParts } from './geometry';
import { withQuietConsole } from './quiet';
import { firstNonTextByte } from './sniff';

interface ObjScan {
  triangles: number;
  vertices: number;
}

function scanObj(fileName: string, text: string): ObjScan {
  const lines = text.split('\n');
  let vertices = 0;
  let faces = 0;
  let triangles = 0;
  for (let i = 0; i < lines.length; i++) {
    const lineNo = i + 1;
    let line = lines[i];
    // OBJLoader joins backslash-continued lines; do the same, reporting the first physical line.
    while (line.endsWith('\\') && i + 1 < lines.length) line = line.slice(0, -1) + lines[++i];
    line = line.trim();
    if (line.length === 0 || line.charCodeAt(0) === 0x23 /* # */) continue;
    const c = line.charCodeAt(0);
    if (c !== 0x76 /* v */ && c !== 0x66 /* f */) continue;
    const words = line.split(/\s+/);
    if (words[0] === 'v') {
      if (words.length < 4) {
        throw new MeshFileError(
          fileName,
          'syntax',
          `vertex ${vertices} has ${words.length - 1} coordinates (needs x y z)`,
          {
            line: lineNo,
          },
        );
      }
      for (let k = 1; k <= 3; k++) {
        const x = parseFloat(words[k]);
        if (!Number.isFinite(x) || !Number.isFinite(Math.fround(x))) {
          throw new MeshFileError(
            fileName,
            'non-finite',
            `vertex ${vertices} has a non-finite coordinate "${words[k].slice(0, 24)}" (NaN, infinite, or beyond float32 range)`,
            { line: lineNo },
          );
        }
      }
      vertices++;
    } else if (words[0] === 'f') {
      const n = words.length - 1;
      if (n < 3) {
        throw new MeshFileError(
          fileName,
          'unsupported-polygon',
          `face ${faces} has ${n} vertices (a face needs at least 3)`,
          {
            line: lineNo,
          },
        );
      }
      for (let k = 1; k <= n; k++) {
        const ref = words[k].split('/')[0];
        const v = /^[-+]?\d+$/.test(ref) ? parseInt(ref, 10) : NaN;
        if (Number.isNaN(v)) {
          throw new MeshFileError(
            fileName,
            'syntax',
            `face ${faces}: "${words[k].slice(0, 24)}" is not a vertex index`,
            {
              line: lineNo,
            },
          );
        }
        // OBJ indices are 1-based; negative ones count back from the latest vertex.
        if (v === 0 || v > vertices || v < -vertices) {
          throw new MeshFileError(
            fileName,
            'index-out-of-range',
            `face ${faces} references vertex ${v}, but only ${vertices} vertices are defined before this line`,
            { line: lineNo },
          );
        }
      }
      faces++;
      triangles += n - 2;
    }
  }
  return { triangles, vertices };
}

export function parseObj(fileName: string, bytes: Uint8Array): Mesh {
  const garbage = firstNonTextByte(bytes);
  if (garbage >= 0) {
    throw new MeshFileError(
      fileName,
      'binary-garbage',
      `binary byte 0x${bytes[garbage].toString(16)} in an OBJ text file`,
      {
        byteOffset: garbage,
      },
    );
  }
  const text = new TextDecoder().decode(bytes);
  const scan = scanObj(fileName, text);
  if (scan.triangles === 0) throw new MeshFileError(fileName, 'no-triangles', 'the OBJ file has no faces ("f" lines)');
  let group: Group;
  try {
    group = withQuietConsole(() => new OBJLoader().parse(text)).value;
  } catch (e) {
    throw new MeshFileError(fileName, 'loader-error', `OBJLoader failed: ${describeThrown(e)}`, { cause: e });
  }
  const parts = [];
  for (const child of group.children) {
    const m = child as ThreeMesh;
    if (m.isMesh) parts.push({ geometry: m.geometry, matrix: null });
  }
  const mesh =
    parts.length > 0 ? mergeGeometryParts(fileName, parts) : { positions: new Float32Array(0), indices: null };
  const got = mesh.positions.length / 9;
  if (got !== scan.triangles) {
    throw new MeshFileError(
      fileName,
      'unsupported',
      `OBJLoader produced ${got} triangles where the file has ${scan.triangles} (faces mixed with "l"/"p" elements in one object are not supported)`,
    );
  }
  return checkMesh(fileName, mesh);
}
