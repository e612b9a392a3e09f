// `npm test`: install what is missing, then run every test: Python (pytest, two workers), TypeScript (typecheck +
// vitest), browser (vitest + playwright-core + Chromium); PostgreSQL for the study host, Flite and Festival for the
// corpus. pytest leaves part of the two cores idle (databases, servers, sockets), so the TypeScript stages and the
// browser tests' app build run beside
// it, their output shown when each ends. Prints each stage's time and the wall time.
// `npm run test:fast` (--fast) is the edit loop's tier: pytest without the tests marked heavy (training, corpora,
// load, portability) on SQLite only, and the TypeScript checks; it installs no torch, PostgreSQL, Chromium or voices
// (S2M_FAST=1 tells conftest: modules that need torch are left out where it is not installed).
import { spawn } from 'node:child_process';
import {
  ensureChromium,
  ensureNode,
  ensureOrtAssets,
  ensurePostgres,
  ensurePython,
  ensureVoices,
  root,
} from './setup.mjs';

const fast = process.argv.includes('--fast');
const times = [];
const t0 = Date.now();
let installed = t0;
const report = (ok) => {
  const wall = (Date.now() - t0) / 1000;
  console.log(`\n${ok ? 'all tests passed' : 'tests FAILED'}; stage times:`);
  for (const [name, t] of times) console.log(`  ${name.padEnd(44)} ${t.toFixed(0).padStart(5)} s`);
  console.log(
    `  ${'tests after the installs (wall)'.padEnd(44)} ${((Date.now() - installed) / 1000).toFixed(0).padStart(5)} s`,
  );
  console.log(`  ${'total (wall)'.padEnd(44)} ${wall.toFixed(0).padStart(5)} s`);
};
process.on('exit', (code) => report(code === 0));

const install = (name, fn) => {
  const t = Date.now();
  const out = fn();
  times.push([`install: ${name}`, (Date.now() - t) / 1000]);
  return out;
};
install('node modules', ensureNode);
const py = install('Python environment', () => ensurePython(fast ? 'test' : 'train,test'));
const chromium = fast ? null : install('Chromium', ensureChromium);
if (!fast) install('PostgreSQL', ensurePostgres);
if (!fast) install('corpus voices (Flite, Festival)', ensureVoices);
install('onnxruntime-web assets', ensureOrtAssets);
installed = Date.now();

/** Run one stage; `quiet` collects its output and prints it when it ends (for stages that run beside another). */
function stage(name, cmd, args, { env = {}, quiet = false } = {}) {
  const t = Date.now();
  if (!quiet) console.log(`\n━━ ${name}`);
  return new Promise((resolve) => {
    const p = spawn(cmd, args, {
      cwd: root,
      env: { ...process.env, ...env },
      stdio: quiet ? ['ignore', 'pipe', 'pipe'] : 'inherit',
    });
    let out = '';
    if (quiet) for (const s of [p.stdout, p.stderr]) s.on('data', (d) => (out += d));
    p.on('close', (code, signal) => {
      const secs = (Date.now() - t) / 1000;
      times.push([`${name}${code === 0 ? '' : ' (failed)'}`, secs]);
      if (quiet) console.log(`\n━━ ${name} (${secs.toFixed(0)} s, beside pytest)\n${out.trimEnd()}`);
      if (code !== 0) console.error(`\n${name}: ${cmd} ${args.join(' ')} failed (exit ${code ?? signal}).`);
      resolve(code === 0);
    });
  });
}

async function typescript() {
  const quiet = { quiet: true };
  return (
    (await stage('TypeScript typecheck', 'npx', ['tsc', '--noEmit', '-p', 'tsconfig.json'], quiet)) &&
    (await stage('TypeScript unit tests (vitest)', 'npx', ['vitest', 'run', '--config', 'vitest.config.ts'], quiet)) &&
    (fast || (await stage('Browser tests: the app build', 'npm', ['run', 'build', '--silent'], quiet)))
  );
}

// Two workers, each test file on one of them (its fixtures stay per file); every worker starts its own
// PostgreSQL cluster and quick corpus.
const [python, ts] = await Promise.all([
  stage(
    'Python tests (pytest)',
    py,
    [...['-m', 'pytest', '-q', '-n', '2', '--dist', 'loadfile', 'export/tests'], ...(fast ? ['-m', 'not heavy'] : [])],
    { env: fast ? { S2M_FAST: '1' } : {} },
  ),
  typescript(),
]);
if (!python || !ts) process.exit(1);
if (fast) process.exit(0); // the fast tier stops here: no browser, no PostgreSQL, no corpus, no torch needed
const browser = await stage(
  'Browser tests (headless Chromium)',
  'npx',
  ['vitest', 'run', '--config', 'vitest.browser.config.ts'],
  {
    env: { CHROMIUM_PATH: chromium, S2M_TEST_APP_BUILT: '1' },
  },
);
process.exit(browser ? 0 : 1);
