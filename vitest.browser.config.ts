import { defineConfig } from 'vitest/config';

// Browser tests: build the app, serve it with `vite preview` (COOP/COEP on),
// drive headless Chromium with playwright-core. One file at a time: they share a port range and 2 cores.
export default defineConfig({
  test: {
    include: ['tests/browser/**/*.test.ts'],
    environment: 'node',
    testTimeout: 180_000,
    hookTimeout: 180_000,
    fileParallelism: false,
    globalSetup: ['tests/browser/global-setup.ts'],
  },
});
