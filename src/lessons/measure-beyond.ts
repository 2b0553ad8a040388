/**
 * The "beyond rays" lesson's measurements (lessons worker), with the core's proximity queries on the step's mesh:
 *  - broad phase: the mesh against a copy of itself, turned and pushed half-way into it: box pairs and triangle
 *    pairs tested by the two-tree descent, against the n x m triangle pairs of brute force;
 *  - frustum culling: a camera frustum that sees part of the mesh: node boxes classified and triangles tested, against
 *    every triangle, and the visible count checked against brute force;
 *  - nearest point: seeded query points around the mesh: boxes and triangles tested per query, against every
 *    triangle, and the answers checked against brute force.
 */
import { bruteForceCull, bruteForceNearest, collide, frustumCull, nearestPoint } from '../core';
import type { BVH, Mesh } from '../core/types';
import type { Facts } from './facts';
import { sampleRays } from './measure';

const NEAREST_POINTS = 100;

export function beyondFacts(bvh: BVH, mesh: Mesh, f: Facts): void {
  const n = bvh.triangleCount;
  if (n === 0) return;
  const r = bvh.f32;
  const c = [0.5 * (r[0] + r[3]), 0.5 * (r[1] + r[4]), 0.5 * (r[2] + r[5])];
  const size = Math.max(r[3] - r[0], r[4] - r[1], r[5] - r[2]);
  // Broad phase: B = A turned 90 degrees about y (about A's centre) and pushed 40% of its size along x.
  const tx = c[0] + 0.4 * size;
  // Row-major 3x4, a rotation about y through the centre: x' = z - cz + tx, y' = y, z' = -(x - cx) + cz.
  const xf = [0, 0, 1, tx - c[2], 0, 1, 0, 0, -1, 0, 0, c[0] + c[2]];
  const cc = { boxPairTests: 0, trianglePairTests: 0 };
  const pairs = collide(bvh, mesh, bvh, mesh, xf, { counters: cc });
  f.collidePairs = pairs.length / 2;
  f.collideBoxPairs = cc.boxPairTests;
  f.collideTriPairs = cc.trianglePairTests;
  f.collideBrutePairs = n * n;
  f.collideSaving = (n * n) / Math.max(1, cc.trianglePairTests + cc.boxPairTests);
  // Culling: a camera on +z, off to the side by half the size, 12-degree half angle, looking along -z.
  const cam = [c[0] + size / 2, c[1], c[2] + 1.5 * size];
  const t = Math.tan((12 * Math.PI) / 180);
  const near = 0.1 * size;
  const far = 4 * size;
  // Inside where a x + b y + c z + d >= 0.
  const planes = [
    0,
    0,
    -1,
    cam[2] - near,
    0,
    0,
    1,
    -(cam[2] - far),
    1,
    0,
    -t,
    -cam[0] + t * cam[2],
    -1,
    0,
    -t,
    cam[0] + t * cam[2],
    0,
    1,
    -t,
    -cam[1] + t * cam[2],
    0,
    -1,
    -t,
    cam[1] + t * cam[2],
  ];
  const cu = { nodesClassified: 0, trianglesTested: 0, trianglesAccepted: 0 };
  const visible = frustumCull(bvh, mesh, planes, { counters: cu });
  const brute = bruteForceCull(mesh, planes);
  f.cullVisible = visible.length;
  f.cullNodes = cu.nodesClassified;
  f.cullTriTests = cu.trianglesTested;
  f.cullAccepted = cu.trianglesAccepted;
  f.cullTests = cu.nodesClassified + cu.trianglesTested;
  f.cullAgree = visible.length === brute.length && visible.every((v, i) => v === brute[i]) ? 1 : 0;
  // Nearest point: query points a little outside the mesh, along seeded rays toward it.
  const rays = sampleRays(bvh, NEAREST_POINTS, 31);
  const hit = { prim: -1, distance: Infinity, x: 0, y: 0, z: 0 };
  const ref = { prim: -1, distance: Infinity, x: 0, y: 0, z: 0 };
  const nc = { boxTests: 0, triangleTests: 0 };
  let agree = 0;
  for (const ray of rays) {
    const px = ray.ox + 0.4 * ray.dx;
    const py = ray.oy + 0.4 * ray.dy;
    const pz = ray.oz + 0.4 * ray.dz;
    nearestPoint(bvh, mesh, px, py, pz, hit, { counters: nc });
    bruteForceNearest(mesh, px, py, pz, ref);
    if (Math.abs(hit.distance - ref.distance) <= 1e-9 * Math.max(1, ref.distance)) agree++;
  }
  f.nearestQueries = rays.length;
  f.nearestBoxesPerQuery = nc.boxTests / rays.length;
  f.nearestTrisPerQuery = nc.triangleTests / rays.length;
  f.nearestAgree = agree;
}
