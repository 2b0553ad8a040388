/**
 * `bvhlab compare MESH`: the page's comparison mode in the terminal. Every quality knob (strategy, leaf size,
 * triangle test, engine, refit vs rebuild) measured with the core's one measuring implementation
 * (src/core/measure); bench/accuracy.ts runs the same function through measureInNode.
 */
import {
  ALL_KNOBS,
  defaultCamera,
  presetOptions,
  PRESETS,
  runComparison,
  sahOverMedian,
  sameLeafTrees,
  toCsv,
  type EngineName,
  type Knob,
  type MeasureEngine,
  type MeasureOptions,
  type MeasureResult,
  type Preset,
} from '../core/measure/index';
import type { Mesh } from '../core/types';
import { parseArgs } from './args';
import { CORE_FLAG, type Output } from './common';
import { loadEngine } from './engine';
import { CliError, UsageError } from './errors';
import { loadMeshArg } from './load';
import { COMPARE_USAGE } from './usage';

export interface NodeMeasureOptions {
  engine: EngineName;
  preset: Preset;
  /** Overrides of the preset (ray counts, repeats, knobs ...). */
  overrides?: Partial<MeasureOptions>;
  onProgress?: (fraction: number, label: string) => void;
}

/** Runs the comparison in Node: engines from loadEngine (a new WASM instance per cold build), the default camera. */
export async function measureInNode(mesh: Mesh, o: NodeMeasureOptions): Promise<MeasureResult> {
  const p = PRESETS[o.preset];
  const options: MeasureOptions = {
    ...presetOptions(o.preset, null),
    camera: defaultCamera(mesh, p.cameraWidth, p.cameraHeight),
    ...o.overrides,
  };
  return runComparison(mesh, options, {
    engine: o.engine,
    makeEngine: async (name) => {
      try {
        return (await loadEngine(name)) as MeasureEngine;
      } catch (e) {
        if (name === o.engine) throw e;
        return null; // the second engine of the engine knob is optional
      }
    },
    onProgress: o.onProgress ? (pr) => o.onProgress!(pr.fraction, pr.label) : undefined,
  });
}

const f = (x: number | null, d = 1): string => (x === null || !Number.isFinite(x) ? '-' : x.toFixed(d));

/** The result as a markdown table (what docs/ and the terminal show). */
export function comparisonTable(r: MeasureResult): string {
  const lines = [
    '| configuration | knobs | build ms cold | build ms warm (min-max, n) | SAH cost | nodes | bytes | largest leaf | box/ray | tri/ray | Mrays/s camera | Mrays/s incoherent | leaks/M | false hits/M | answers |',
    '|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|',
  ];
  for (const x of r.rows)
    lines.push(
      `| ${x.label} | ${x.knobs.join(' ')} | ${f(x.buildMsCold, 2)} | ${f(x.buildMsWarm, 2)} (${f(x.buildMs.min, 2)}-${f(x.buildMs.max, 2)}, ${x.buildMs.repeats}) | ` +
        `${f(x.sahCost, 2)} | ${x.nodes} | ${x.bytes} | ${x.largestLeaf ?? '-'} | ${f(x.boxTestsPerRay)} | ${f(x.triangleTestsPerRay)} | ` +
        `${f(x.mraysCamera, 2)} | ${f(x.mraysIncoherent, 2)} | ${f(x.leaksPerMillion, 0)} | ${f(x.falseHitsPerMillion, 0)} | ` +
        `${x.answersMatch === null ? '' : x.answersMatch ? 'identical' : `${x.mismatches} differ`}${x.note ? ` ${x.note}` : ''} |`,
    );
  const claim = sahOverMedian(r.rows);
  if (claim)
    lines.push(
      '',
      `SAH (${claim.sah.label}) over median: ${claim.incoherent.toFixed(2)}x incoherent Mrays/s, ${claim.camera.toFixed(2)}x camera Mrays/s, ` +
        `${claim.boxTests.toFixed(2)}x fewer box tests per ray (the article says 1.5-2x).`,
    );
  for (const g of sameLeafTrees(r.rows))
    lines.push(
      '',
      `Leaf sizes ${g.leafSizes.join(', ')} built the same tree (${g.rows[0].nodes} nodes): the largest leaf holds ` +
        `${g.largestLeaf ?? '?'} triangles; the builder makes a leaf only where it costs less than the best split, ` +
        'so a larger limit is never reached.',
    );
  return lines.join('\n');
}

export async function compareCommand(argv: string[], io: Output): Promise<void> {
  const { positionals, flags } = parseArgs(argv, {
    ...CORE_FLAG,
    quick: { type: 'boolean' },
    json: { type: 'boolean' },
    csv: { type: 'boolean' },
    knobs: { type: 'string' },
    amplitude: { type: 'string' },
  });
  if (positionals.length !== 1) throw new UsageError(`compare takes one MESH argument (usage: ${COMPARE_USAGE})`);
  const overrides: Partial<MeasureOptions> = {};
  if (typeof flags.knobs === 'string') {
    const knobs = flags.knobs.split(',') as Knob[];
    const bad = knobs.find((k) => !ALL_KNOBS.includes(k));
    if (bad) throw new UsageError(`--knobs: unknown knob "${bad}" (expected ${ALL_KNOBS.join(', ')})`);
    overrides.knobs = knobs;
  }
  if (typeof flags.amplitude === 'string') {
    const a = Number(flags.amplitude);
    if (!(a >= 0 && a <= 1)) throw new UsageError(`--amplitude must be a number in [0, 1], not "${flags.amplitude}"`);
    overrides.deformAmplitude = a;
  }
  const mesh = await loadMeshArg(positionals[0]);
  let result: MeasureResult;
  let shown = '';
  try {
    result = await measureInNode(mesh, {
      engine: (flags.core as EngineName | undefined) ?? 'ts',
      preset: flags.quick ? 'quick' : 'default',
      overrides,
      onProgress: (fr, label) => {
        // A line per configuration, on stderr (stdout carries only the result).
        if (label !== shown) io.err(`${(100 * fr).toFixed(0).padStart(3)}% ${(shown = label)}`);
      },
    });
  } finally {
    shown = '';
  }
  if (result.rows.length === 0) throw new CliError('nothing was measured');
  if (flags.json) io.out(JSON.stringify({ mesh: positionals[0], ...result }));
  else if (flags.csv) io.out(toCsv(result.rows).trimEnd());
  else io.out(comparisonTable(result));
}
