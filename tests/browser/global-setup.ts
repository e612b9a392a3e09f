/** Build the app once for all browser test files (each file then serves dist/ with `vite preview`). */
import { execFileSync } from 'node:child_process';
import { build } from 'vite';

export default async function setup(): Promise<void> {
  execFileSync(process.execPath, ['scripts/copy-ort.mjs']);
  await build({ configFile: 'vite.config.ts', logLevel: 'warn' });
}
