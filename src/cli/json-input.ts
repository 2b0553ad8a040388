/**
 * Reading the JSON inputs of the proximity commands (transform, query points, frustum planes), with errors that name
 * the file and the bad entry (index and field).
 */
import { readFile } from 'node:fs/promises';
import { CliError } from './errors';

export async function readJsonFile(path: string): Promise<unknown> {
  let text: string;
  try {
    text = await readFile(path, 'utf8');
  } catch (e) {
    const code = (e as NodeJS.ErrnoException).code;
    throw new CliError(
      `${path}: ${code === 'ENOENT' ? 'no such file' : `cannot read the file (${code ?? String(e)})`}`,
    );
  }
  try {
    return JSON.parse(text);
  } catch (e) {
    throw new CliError(`${path}: invalid JSON (${(e as Error).message.replace(/\s+/g, ' ')})`);
  }
}

function finite(path: string, what: string, x: unknown): number {
  if (typeof x !== 'number' || !Number.isFinite(x))
    throw new CliError(`${path}: ${what} is not a finite number: ${JSON.stringify(x)}`);
  return x;
}

/** A 3x4 row-major matrix: [[r00, r01, r02, t0], [..], [..]] or 12 numbers flat. */
export function parseTransform(path: string, doc: unknown): Float64Array {
  const out = new Float64Array(12);
  if (Array.isArray(doc) && doc.length === 12 && doc.every((x) => !Array.isArray(x))) {
    for (let i = 0; i < 12; i++) out[i] = finite(path, `entry ${i} (row ${i >> 2}, column ${i & 3})`, doc[i]);
    return out;
  }
  if (!Array.isArray(doc) || doc.length !== 3) {
    throw new CliError(
      `${path}: expected a 3x4 row-major matrix [[a, b, c, tx], [d, e, f, ty], [g, h, i, tz]] (or 12 numbers)`,
    );
  }
  for (let r = 0; r < 3; r++) {
    const row: unknown = doc[r];
    if (!Array.isArray(row) || row.length !== 4) throw new CliError(`${path}: row ${r} must be an array of 4 numbers`);
    for (let c = 0; c < 4; c++) out[4 * r + c] = finite(path, `row ${r} column ${c}`, row[c]);
  }
  return out;
}

/** Points [[x, y, z], ...] packed 3 per point. */
export function parsePoints(path: string, doc: unknown): Float64Array {
  if (!Array.isArray(doc)) throw new CliError(`${path}: expected a JSON array of points [[x, y, z], ...]`);
  const out = new Float64Array(3 * doc.length);
  for (let i = 0; i < doc.length; i++) {
    const p: unknown = doc[i];
    if (!Array.isArray(p) || p.length !== 3)
      throw new CliError(`${path}: point ${i} must be an array of 3 numbers [x, y, z]`);
    for (let k = 0; k < 3; k++) out[3 * i + k] = finite(path, `point ${i} ${'xyz'[k]}`, p[k]);
  }
  return out;
}

/** Six planes [[a, b, c, d], ...] (inside where a x + b y + c z + d >= 0), packed 4 per plane. */
export function parsePlanes(path: string, doc: unknown): Float64Array {
  if (!Array.isArray(doc) || doc.length !== 6) {
    throw new CliError(`${path}: expected six planes [[a, b, c, d], ...] (inside where a*x + b*y + c*z + d >= 0)`);
  }
  const out = new Float64Array(24);
  for (let i = 0; i < 6; i++) {
    const p: unknown = doc[i];
    if (!Array.isArray(p) || p.length !== 4)
      throw new CliError(`${path}: plane ${i} must be an array of 4 numbers [a, b, c, d]`);
    for (let k = 0; k < 4; k++) out[4 * i + k] = finite(path, `plane ${i} ${'abcd'[k]}`, p[k]);
  }
  return out;
}
