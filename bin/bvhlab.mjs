#!/usr/bin/env node
// Launcher for the bvhlab CLI: registers tsx so the TypeScript sources run directly (no build step).
import { register } from 'tsx/esm/api';

register();
// `bvhlab ... | head` closes the pipe early: that is not an error worth a stack trace.
process.stdout.on('error', (e) => {
  if (e.code === 'EPIPE') process.exit(process.exitCode ?? 0);
  throw e;
});
const { main } = await import(new URL('../src/cli/main.ts', import.meta.url).href);
process.exitCode = await main(process.argv.slice(2));
