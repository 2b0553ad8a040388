/**
 * Test support shared by the numerics suite, the accuracy benchmark and the app's teaching scenes:
 * a float64 ray/triangle reference (independent of the core) and deterministic scene generators.
 */
export * from './reference';
export * from './scenes';
