/// <reference types="vitest/config" />
import { resolve } from 'node:path';
import { defineConfig } from 'vite';

export default defineConfig({
  base: './',
  worker: { format: 'es' },
  build: {
    target: 'es2022',
    chunkSizeWarningLimit: 1500,
    rollupOptions: {
      // Three entries: the app, the example article that embeds it, and the host helper as a plain ES module at a
      // stable address (embed/host.js) for pages that embed BVH Lab without a bundler.
      input: {
        main: resolve(import.meta.dirname, 'index.html'),
        example: resolve(import.meta.dirname, 'embed-example.html'),
        host: resolve(import.meta.dirname, 'src/embed/host.ts'),
      },
      preserveEntrySignatures: 'exports-only',
      output: {
        entryFileNames: (chunk) => (chunk.name === 'host' ? 'embed/host.js' : 'assets/[name]-[hash].js'),
      },
    },
  },
  server: { host: '127.0.0.1' },
  preview: { host: '127.0.0.1' },
  test: {
    include: ['tests/unit/**/*.test.ts', 'tests/numerics/**/*.test.ts'],
    environment: 'node',
    globalSetup: ['src/wasm/vitest-global-setup.mjs'],
    testTimeout: 60_000,
    hookTimeout: 60_000,
  },
});
