/** Flags and helpers shared by the CLI commands. */
import type { BuildOptions, Strategy } from '../core/types';
import type { FlagSpecs, FlagValues } from './args';
import { type CoreName, type Engine, loadEngine } from './engine';

export const STRATEGIES: readonly Strategy[] = ['median', 'sah-sweep', 'sah-binned', 'lbvh'];

export const CORE_FLAG: FlagSpecs = { core: { type: 'string', choices: ['ts', 'wasm'] } };

export const BUILD_FLAGS: FlagSpecs = {
  strategy: { type: 'string', choices: STRATEGIES },
  bins: { type: 'int', min: 2, max: 256 },
  leaf: { type: 'int', min: 1, max: 255 },
};

export function buildOptionsFrom(flags: FlagValues): BuildOptions {
  const options: BuildOptions = {};
  if (flags.strategy !== undefined) options.strategy = flags.strategy as Strategy;
  if (flags.bins !== undefined) options.bins = flags.bins as number;
  if (flags.leaf !== undefined) options.maxLeafSize = flags.leaf as number;
  return options;
}

export function engineFrom(flags: FlagValues): Promise<Engine> {
  return loadEngine((flags.core as CoreName | undefined) ?? 'ts');
}

/** Where output goes; injectable so commands can be driven in-process too. */
export interface Output {
  out(text: string): void;
  err(text: string): void;
}

export const processOutput: Output = {
  out: (text) => process.stdout.write(text + '\n'),
  err: (text) => process.stderr.write(text + '\n'),
};

/** Wall-clock milliseconds of one call. */
export function timeMs(run: () => void): number {
  const t0 = performance.now();
  run();
  return performance.now() - t0;
}

export function median(values: number[]): number {
  const s = [...values].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
}
