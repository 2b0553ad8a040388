/**
 * The panel's tree stats and the cast ray's agreement line, as text (pure functions, no DOM): figures come from the
 * tree on screen (the bunny from npm, built here), checked against counts made independently in the test.
 */
import { describe, expect, it } from 'vitest';
import { buildBVH } from '../../src/core';
import type { Strategy } from '../../src/core/types';
import { agreementOf } from '../../src/ui/agreement';
import { statLabels, statTexts } from '../../src/ui/stat-rows';
import { createInstanceScene } from '../../src/core/instances';
import { tlasStats } from '../../src/effects/instances/instances-sim';
import type { RayResult } from '../../src/worker/protocol';
import { statsOf, withLeafTriangles } from '../../src/worker/runtime';
import { tsRays } from '../../src/worker/engine';
import bunny from 'bunny';

const fmt = (n: number) => n.toLocaleString('en-US');

const bunnyData = bunny as unknown as { positions: number[][]; cells: number[][] };

describe('stat rows name what n counts', () => {
  it('a TLAS counts instances (its labels, leaf note and bytes per instance); a flat tree, triangles', () => {
    const mesh = { positions: new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0]), indices: null };
    const blas = { bvh: buildBVH(mesh, { strategy: 'sah-binned' }), mesh };
    const count = 37;
    const xf: number[] = [];
    for (let i = 0; i < count; i++) xf.push(1, 0, 0, 3 * i, 0, 1, 0, 0, 0, 0, 1, (i * 7) % 5);
    const scene = createInstanceScene([blas], new Uint32Array(count), xf);
    const s = tlasStats(scene.tlas, 0.5, 'ts', null);
    const labels = statLabels(s);
    const texts = statTexts(s);
    expect(labels.triangles).toBe('Instances (n)');
    expect(texts.triangles).toBe('37');
    expect(labels.bytesIndex).toBe('· instance index');
    // One u32 index per instance: 4 bytes each.
    expect(texts.bytesIndex).toBe(`${fmt(4 * count)} (4.0 B / instance)`);
    expect(texts.twoNMinusOne).toMatch(/\binstances?\b/);
    expect(texts.twoNMinusOne).not.toContain('triangle');
    // A TLAS has no leaf triangle copy or traversal entries: those rows are hidden.
    expect(texts.bytesLeafTriangles).toBe('');
    expect(texts.bytesTraversal).toBe('');
    const flat = statsOf(blas.bvh, 1, 'ts');
    expect(statLabels(flat).triangles).toBe('Triangles (n)');
    expect(statLabels(flat).bytesIndex).toBe('· triangle index');
  });
});

describe('stat rows', () => {
  const mesh = {
    positions: new Float32Array(bunnyData.positions.flat()),
    indices: new Uint32Array(bunnyData.cells.flat()),
  };
  const n = 3674;

  it('2n − 1 against the nodes: exact at leaf size 1 for every strategy, and the why at leaf size 4', () => {
    for (const strategy of ['median', 'sah-sweep', 'sah-binned', 'lbvh'] as Strategy[]) {
      const one = statTexts(statsOf(buildBVH(mesh, { strategy, maxLeafSize: 1 }), 1, 'ts'));
      expect(one.nodes).toBe(fmt(2 * n - 1));
      expect(one.twoNMinusOne).toBe(
        `${fmt(2 * n - 1)}: nodes = 2n − 1 (one triangle per leaf: nodes = 2n − 1 exactly)`,
      );

      const bvh = buildBVH(mesh, { strategy, maxLeafSize: 4 });
      // Count nodes and leaves from the node words directly (word 7 >>> 2 = triangle count, 0 for inner nodes).
      let leaves = 0;
      for (let i = 0; i < bvh.nodeCount; i++) if (bvh.u32[8 * i + 7] >>> 2 > 0) leaves++;
      const four = statTexts(statsOf(bvh, 1, 'ts'));
      expect(four.nodes).toBe(fmt(bvh.nodeCount));
      expect(bvh.nodeCount).toBeLessThan(2 * n - 1);
      const pct = ((100 * bvh.nodeCount) / (2 * n - 1)).toFixed(1);
      expect(four.twoNMinusOne).toContain(`${fmt(2 * n - 1)}: nodes are ${pct}% of 2n − 1`);
      expect(four.twoNMinusOne).toContain(`leaves of up to 4 triangles (${(n / leaves).toFixed(2)} on average)`);
      expect(four.twoNMinusOne).toContain(`nodes = 2 · leaves − 1 = ${fmt(bvh.nodeCount)}; exact at leaf size 1`);
    }
  });

  it('the strategy by its name for people, as the build picker says it (not the id)', () => {
    const named: [Strategy, string][] = [
      ['median', 'Median split'],
      ['sah-sweep', 'SAH, full sweep'],
      ['sah-binned', 'SAH, binned'],
      ['lbvh', 'LBVH (Morton codes)'],
    ];
    for (const [strategy, name] of named)
      expect(statTexts(statsOf(buildBVH(mesh, { strategy }), 1, 'ts')).strategy).toBe(name);
  });

  it('bytes by part from the buffers: a tree with no leaf copy or entries shows so, per triangle and per node', () => {
    const bvh = buildBVH(mesh, { strategy: 'sah-binned' });
    const bare = statTexts(statsOf(bvh, 1, 'ts'));
    expect(bare.bytesLeafTriangles).toBe('0 (0.0 B / triangle)');
    expect(bare.bytesTraversal).toMatch(/not laid out yet/);
    withLeafTriangles(bvh, mesh);
    tsRays.warmUp(bvh);
    const s = statsOf(bvh, 1, 'ts');
    const t = statTexts(s);
    const inner = bvh.nodeCount - s.leaves;
    const total = 32 * bvh.nodeCount + 4 * n + 36 * n + 64 * (inner + 1);
    expect(t.bytes).toBe(`${fmt(total)} (${(total / n).toFixed(1)} B / triangle)`);
    expect(t.bytesNodes).toBe(`${fmt(32 * bvh.nodeCount)} (32.0 B / node)`);
    expect(t.bytesIndex).toBe(`${fmt(4 * n)} (4.0 B / triangle)`);
    expect(t.bytesLeafTriangles).toBe(`${fmt(36 * n)} (36.0 B / triangle)`);
    expect(t.bytesTraversal).toBe(`${fmt(64 * (inner + 1))} (TypeScript)`);
    expect(t.engineNotice).toBe('');
    expect(statTexts({ ...s, engineNotice: 'WASM engine unavailable: x' }).engineNotice).toBe(
      'WASM engine unavailable: x',
    );
  });
});

describe('agreement of the fast answer and the recorded traversal', () => {
  const r: RayResult = {
    hit: true,
    prim: 90,
    t: 2.92,
    u: 0.25,
    v: 0.5,
    boxTests: 159,
    triangleTests: 39,
    nodesVisited: 40,
  };
  it('says both cores agree, with the answer, when every field is equal', () => {
    expect(agreementOf(r, { ...r }, 'wasm')).toEqual({
      agree: true,
      text: 'Both cores agree: triangle 90 at t = 2.920, after the same 159 box and 39 triangle tests.',
    });
    expect(agreementOf(r, { ...r }, 'ts').text).toMatch(/^The fast TypeScript query and the recorded traversal agree/);
    const miss = { ...r, hit: false, prim: -1, t: Infinity };
    expect(agreementOf(miss, { ...miss }, 'wasm').text).toMatch(/^Both cores agree: the ray hits nothing/);
  });
  it('warns, naming the fields, when anything differs (t by one ulp, a counter)', () => {
    const a = agreementOf(r, { ...r, t: 2.9200000000000004 }, 'wasm');
    expect(a.agree).toBe(false);
    expect(a.text).toMatch(/^Warning: the WASM query and the recorded TypeScript traversal disagree/);
    expect(a.text).toContain('t 2.9200000000000004 vs 2.92');
    const b = agreementOf(r, { ...r, boxTests: 160 }, 'wasm');
    expect(b.agree).toBe(false);
    expect(b.text).toContain('boxTests 160 vs 159');
    // Any-hit: t and prim are not part of the answer.
    expect(agreementOf(r, { ...r, t: NaN, prim: -1 }, 'wasm', true).agree).toBe(true);
  });
  it('a teaching variant: the answer must agree, the counts are set side by side', () => {
    const v = agreementOf({ ...r, boxTests: 301, nodesVisited: 80 }, { ...r }, 'wasm', false, 'the far child first');
    expect(v.agree).toBe(true);
    expect(v.text).toBe(
      'Recorded with the far child first: the same answer (triangle 90 at t = 2.920) after 301 box and 39 triangle tests; the WASM query, near child first with pruning, needed 159 and 39.',
    );
    const w = agreementOf({ ...r, prim: 91 }, { ...r }, 'ts', false, 'no closest-hit pruning');
    expect(w.agree).toBe(false);
    expect(w.text).toContain('prim 90 vs 91');
  });
  it('unpadded boxes (a lossy variant): a lost hit is what it teaches, a nearer one is still a warning', () => {
    const lost = agreementOf(
      { ...r, hit: false, prim: -1, t: Infinity },
      { ...r },
      'ts',
      false,
      'unpadded boxes',
      true,
    );
    expect(lost).toEqual({
      agree: true,
      text: 'Recorded with unpadded boxes: no hit after 159 box and 39 triangle tests; the TypeScript query, with padded boxes, finds triangle 90 at t = 2.920: the hit this variant lost.',
    });
    expect(agreementOf({ ...r, prim: 12, t: 3.5 }, { ...r }, 'ts', false, 'unpadded boxes', true).agree).toBe(true);
    const nearer = agreementOf({ ...r, prim: 12, t: 1 }, { ...r }, 'ts', false, 'unpadded boxes', true);
    expect(nearer.agree).toBe(false);
    expect(nearer.text).toMatch(/^Warning: the recorded traversal \(unpadded boxes\)/);
    // Not lossy: the same lost hit is a disagreement.
    expect(agreementOf({ ...r, hit: false, prim: -1, t: Infinity }, { ...r }, 'ts', false, 'far first').agree).toBe(
      false,
    );
  });
});
