// `npm test`: install what is missing, then run every test: Python (pytest),
// TypeScript (typecheck + vitest), browser (vitest + playwright-core + Chromium); PostgreSQL for the study host.
import { ensureChromium, ensureNode, ensureOrtAssets, ensurePostgres, ensurePython, run } from './setup.mjs';

ensureNode();
const py = ensurePython();
const chromium = ensureChromium();
ensurePostgres();
ensureOrtAssets();
const t0 = Date.now();
const step = (name, cmd, args, env = {}) => {
  console.log(`\n━━ ${name}`);
  run(cmd, args, { env: { ...process.env, ...env } });
};
step('Python tests (pytest)', py, ['-m', 'pytest', '-q', 'export/tests']);
step('TypeScript typecheck', 'npx', ['tsc', '--noEmit', '-p', 'tsconfig.json']);
step('TypeScript unit tests (vitest)', 'npx', ['vitest', 'run', '--config', 'vitest.config.ts']);
step('Browser tests (headless Chromium)', 'npx', ['vitest', 'run', '--config', 'vitest.browser.config.ts'], {
  CHROMIUM_PATH: chromium,
});
console.log(`\nall tests passed in ${((Date.now() - t0) / 1000).toFixed(0)} s`);
