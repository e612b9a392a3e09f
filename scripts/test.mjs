// `npm test`: install what is missing, then run every test: Python (pytest, two workers), TypeScript (typecheck +
// vitest), browser (vitest + playwright-core + Chromium); PostgreSQL for the study host. Prints each stage's time.
import { ensureChromium, ensureNode, ensureOrtAssets, ensurePostgres, ensurePython, run } from './setup.mjs';

const times = [];
let current = null; // the stage running now: a failing command exits the process from inside it
const timed = (name, fn) => {
  current = { name, t: Date.now() };
  const out = fn();
  times.push([name, (Date.now() - current.t) / 1000]);
  current = null;
  return out;
};
const report = (ok) => {
  if (current) times.push([`${current.name} (failed)`, (Date.now() - current.t) / 1000]);
  const total = times.reduce((s, [, t]) => s + t, 0);
  console.log(`\n${ok ? 'all tests passed' : 'tests FAILED'}; stage times:`);
  for (const [name, t] of times) console.log(`  ${name.padEnd(36)} ${t.toFixed(0).padStart(5)} s`);
  const tests = times.filter(([n]) => !n.startsWith('install')).reduce((s, [, t]) => s + t, 0);
  console.log(`  ${'tests (after the installs)'.padEnd(36)} ${tests.toFixed(0).padStart(5)} s`);
  console.log(`  ${'total'.padEnd(36)} ${total.toFixed(0).padStart(5)} s`);
};
process.on('exit', (code) => report(code === 0));

timed('install: node modules', ensureNode);
const py = timed('install: Python environment', ensurePython);
const chromium = timed('install: Chromium', ensureChromium);
timed('install: PostgreSQL', ensurePostgres);
timed('install: onnxruntime-web assets', ensureOrtAssets);
const step = (name, cmd, args, env = {}) =>
  timed(name, () => {
    console.log(`\n━━ ${name}`);
    run(cmd, args, { env: { ...process.env, ...env } });
  });
// Two workers, each test file on one of them (its fixtures stay per file); every worker starts its own
// PostgreSQL cluster and quick corpus.
step('Python tests (pytest)', py, ['-m', 'pytest', '-q', '-n', '2', '--dist', 'loadfile', 'export/tests']);
step('TypeScript typecheck', 'npx', ['tsc', '--noEmit', '-p', 'tsconfig.json']);
step('TypeScript unit tests (vitest)', 'npx', ['vitest', 'run', '--config', 'vitest.config.ts']);
step('Browser tests (headless Chromium)', 'npx', ['vitest', 'run', '--config', 'vitest.browser.config.ts'], {
  CHROMIUM_PATH: chromium,
});
