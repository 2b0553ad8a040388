/**
 * Benchmark of the proximity queries against three-mesh-bvh on the same meshes, in one process, side by side:
 *   - collision, all pairs: our collide() (TS core and WASM) vs three-mesh-bvh's bvhcast with an intersectsTriangles
 *     callback that tests each candidate pair (triangle1.intersectsTriangle(triangle2)) and never stops;
 *   - collision, any pair: collide(..., { first: true }) vs intersectsGeometry (both stop at the first pair);
 *   - nearest point: nearestPoint() per point (TS) and one WASM batch vs closestPointToPoint per point;
 *   - range: trianglesWithin() per point (TS) and WasmProximity.range per point vs a three-mesh-bvh shapecast (boxes
 *     kept when they meet the sphere, each triangle's closest point compared with the radius), points on the mesh
 *     (centroids of seeded triangles), radius 2% of the mesh size; every contender counts the triangles it finds.
 * Mesh B is the same mesh rotated 0.5 rad about y and moved a fifth of its size along x, so the two overlap partly.
 * Each round runs every contender once (interleaved, so drift in the machine's load hits all alike); the first
 * round's times are the cold figures (first call in this process: JIT warm-up, WASM layout); the table reports
 * the median of the warm rounds with the spread (min..max) and the ratio three-mesh-bvh / ours of the medians,
 * with the spread of the per-round ratios. Not a test: `npx tsx bench/queries.ts [mesh ...] [--rounds N]`.
 */
import { BufferGeometry, Matrix4, Sphere, Vector3 } from 'three';
import { INTERSECTED, MeshBVH, NOT_INTERSECTED, SAH } from 'three-mesh-bvh';
import { buildBVH, collide, nearestPoint, trianglesWithin, type NearestHit } from '../src/core/index';
import type { Mesh } from '../src/core/types';
import { meshGeometry } from '../src/cli/three-bvh';
import { WasmProximity } from '../src/wasm/proximity';
import { loadNamed } from './meshes';

const args = process.argv.slice(2);
const roundsAt = args.indexOf('--rounds');
const ROUNDS = roundsAt >= 0 ? Number(args[roundsAt + 1]) : 11;
const names = args.filter((a, i) => !a.startsWith('--') && (roundsAt < 0 || i !== roundsAt + 1));
const MESHES = names.length > 0 ? names : ['bunny', 'dragon-48k'];
const POINTS = 2000;
const RANGE_POINTS = 2000;

const median = (xs: number[]): number => {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
};
const fmt = (x: number): string => (x >= 100 ? x.toFixed(0) : x >= 10 ? x.toFixed(1) : x.toFixed(2));

function time(run: () => void): number {
  const t0 = performance.now();
  run();
  return performance.now() - t0;
}

function boundsOf(mesh: Mesh): { c: number[]; size: number } {
  const p = mesh.positions;
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < p.length; i += 3)
    for (let k = 0; k < 3; k++) {
      lo[k] = Math.min(lo[k], p[i + k]);
      hi[k] = Math.max(hi[k], p[i + k]);
    }
  return { c: lo.map((l, k) => (l + hi[k]) / 2), size: Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) };
}

interface Row {
  name: string;
  cold: number[];
  warm: number[][];
}

function report(title: string, rows: Row[], baseline: number): void {
  console.log(`\n${title}`);
  console.log('  contender                 cold ms   warm median ms (min..max)   three-mesh-bvh / this (spread)');
  const base = rows[baseline];
  for (const r of rows) {
    const w = r.warm.map((x) => x[0]);
    const ratios = r.warm.map((x, i) => base.warm[i][0] / x[0]);
    const ratio =
      r === base
        ? ''
        : `${fmt(median(base.warm.map((x) => x[0])) / median(w))}x (${fmt(Math.min(...ratios))}..${fmt(Math.max(...ratios))})`;
    console.log(
      `  ${r.name.padEnd(24)} ${fmt(r.cold[0]).padStart(8)}   ${fmt(median(w)).padStart(8)} (${fmt(Math.min(...w))}..${fmt(Math.max(...w))})`.padEnd(
        70,
      ) + ratio,
    );
  }
}

async function benchMesh(name: string, wasm: WasmProximity): Promise<void> {
  const loaded = loadNamed(name);
  if ('skipped' in loaded) {
    console.log(`${name}: skipped (${loaded.skipped})`);
    return;
  }
  const mesh = loaded.mesh;
  const n = mesh.indices ? mesh.indices.length / 3 : mesh.positions.length / 9;
  const { c, size } = boundsOf(mesh);
  // B in A's space: rotate 0.5 rad about y around the centre, then move size/5 along x.
  const cs = Math.cos(0.5);
  const sn = Math.sin(0.5);
  const tx = c[0] - (cs * c[0] + sn * c[2]) + size / 5;
  const tz = c[2] - (-sn * c[0] + cs * c[2]);
  const T = [cs, 0, sn, tx, 0, 1, 0, 0, -sn, 0, cs, tz];
  const m4 = new Matrix4().set(T[0], T[1], T[2], T[3], T[4], T[5], T[6], T[7], T[8], T[9], T[10], T[11], 0, 0, 0, 1);

  const ours = buildBVH(mesh, { strategy: 'sah-binned', maxLeafSize: 4 });
  const geomA = meshGeometry(mesh);
  const geomB = meshGeometry(mesh);
  const threeA = new MeshBVH(geomA, { strategy: SAH, targetLeafSize: 4 });
  const threeB = new MeshBVH(geomB, { strategy: SAH, targetLeafSize: 4 });
  (geomB as BufferGeometry & { boundsTree?: MeshBVH }).boundsTree = threeB;

  // Query points: a seeded cloud in the mesh's box grown by half its size.
  let s = 12345;
  const rnd = (): number => ((s = (s * 1103515245 + 12345) >>> 0) / 2 ** 32 - 0.5) * 2 * size;
  const points = new Float64Array(3 * POINTS);
  for (let i = 0; i < POINTS; i++) for (let k = 0; k < 3; k++) points[3 * i + k] = c[k] + rnd();
  const out = new Float64Array(5 * POINTS);
  // Range queries: points on the surface (centroids of seeded triangles), so every query finds something.
  const ix = mesh.indices;
  const centre = new Float64Array(3 * RANGE_POINTS);
  for (let i = 0; i < RANGE_POINTS; i++) {
    const t = Math.floor((((s = (s * 1103515245 + 12345) >>> 0) / 2 ** 32) * n) % n);
    for (let k = 0; k < 3; k++) {
      let sum = 0;
      for (let c = 0; c < 3; c++) sum += mesh.positions[3 * (ix ? ix[3 * t + c] : 3 * t + c) + k];
      centre[3 * i + k] = sum / 3;
    }
  }
  const radius = 0.02 * size;
  const sphere = new Sphere(new Vector3(), radius);
  const closest = new Vector3();
  let foundTs = 0;
  let foundWasm = 0;
  let foundThree = 0;
  const hit: NearestHit = { prim: -1, distance: 0, x: 0, y: 0, z: 0 };
  const v = new Vector3();
  const target = { point: new Vector3(), distance: 0, faceIndex: 0 };

  let pairsTs = 0;
  let pairsWasm = 0;
  let pairsThree = 0;
  let anyTs = false;
  let anyThree = false;
  const contenders: { group: string; name: string; run: () => void }[] = [
    { group: 'all', name: 'ours TS', run: () => (pairsTs = collide(ours, mesh, ours, mesh, T).length / 2) },
    { group: 'all', name: 'ours WASM', run: () => (pairsWasm = wasm.collide(ours, mesh, ours, mesh, T).length / 2) },
    {
      group: 'all',
      name: 'three-mesh-bvh bvhcast',
      run: () => {
        let k = 0;
        threeA.bvhcast(threeB, m4, {
          intersectsTriangles: (t1, t2) => {
            if (t1.intersectsTriangle(t2)) k++;
            return false;
          },
        });
        pairsThree = k;
      },
    },
    {
      group: 'any',
      name: 'ours TS',
      run: () => (anyTs = collide(ours, mesh, ours, mesh, T, { first: true }).length > 0),
    },
    { group: 'any', name: 'ours WASM', run: () => void wasm.collide(ours, mesh, ours, mesh, T, { first: true }) },
    {
      group: 'any',
      name: 'three-mesh-bvh intersectsGeometry',
      run: () => (anyThree = threeA.intersectsGeometry(geomB, m4)),
    },
    {
      group: 'near',
      name: 'ours TS',
      run: () => {
        for (let i = 0; i < POINTS; i++)
          nearestPoint(ours, mesh, points[3 * i], points[3 * i + 1], points[3 * i + 2], hit);
      },
    },
    { group: 'near', name: 'ours WASM (batch)', run: () => wasm.nearest(ours, mesh, points, out) },
    {
      group: 'near',
      name: 'three-mesh-bvh closestPointToPoint',
      run: () => {
        for (let i = 0; i < POINTS; i++)
          threeA.closestPointToPoint(v.set(points[3 * i], points[3 * i + 1], points[3 * i + 2]), target);
      },
    },
    {
      group: 'range',
      name: 'ours TS',
      run: () => {
        foundTs = 0;
        for (let i = 0; i < RANGE_POINTS; i++)
          foundTs += trianglesWithin(ours, mesh, centre[3 * i], centre[3 * i + 1], centre[3 * i + 2], radius).length;
      },
    },
    {
      group: 'range',
      name: 'ours WASM',
      run: () => {
        foundWasm = 0;
        for (let i = 0; i < RANGE_POINTS; i++)
          foundWasm += wasm.range(ours, mesh, centre[3 * i], centre[3 * i + 1], centre[3 * i + 2], radius).length;
      },
    },
    {
      group: 'range',
      name: 'three-mesh-bvh shapecast',
      run: () => {
        foundThree = 0;
        const r2 = radius * radius;
        for (let i = 0; i < RANGE_POINTS; i++) {
          sphere.center.set(centre[3 * i], centre[3 * i + 1], centre[3 * i + 2]);
          threeA.shapecast({
            intersectsBounds: (box) => (sphere.intersectsBox(box) ? INTERSECTED : NOT_INTERSECTED),
            intersectsTriangle: (tri) => {
              tri.closestPointToPoint(sphere.center, closest);
              if (closest.distanceToSquared(sphere.center) <= r2) foundThree++;
              return false;
            },
          });
        }
      },
    },
  ];
  const rows: Row[] = contenders.map((k) => ({ name: k.name, cold: [], warm: [] }));
  for (let r = 0; r < ROUNDS + 1; r++) {
    contenders.forEach((k, i) => {
      const ms = time(k.run);
      if (r === 0) rows[i].cold.push(ms);
      else rows[i].warm.push([ms]);
    });
  }
  // Same answers? Nearest distances against three-mesh-bvh (f32 arithmetic there: compare loosely, count misfits).
  wasm.nearest(ours, mesh, points, out);
  let worse = 0;
  for (let i = 0; i < POINTS; i++) {
    threeA.closestPointToPoint(v.set(points[3 * i], points[3 * i + 1], points[3 * i + 2]), target);
    if (Math.abs(target.distance - out[5 * i + 1]) > 1e-5 * size) worse++;
  }
  console.log(`\n== ${name}: ${n} triangles; ${ROUNDS} warm rounds; B = A rotated 0.5 rad and moved ${fmt(size / 5)}`);
  console.log(
    `   intersecting pairs: ours ${pairsTs} (WASM ${pairsWasm}, ${wasm.lastUndecided} decided by the exact test), three-mesh-bvh ${pairsThree}; any: ours ${anyTs}, three ${anyThree}; nearest distances differing by > 1e-5 size: ${worse} of ${POINTS}`,
  );
  report(`collision, all pairs (A vs B) ${name}`, rows.slice(0, 3), 2);
  report(`collision, first pair ${name}`, rows.slice(3, 6), 2);
  report(`nearest point, ${POINTS} points ${name}`, rows.slice(6, 9), 2);
  console.log(
    `   range: triangles found within ${radius.toPrecision(3)} of ${RANGE_POINTS} points on the mesh: ours TS ${foundTs}, WASM ${foundWasm}, three-mesh-bvh ${foundThree} (f32 arithmetic there: a triangle at the radius may fall either side)`,
  );
  report(`range (triangles within 2% of the size), ${RANGE_POINTS} points ${name}`, rows.slice(9, 12), 2);
}

const wasm = await WasmProximity.create();
for (const name of MESHES) await benchMesh(name, wasm);
