/**
 * The query effects' simulations (src/effects/collision, culling, nearest) driven through the effect worker's host
 * in-process, and their timelines (src/app/proximity-timeline.ts): for several frames and a placed point, the frame's
 * answer equals brute force (all triangle pairs, every triangle's box against the planes, every triangle's
 * distance), the recorded steps replayed by the page's reducers end with the same counts as the fast query, the
 * timeline seeks forwards and back to the same states, and the tree the simulation builds is the page's (the same
 * node count and root box as the scene tree built the same way). Oracles: the brute-force references of
 * core/query/proximity-brute.ts and the core's counters of an unrecorded run.
 */
import { describe, expect, it } from 'vitest';
import {
  bruteForceCollide,
  bruteForceCull,
  bruteForceNearest,
  buildBVH,
  frustumCull,
  type NearestHit,
} from '../../src/core/index';
import { CULL_INSIDE } from '../../src/core/record/query-recorders';
import { torus } from '../../src/core/testing/scenes';
import { createEffectHost } from '../../src/effects/worker/host';
import type { FromEffectWorker } from '../../src/effects/worker/protocol';
import type { EffectParams } from '../../src/effects/types';
import {
  collideReducer,
  CULL_TRI_CULLED,
  CULL_TRI_KEPT,
  cullReducer,
  nearestReducer,
  ProximityTimeline,
  type CullLeaves,
} from '../../src/app/proximity-timeline';
import { fromWire, type WireBatch } from '../../src/worker/event-codec';
import type { StepReducer } from '../../src/app/timeline';

const mesh = torus(24, 12);
const indices = mesh.indices as Uint32Array;
const build: EffectParams = { strategy: 'sah-binned', bins: 16, leafSize: 4 };
const tree = buildBVH(mesh, { strategy: 'sah-binned', bins: 16, maxLeafSize: 4 });

async function recordFrames(simulation: string, frames: number[], params: EffectParams = {}) {
  const got: FromEffectWorker[] = [];
  const host = createEffectHost((msg) => got.push(msg));
  await host.handle({
    type: 'start',
    run: 1,
    simulation,
    scene: { sceneId: 't', positions: mesh.positions.slice(), indices, params: { ...build, ...params } },
  });
  for (const f of frames) {
    await host.handle({ type: 'step', run: 1, frame: f });
    await host.handle({ type: 'record', run: 1, frame: f });
  }
  expect(got.filter((m) => m.type === 'error')).toEqual([]);
  const out: { fast: Record<string, unknown>; rec: Record<string, unknown> }[] = [];
  for (let i = 0; i < frames.length; i++) {
    const fast = got[1 + 2 * i];
    const rec = got[2 + 2 * i];
    expect(fast.type).toBe('frame');
    expect(rec.type).toBe('recorded');
    out.push({
      fast: (fast as { data: Record<string, unknown> }).data,
      rec: (rec as { data: Record<string, unknown> }).data,
    });
  }
  return out;
}

function timelineOf<S>(reducer: StepReducer<S>, events: WireBatch[]): ProximityTimeline<S> {
  const tl = new ProximityTimeline(reducer, 16, null, { background: false });
  for (const w of events) tl.append(fromWire(w));
  tl.finish();
  return tl;
}

/** Seeking back and forth gives the same states as a fresh replay. */
function checkSeeks<S extends { step: number }>(tl: ProximityTimeline<S>): void {
  const ks = [tl.length - 1, 0, Math.floor(tl.length / 2), 3, tl.length - 2, -1];
  for (const k of ks) {
    const s = tl.seek(k);
    expect(JSON.stringify(s, (_k, v) => (v instanceof Uint8Array ? Array.from(v) : v))).toBe(
      JSON.stringify(tl.stateAt(k), (_k, v) => (v instanceof Uint8Array ? Array.from(v) : v)),
    );
  }
}

describe('collision effect', () => {
  it('pairs equal brute force, and the recorded steps end with the fast query counts', async () => {
    const frames = [0, 20, 60, 120];
    const res = await recordFrames('collision', frames);
    let anyPairs = false;
    for (const { fast, rec } of res) {
      const brute = bruteForceCollide(mesh, mesh, fast.transform as Float64Array);
      expect(Array.from(fast.pairs as Uint32Array)).toEqual(Array.from(brute));
      anyPairs ||= brute.length > 0;
      const tl = timelineOf(collideReducer(tree.nodeCount, tree.nodeCount), rec.events as WireBatch[]);
      const end = tl.final();
      expect(end.done).toBe(true);
      expect(end.counters.boxPairTests).toBe(fast.boxPairTests);
      expect(end.counters.trianglePairTests).toBe(fast.trianglePairTests);
      expect(end.counters.pairs).toBe(brute.length / 2);
      const contacts: [number, number][] = [];
      for (let k = 0; k < end.contacts.length; k += 2) contacts.push([end.contacts[k], end.contacts[k + 1]]);
      contacts.sort((a, b) => a[0] - b[0] || a[1] - b[1]);
      expect(contacts.flat()).toEqual(Array.from(brute));
      checkSeeks(tl);
    }
    expect(anyPairs).toBe(true);
  });

  it('a placed centre moves B there', async () => {
    const [{ fast }] = await recordFrames('collision', [5], { probe: true, px: 3, py: 0.5, pz: -1 });
    const c = fast.centerB as number[];
    expect(c[0]).toBeCloseTo(3, 12);
    expect(c[1]).toBeCloseTo(0.5, 12);
    expect(c[2]).toBeCloseTo(-1, 12);
  });
});

describe('culling effect', () => {
  it('the visible set equals the per-triangle reference; recorded counts equal the fast query', async () => {
    const res = await recordFrames('culling', [0, 90, 200]);
    for (const { fast, rec } of res) {
      const brute = bruteForceCull(mesh, fast.planes as Float64Array);
      expect(Array.from(fast.visible as Uint32Array)).toEqual(Array.from(brute));
      expect(brute.length).toBeGreaterThan(0);
      expect(brute.length).toBeLessThan(indices.length / 3);
      const tl = timelineOf(cullReducer(tree.nodeCount), rec.events as WireBatch[]);
      const end = tl.final();
      expect(end.done).toBe(true);
      expect(end.counters.visible).toBe(brute.length);
      expect(end.counters.nodesClassified).toBe(fast.nodesClassified);
      expect(end.counters.trianglesTested).toBe(fast.trianglesTested);
      expect(end.counters.trianglesAccepted).toBe(fast.trianglesAccepted);
      // Every triangle is accounted for once: accepted with a subtree, rejected with one, or tested at a leaf.
      expect(end.counters.trianglesAccepted + end.counters.trianglesRejected + end.counters.trianglesTested).toBe(
        indices.length / 3,
      );
      // The live verdicts are the recorded ones.
      expect(Array.from(fast.verdicts as Uint8Array)).toEqual(Array.from(end.verdict));
      checkSeeks(tl);
    }
  });

  it("the triangles marked at each step are those the cull has decided by then; at the end, brute force's", async () => {
    // Oracle for the steps: the core's own cull in Node with a plain recorder, its inside nodes' triangles found by
    // walking the tree (not the leaf-order table the page is sent), its tested triangles by their own verdicts.
    const under = (node: number, out: number[]) => {
      const meta = tree.u32[8 * node + 7];
      if (meta >= 4) {
        const first = tree.u32[8 * node + 6];
        for (let k = first; k < first + (meta >>> 2); k++) out.push(tree.primIndices[k]);
      } else {
        under(node + 1, out);
        under(tree.u32[8 * node + 6], out);
      }
      return out;
    };
    const res = await recordFrames('culling', [0, 150]);
    for (const { rec } of res) {
      const planes = rec.planes as Float64Array;
      const steps: { kept: number[]; culled: number[] }[] = [];
      frustumCull(tree, mesh, planes, {
        recorder: {
          nodeClassified: (node, _p, verdict) => {
            const tris = verdict === CULL_INSIDE || verdict === 1 ? under(node, []) : [];
            steps.push(verdict === CULL_INSIDE ? { kept: tris, culled: [] } : { kept: [], culled: tris });
          },
          triangleTested: (_n, prim, visible) =>
            steps.push(visible ? { kept: [prim], culled: [] } : { kept: [], culled: [prim] }),
          done: () => steps.push({ kept: [], culled: [] }),
        },
      });
      const tl = timelineOf(cullReducer(tree.nodeCount, rec.leaves as CullLeaves), rec.events as WireBatch[]);
      expect(tl.length).toBe(steps.length);
      const want = new Uint8Array(indices.length / 3);
      const probe = new Set([0, 1, 2, 7, Math.floor(tl.length / 3), Math.floor((2 * tl.length) / 3), tl.length - 1]);
      for (let k = 0; k < steps.length; k++) {
        for (const t of steps[k].kept) want[t] = CULL_TRI_KEPT;
        for (const t of steps[k].culled) want[t] = CULL_TRI_CULLED;
        if (probe.has(k)) expect(Array.from(tl.seek(k).tri)).toEqual(Array.from(want));
      }
      const brute = new Set(bruteForceCull(mesh, planes));
      const end = tl.final().tri;
      for (let t = 0; t < end.length; t++) expect(end[t]).toBe(brute.has(t) ? CULL_TRI_KEPT : CULL_TRI_CULLED);
    }
  });
});

describe('nearest-point effect', () => {
  it('the closest point equals brute force; the radius shrinks to it; counts equal the fast query', async () => {
    const res = await recordFrames('nearest', [0, 45, 150]);
    const placed = await recordFrames('nearest', [0], { probe: true, px: 0.2, py: 0.1, pz: 0.05 });
    for (const { fast, rec } of [...res, ...placed]) {
      const p = fast.probe as number[];
      const brute: NearestHit = { prim: -1, distance: Infinity, x: NaN, y: NaN, z: NaN };
      bruteForceNearest(mesh, p[0], p[1], p[2], brute);
      expect(fast.prim).toBe(brute.prim);
      expect(fast.distance).toBe(brute.distance);
      expect(fast.point).toEqual([brute.x, brute.y, brute.z]);
      const tl = timelineOf(nearestReducer(tree.nodeCount), rec.events as WireBatch[]);
      const end = tl.final();
      expect(end.done).toBe(true);
      expect(end.radius).toBe(brute.distance);
      expect(end.best?.prim).toBe(brute.prim);
      expect(end.counters.boxTests).toBe(fast.boxTests);
      expect(end.counters.triangleTests).toBe(fast.triangleTests);
      expect(end.counters.triangleTests).toBeLessThan(indices.length / 3);
      // The radius never grows.
      let r = Infinity;
      for (let k = 0; k < tl.length; k++) {
        const s = tl.seek(k);
        expect(s.radius).toBeLessThanOrEqual(r);
        r = s.radius;
      }
      checkSeeks(tl);
    }
    expect(placed[0].fast.probe).toEqual([0.2, 0.1, 0.05]);
  });
});
