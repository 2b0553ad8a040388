/**
 * The comparison measurement (pure TS, no DOM): what each quality knob of the core costs in time and buys in
 * quality and robustness, measured on one mesh. One implementation for the page's worker ('compare' job),
 * `bvhlab compare` and `npm run bench:accuracy`.
 *
 *   runComparison(mesh, options, host): Promise<MeasureResult>   host gives engines, progress, cancellation
 *   planConfigs / PRESETS / presetOptions                        what is measured, with how many rays and repeats
 *   cameraRays / defaultCamera / weldMesh / edgeMissRays / deformPositions   ray sets and mesh helpers
 *   toCsv(rows)                                                   the CSV export
 */
export * from './types';
export * from './plan';
export * from './rays';
export { runComparison, timingOf, type MeasureResult } from './run';
export { sahOverMedian, sameLeafTrees } from './claim';
export { toCsv, EXPORT_FIELDS } from './export';
