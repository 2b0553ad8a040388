/**
 * The `bvhlab` command line (run through bin/bvhlab.mjs): stats, trace and bench over mesh files
 * or builtin meshes. Errors print one line to stderr and set a non-zero exit code (2 for usage).
 */
import { MeshFileError } from '../mesh/errors';
import { type Output, processOutput } from './common';
import { CliError } from './errors';
import { BUILTIN_IDS } from './load';
import {
  BENCH_USAGE,
  COLLIDE_USAGE,
  COMPARE_USAGE,
  CULL_USAGE,
  RANGE_USAGE,
  NEAREST_USAGE,
  STATS_USAGE,
  TRACE_USAGE,
} from './usage';

const HELP = `bvhlab: build and query bounding volume hierarchies over triangle meshes

usage:
  ${STATS_USAGE}
  ${TRACE_USAGE}
  ${BENCH_USAGE}
  ${COMPARE_USAGE}
  ${COLLIDE_USAGE}
  ${NEAREST_USAGE}
  ${CULL_USAGE}
  ${RANGE_USAGE}

MESH is a .ply, .obj, .stl, .glb or .gltf file (optionally gzipped) or a builtin mesh:
  ${BUILTIN_IDS.join(', ')}
A scene of instances is a .json file accepted wherever MESH is (stats, trace):
  { "instances": [ { "mesh": "rock.ply", "transform": [m00,m01,m02,m03, m10,...,m23] }, ... ] }
  mesh paths are relative to the JSON file (or builtin ids); the transform is a row-major 3x4 object-to-world
  matrix. stats reports the TLAS and each BLAS; trace reports { t, prim, instance } per hit (t in world space,
  prim the triangle within that instance's mesh). --strategy/--bins apply to both levels, --leaf to the BLASes.
RAYS.json is [[ox,oy,oz,dx,dy,dz], ...]; t is in units of the given direction.
T.json is B's placement in A's space, a row-major 3x4 matrix [[a,b,c,tx],[d,e,f,ty],[g,h,i,tz]]; collide prints
every intersecting triangle pair [i, j] (i in A, j in B), sorted; touching counts, the test is exact.
P.json is [[x,y,z], ...]: nearest prints each point's distance, triangle and closest point.
F.json is six planes [[a,b,c,d], ...], inside where a*x+b*y+c*z+d >= 0: cull prints the triangles whose boxes
are not wholly outside any plane (conservative: never omits a triangle that meets the frustum).
range prints, for each point of P.json, every triangle within distance R of it (closed: at R counts), sorted.
--json prints only JSON on stdout (progress goes to stderr).`;

type Command = (argv: string[], io: Output) => Promise<void>;

/** Commands load on demand: `stats` does not pay for loading three-mesh-bvh. */
const COMMANDS: Record<string, () => Promise<Command>> = {
  stats: async () => (await import('./stats')).statsCommand,
  trace: async () => (await import('./trace')).traceCommand,
  bench: async () => (await import('./bench')).benchCommand,
  compare: async () => (await import('./compare')).compareCommand,
  collide: async () => (await import('./proximity')).collideCommand,
  nearest: async () => (await import('./proximity')).nearestCommand,
  cull: async () => (await import('./proximity')).cullCommand,
  range: async () => (await import('./proximity')).rangeCommand,
};

/** Runs the CLI; returns the exit code. */
export async function main(argv: string[], io: Output = processOutput): Promise<number> {
  const [command, ...rest] = argv;
  if (command === undefined || command === '--help' || command === '-h' || command === 'help') {
    io.out(HELP);
    return command === undefined ? 2 : 0;
  }
  const load = Object.prototype.hasOwnProperty.call(COMMANDS, command) ? COMMANDS[command] : undefined;
  if (!load) {
    io.err(
      `bvhlab: unknown command "${command}" (expected stats, trace, bench, compare, collide, nearest, cull or range; see bvhlab --help)`,
    );
    return 2;
  }
  if (rest.includes('--help') || rest.includes('-h')) {
    io.out(HELP);
    return 0;
  }
  try {
    const run = await load();
    await run(rest, io);
    return 0;
  } catch (e) {
    if (e instanceof CliError || e instanceof MeshFileError) {
      // One line: the first line of the message (usage text follows on the next lines, for humans).
      const [first, ...more] = e.message.split('\n');
      io.err(`bvhlab ${command}: ${first}`);
      for (const line of more) io.err(line);
      return e instanceof CliError ? e.exitCode : 1;
    }
    const message = e instanceof Error ? e.message : String(e);
    io.err(`bvhlab ${command}: internal error: ${message.replace(/\s+/g, ' ')}`);
    return 1;
  }
}
