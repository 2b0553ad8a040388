/**
 * The comparison on every gallery scene, through the real worker runtime (in-process fake worker) and the real
 * scene loaders: every small scene that offers the mode runs the whole quick comparison (every knob, both engines)
 * without an error, its trees equal the TS core's own builds of the same mesh (nodes, SAH cost), the engines answer
 * alike, and the watertight test lets no ray aimed exactly at a shared edge or vertex through (its guarantee: the
 * oracle is the definition, checked by brute force in measure-compare.test.ts). Big scenes (the dragons, the 10k+
 * scale scenes) are checked structurally: offered, with the quick preset proposed from 400k triangles. A scene
 * that does not offer the mode says why, and a moving one points to the same mesh at rest.
 */
import { describe, expect, it } from 'vitest';
import { buildBVH, sahCost } from '../../src/core';
import { defaultCamera, planConfigs, PRESETS, proposedPreset } from '../../src/core/measure/index';
import type { MeasureRow } from '../../src/core/measure/types';
import { SCENES } from '../../src/scenes/registry';
import { loadSceneMesh } from '../../src/scenes/load';
import { compareAvailability } from '../../src/ui/compare/availability';
import { BVHWorkerClient } from '../../src/worker/client';
import { makeHarness } from './worker-harness';

/** Scenes up to this size are measured in full here; bigger ones only structurally. */
const MEASURED_UP_TO = 4_000;

describe('the comparison on every gallery scene', () => {
  const offered = SCENES.filter((s) => compareAvailability(s, new Set(s.effects)).offered);
  const small = offered.filter((s) => s.triangles <= MEASURED_UP_TO);

  it('is offered on every scene that traces rays, and a scene that does not says why', () => {
    expect(small.map((s) => s.id)).toContain('bunny');
    for (const s of SCENES) {
      const a = compareAvailability(s, new Set(s.effects));
      expect(a.offered, s.id).toBe(s.effects.includes('rays'));
      if (a.offered) continue;
      expect(a.reason, s.id).toMatch(/^Compare knobs is not offered here: .{20,}/);
      if (s.effects.includes('motion')) expect(a.reason, s.id).toMatch(/moves/);
      // A still twin of the same geometry is named when the gallery has one.
      const twin = SCENES.find(
        (t) => t.effects.includes('rays') && JSON.stringify(t.source) === JSON.stringify(s.source),
      );
      expect(a.stillScene?.id ?? null, s.id).toBe(twin?.id ?? null);
    }
    const breathing = SCENES.find((s) => s.id === 'bunny-breathing');
    if (breathing)
      expect(compareAvailability(breathing, new Set(breathing.effects))).toMatchObject({
        offered: false,
        stillScene: { id: 'bunny' },
      });
    // A dropped file is a still mesh with rays: offered.
    expect(compareAvailability(undefined, new Set(['build', 'rays'])).offered).toBe(true);
  });

  it.each(small.map((s) => [s.id, s] as const))(
    '%s: the quick comparison runs every knob to the end, trees as the core builds them',
    async (id, scene) => {
      const h = makeHarness((sceneId) => loadSceneMesh(sceneId));
      const errors: string[] = [];
      const client = new BVHWorkerClient({ onProgress: () => {}, onError: (m) => errors.push(m) }, h.spawn);
      await client.loadScene(id, scene.build, 'ts');
      const mesh = await loadSceneMesh(id);
      const rows: MeasureRow[] = [];
      const done = await client.compare(
        { preset: 'quick', camera: defaultCamera(mesh, 24, 18), engine: 'wasm' },
        { onProgress: () => {}, onRow: (r) => rows.push(r) },
      );
      expect(errors).toEqual([]);
      expect(done.summary.triangles).toBe(scene.triangles);
      const planned = planConfigs(done.summary.engine, done.summary.otherEngine, PRESETS.quick);
      expect(rows.map((r) => r.id)).toEqual(planned.map((c) => c.id));
      for (const r of rows) {
        for (const k of ['buildMsCold', 'buildMsWarm', 'sahCost', 'boxTestsPerRay', 'usPerRay'] as const)
          expect(Number.isFinite(r[k]), `${r.label} ${k}`).toBe(true);
        if (r.kind !== 'build') continue;
        const bvh = buildBVH(mesh, { strategy: r.strategy, bins: r.bins ?? undefined, maxLeafSize: r.leafSize });
        expect({ nodes: r.nodes, sah: r.sahCost }, r.label).toEqual({ nodes: bvh.nodeCount, sah: sahCost(bvh) });
      }
      const engineRow = rows.find((r) => r.knobs.includes('engine'));
      if (engineRow) expect(engineRow.answersMatch, id).toBe(true);
      // Leaks: none with watertight; a mesh without an interior edge (no edge used by exactly two triangles,
      // counted here by brute force over the welded vertex positions) has no leak rays, and the row says so.
      const watertight = rows.find((r) => r.knobs.includes('triangle') && r.triangle === 'watertight')!;
      const edgeUse = new Map<string, number>();
      const key = (v: number) => Array.from(mesh.positions.subarray(3 * v, 3 * v + 3)).join(',');
      const nt = mesh.indices ? mesh.indices.length / 3 : mesh.positions.length / 9;
      const vert = (t: number, k: number) => (mesh.indices ? mesh.indices[3 * t + k] : 3 * t + k);
      for (let t = 0; t < nt; t++)
        for (let k = 0; k < 3; k++) {
          const e = [key(vert(t, k)), key(vert(t, (k + 1) % 3))].sort().join('|');
          edgeUse.set(e, (edgeUse.get(e) ?? 0) + 1);
        }
      const interior = [...edgeUse.values()].filter((u) => u === 2).length;
      if (interior > 0) expect(watertight.leaksPerMillion, id).toBe(0);
      else {
        expect(watertight.leaksPerMillion, id).toBeNull();
        expect(watertight.note, id).toMatch(/no edge or vertex shared/);
      }
    },
    120_000,
  );

  it('big scenes: offered, the quick preset proposed from 400k triangles (not measured here)', () => {
    const big = offered.filter((s) => s.triangles > MEASURED_UP_TO);
    expect(big.map((s) => s.id)).toEqual(expect.arrayContaining(['dragon-203k', 'dragon-871k']));
    for (const s of big) expect(s.effects, s.id).toContain('rays');
    const preset = (id: string) => proposedPreset(SCENES.find((s) => s.id === id)!.triangles);
    expect([preset('dragon-203k'), preset('dragon-871k'), preset('torus-knot-1m'), preset('bunny')]).toEqual([
      'default',
      'quick',
      'quick',
      'default',
    ]);
  });
});
