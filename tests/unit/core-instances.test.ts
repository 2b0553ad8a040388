/**
 * The two-level BVH of the TS core (src/core/instances.ts, src/core/query/instances.ts) against an independent
 * oracle: brute force over every instance's triangles carried into world space in f64 (instance-helpers.ts), for
 * random transforms with rotations, non-uniform scales and mirrors. Also: the TLAS is a valid tree whose boxes hold
 * every transformed vertex, bad transforms are refused naming the instance, and a refit after random motion gives,
 * node for node, the boxes computed afresh from each node's triangles (topology kept).
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { buildBVH, closestHit, NODE_WORDS, refit, type Mesh, type Ray } from '../../src/core/index';
import {
  createInstanceScene,
  flattenInstances,
  InstanceError,
  setInstanceTransforms,
  type InstanceScene,
} from '../../src/core/instances';
import {
  anyHitInstances,
  closestHitInstances,
  type InstanceCounters,
  type InstanceHit,
} from '../../src/core/query/instances';
import { meshArb, STRATEGIES } from './core-helpers';
import {
  aimedRay,
  blasOf,
  freeRay,
  freshBoxes,
  makeTransform,
  nodeBoxes,
  oracleClosest,
  sceneArb,
  shapedSoup,
} from './instance-helpers';

const SEED = 2121;

const newHit = (): InstanceHit => ({ t: 0, prim: 0, instance: 0, u: 0, v: 0 });

/** Compares one answer with the oracle; returns true when the case was robust (compared exactly). */
function checkRay(scene: InstanceScene, ray: Ray): boolean {
  const want = oracleClosest(scene, ray);
  const hit = newHit();
  const got = closestHitInstances(scene, ray, hit);
  const any = anyHitInstances(scene, ray);
  if (want.ambiguous) return false;
  expect(got).toBe(want.instance >= 0);
  expect(any).toBe(got);
  if (want.instance >= 0) {
    expect([hit.instance, hit.prim]).toEqual([want.instance, want.prim]);
    expect(Math.abs(hit.t - want.t)).toBeLessThanOrEqual(1e-9 * Math.max(1, want.t));
  } else {
    expect(hit).toEqual({ t: Infinity, prim: -1, instance: -1, u: 0, v: 0 });
  }
  return true;
}

describe('instances: closest and any hit equal brute force over the transformed triangles', () => {
  it('random scenes (rotations, non-uniform scales, mirrors) and aimed / free rays', () => {
    let robust = 0;
    let total = 0;
    let hits = 0;
    let mirrored = 0;
    fc.assert(
      fc.property(
        sceneArb,
        fc.array(fc.integer({ min: 1, max: 1e9 }), { minLength: 4, maxLength: 10 }),
        (scene, seeds) => {
          for (let i = 0; i < scene.count; i++) {
            const m = scene.transforms.subarray(12 * i, 12 * i + 12);
            const det =
              m[0] * (m[5] * m[10] - m[6] * m[9]) -
              m[1] * (m[4] * m[10] - m[6] * m[8]) +
              m[2] * (m[4] * m[9] - m[5] * m[8]);
            if (det < 0) mirrored++;
          }
          for (const s of seeds) {
            const ray = s % 3 === 0 ? freeRay(s) : aimedRay(scene, s);
            total++;
            if (checkRay(scene, ray)) {
              robust++;
              if (oracleClosest(scene, ray).instance >= 0) hits++;
            }
          }
        },
      ),
      { seed: SEED, numRuns: 150 },
    );
    // The oracle must be able to judge nearly every case, and the cases must include hits and mirrored instances.
    expect(robust / total).toBeGreaterThan(0.9);
    expect(hits / total).toBeGreaterThan(0.4);
    expect(mirrored).toBeGreaterThan(50);
  });

  it('tMin and tMax clip hits in world-space distance (the object-space ray keeps the parameter)', () => {
    const scene = createInstanceScene(
      [blasOf(shapedSoup(12, 5))],
      [0, 0],
      [
        ...makeTransform([1, 0.3, -0.2, 0.5], [2, 0.5, -1.5], [3, 0, 0]),
        ...makeTransform([0.2, 1, 0, 0], [1, 1, 1], [-3, 1, 0]),
      ],
    );
    let checked = 0;
    for (let s = 1; s < 200; s++) {
      const ray = aimedRay(scene, s);
      const want = oracleClosest(scene, ray);
      if (want.ambiguous || want.instance < 0) continue;
      const hit = newHit();
      // tMax just below the hit: that triangle is no longer reachable; just above: it is still the answer.
      expect(closestHitInstances(scene, { ...ray, tMax: want.t * (1 + 1e-6) }, hit)).toBe(true);
      expect([hit.instance, hit.prim]).toEqual([want.instance, want.prim]);
      const clipped = oracleClosest(scene, { ...ray, tMax: want.t * (1 - 1e-6) });
      if (!clipped.ambiguous) {
        expect(closestHitInstances(scene, { ...ray, tMax: want.t * (1 - 1e-6) }, hit)).toBe(clipped.instance >= 0);
      }
      const beyond = oracleClosest(scene, { ...ray, tMin: want.t * (1 + 1e-6) });
      if (!beyond.ambiguous) {
        closestHitInstances(scene, { ...ray, tMin: want.t * (1 + 1e-6) }, hit);
        expect([hit.instance, hit.prim]).toEqual([beyond.instance, beyond.prim]);
      }
      checked++;
    }
    expect(checked).toBeGreaterThan(100);
  });

  it('counts TLAS and BLAS work, and entering fewer instances than brute force would', () => {
    const blas = blasOf(shapedSoup(20, 9));
    const xf: number[] = [];
    for (let i = 0; i < 200; i++)
      xf.push(...makeTransform([1, i, 0, 0], [0.3, 0.3, 0.3], [(i % 20) * 4, Math.floor(i / 20) * 4, 0]));
    const scene = createInstanceScene([blas], new Array(200).fill(0), xf);
    const c: InstanceCounters = { boxTests: 0, triangleTests: 0, nodesVisited: 0, instanceTests: 0 };
    const hit = newHit();
    const ray: Ray = { ox: 8.1, oy: 8.2, oz: 30, dx: 0.001, dy: -0.002, dz: -1, tMin: 0, tMax: Infinity };
    closestHitInstances(scene, ray, hit, { counters: c });
    expect(c.instanceTests).toBeGreaterThan(0);
    expect(c.instanceTests).toBeLessThan(20);
    expect(c.boxTests).toBeGreaterThan(c.instanceTests);
    const entered: number[] = [];
    closestHitInstances(scene, ray, hit, { onEnterInstance: (i) => entered.push(i) });
    expect(entered.length).toBe(c.instanceTests);
    if (hit.instance >= 0) expect(entered).toContain(hit.instance);
  });

  it('a scene of one identity instance answers like the plain BVH over its mesh', () => {
    fc.assert(
      fc.property(
        meshArb,
        fc.array(fc.integer({ min: 1, max: 1e9 }), { minLength: 1, maxLength: 8 }),
        (mesh, seeds) => {
          const bvh = buildBVH(mesh);
          if (bvh.nodeCount === 0) return;
          const scene = createInstanceScene([{ bvh, mesh }], [0], [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]);
          for (const s of seeds) {
            const ray = freeRay(s);
            const ray2 = { ...ray, ox: ray.ox / 4, oy: ray.oy / 4, oz: ray.oz / 4 };
            const a = newHit();
            const b = { t: 0, prim: 0, u: 0, v: 0 };
            closestHitInstances(scene, ray2, a);
            // Identity: object-space ray = world ray exactly, so the answer is the one-level query's bit for bit.
            closestHit(bvh, mesh, ray2, b);
            expect({ t: a.t, prim: a.prim, u: a.u, v: a.v }).toEqual(b);
          }
        },
      ),
      { seed: SEED + 1, numRuns: 80 },
    );
  });
});

describe('instances: bad transforms are refused naming the instance', () => {
  const blases = [blasOf(shapedSoup(4, 1))];
  const ok = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0];
  it('NaN, infinite, singular, nearly singular, wrong length, bad BLAS id', () => {
    const bad = (i: number, k: number, x: number): number[] => {
      const xf = [...ok, ...ok, ...ok];
      xf[12 * i + k] = x;
      return xf;
    };
    expect(() => createInstanceScene(blases, [0, 0, 0], bad(1, 5, NaN))).toThrow(
      /instance 1: transform entry m11 is NaN/,
    );
    expect(() => createInstanceScene(blases, [0, 0, 0], bad(2, 3, Infinity))).toThrow(
      /instance 2: transform entry m03 is infinite/,
    );
    expect(() => createInstanceScene(blases, [0, 0, 0], bad(0, 10, 0))).toThrow(/instance 0: transform is singular/);
    // Rows 0 and 1 almost parallel: determinant ~1e-15 of the row-length product.
    const nearly = [1, 0, 0, 0, 1, 1e-15, 0, 0, 0, 0, 1, 0];
    expect(() => createInstanceScene(blases, [0], nearly)).toThrow(/instance 0: transform is singular/);
    expect(() => createInstanceScene(blases, [0, 0], ok)).toThrow(/12 transform floats each/);
    expect(() => createInstanceScene(blases, [0, 1], [...ok, ...ok])).toThrow(/instance 1: BLAS id 1 is out of range/);
    try {
      createInstanceScene(blases, [0, 0, 0], bad(2, 0, NaN));
    } catch (e) {
      expect(e).toBeInstanceOf(InstanceError);
      expect((e as InstanceError).instance).toBe(2);
    }
  });

  it('a refused update leaves the scene as it was', () => {
    const scene = createInstanceScene(blases, [0, 0], [...ok, ...makeTransform([1, 0, 0, 0], [1, 1, 1], [5, 0, 0])]);
    const before = { t: scene.transforms.slice(), tlas: scene.tlas, boxes: scene.worldBoxes.slice() };
    const next = [...ok, ...ok];
    next[12 + 7] = NaN;
    expect(() => setInstanceTransforms(scene, next)).toThrow(/instance 1: transform entry m13 is NaN/);
    expect(scene.transforms).toEqual(before.t);
    expect(scene.tlas).toBe(before.tlas);
    expect(scene.worldBoxes).toEqual(before.boxes);
  });
});

describe('instances: the TLAS', () => {
  it('every transformed vertex lies in its instance box, every instance box in its TLAS leaf, each once', () => {
    fc.assert(
      fc.property(sceneArb, (scene) => {
        const flat = flattenInstances(scene);
        const { tlas, worldBoxes: wb } = scene;
        // Vertices inside their instance's world box (f64 world vertices; the box is rounded outward to f32).
        let v = 0;
        for (let i = 0; i < scene.count; i++) {
          const nt = scene.blases[scene.blasOf[i]].bvh.triangleCount;
          const m = scene.transforms;
          const mesh = scene.blases[scene.blasOf[i]].mesh;
          for (let k = 0; k < 3 * nt; k++, v++) {
            const p = mesh.positions;
            for (let r = 0; r < 3; r++) {
              const o = 12 * i + 4 * r;
              const w = m[o] * p[3 * k] + m[o + 1] * p[3 * k + 1] + m[o + 2] * p[3 * k + 2] + m[o + 3];
              const tol = 1e-12 * (1 + Math.abs(w));
              if (!(w >= wb[6 * i + r] - tol && w <= wb[6 * i + 3 + r] + tol)) {
                throw new Error(
                  `instance ${i} vertex ${k} axis ${r}: ${w} outside [${wb[6 * i + r]}, ${wb[6 * i + 3 + r]}]`,
                );
              }
            }
          }
        }
        expect(v * 3).toBe(flat.positions.length);
        const seen = new Uint8Array(scene.count);
        for (let n = 0; n < tlas.nodeCount; n++) {
          const meta = tlas.u32[n * NODE_WORDS + 7];
          if (meta < 4) continue;
          const first = tlas.u32[n * NODE_WORDS + 6];
          for (let k = first; k < first + (meta >>> 2); k++) {
            const i = tlas.primIndices[k];
            seen[i]++;
            for (let r = 0; r < 3; r++) {
              expect(tlas.f32[n * NODE_WORDS + r]).toBeLessThanOrEqual(wb[6 * i + r]);
              expect(tlas.f32[n * NODE_WORDS + 3 + r]).toBeGreaterThanOrEqual(wb[6 * i + 3 + r]);
            }
          }
        }
        expect(Array.from(seen)).toEqual(new Array(scene.count).fill(1));
      }),
      { seed: SEED + 2, numRuns: 100 },
    );
  });
});

describe('refit after random motion', () => {
  it('gives every node the box of its own triangles, bound for bound, and keeps the topology', () => {
    fc.assert(
      fc.property(
        meshArb.chain((mesh) =>
          fc.record({
            mesh: fc.constant(mesh),
            motion: fc.array(fc.double({ min: -4, max: 4, noNaN: true }), {
              minLength: mesh.positions.length,
              maxLength: mesh.positions.length,
            }),
          }),
        ),
        fc.constantFrom(...STRATEGIES),
        ({ mesh, motion }, strategy) => {
          const bvh = buildBVH(mesh, { strategy, maxLeafSize: 3 });
          const links = bvh.u32.filter((_, i) => (i & 7) >= 6);
          const prims = bvh.primIndices.slice();
          const moved: Mesh = { positions: mesh.positions.map((x, i) => x + motion[i]), indices: mesh.indices };
          refit(bvh, moved);
          expect(nodeBoxes(bvh)).toEqual(freshBoxes(bvh, moved));
          expect(bvh.u32.filter((_, i) => (i & 7) >= 6)).toEqual(links);
          expect(bvh.primIndices).toEqual(prims);
        },
      ),
      { seed: SEED + 3, numRuns: 150 },
    );
  });
});
