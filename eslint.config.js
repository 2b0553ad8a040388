import tseslint from 'typescript-eslint';

export default tseslint.config(
  { ignores: ['dist/', 'node_modules/', 'src/wasm/assembly/', 'build/', 'test-results/', 'playwright-report/', '**/*.wasm', 'generated/'] },
  ...tseslint.configs.recommended,
  {
    rules: {
      '@typescript-eslint/no-unused-vars': ['error', { argsIgnorePattern: '^_', varsIgnorePattern: '^_' }],
    },
  },
  {
    files: ['src/core/**/*.ts'],
    rules: {
      'no-restricted-imports': [
        'error',
        { patterns: [{ group: ['three', 'three/*', '../view/*', '../ui/*', '../worker/*'], message: 'The core never imports three.js, the view, the UI or the worker.' }] },
      ],
    },
  },
);
