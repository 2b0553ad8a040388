/// <reference types="vitest/config" />
import { defineConfig } from 'vite';

export default defineConfig({
  base: './',
  worker: { format: 'es' },
  build: { target: 'es2022', chunkSizeWarningLimit: 1500 },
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
