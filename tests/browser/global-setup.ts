/**
 * Build the app once for all browser test files (each file then serves dist/ with `vite preview`); `npm test` builds
 * it beside pytest and says so with S2M_TEST_APP_BUILT=1.
 */
import { execFileSync } from 'node:child_process';
import { build } from 'vite';

export default async function setup(): Promise<void> {
  if (process.env.S2M_TEST_APP_BUILT === '1') return;
  execFileSync(process.execPath, ['scripts/copy-ort.mjs']);
  await build({ configFile: 'vite.config.ts', logLevel: 'warn' });
}
