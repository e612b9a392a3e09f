// npm run package: the npm package s2m-net-web in pkg/ (generated, gitignored) and its tarball.
//   pkg/dist    the library (Vite library mode, ESM; src/index.ts and the side-effect entry 'element') + Workers
//   pkg/types   .d.ts from tsc
//   pkg/assets  ort/ (ORT WASM), models/ (the bundled model, live mode's and the lite one), vad/ (Silero VAD): `npx s2m-net-web-assets public/`
//   pkg/bin     the assets one-liner
// Prints the JS size (gzip) against the goal, and writes pkg/s2m-net-web-<version>.tgz with `npm pack`.
import { execFileSync } from 'node:child_process';
import { copyFileSync, cpSync, mkdirSync, readdirSync, readFileSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { gzipSync } from 'node:zlib';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const pkg = join(root, 'pkg');
const app = JSON.parse(readFileSync(join(root, 'package.json'), 'utf8'));
const run = (cmd, args) => execFileSync(cmd, args, { cwd: root, stdio: 'inherit' });

rmSync(pkg, { recursive: true, force: true });
run(process.execPath, ['scripts/copy-ort.mjs']);
run(process.execPath, [
  join(root, 'node_modules/vite/bin/vite.js'),
  'build',
  '-c',
  'vite.lib.config.ts',
  '--logLevel',
  'warn',
]);
run(process.execPath, [join(root, 'node_modules/typescript/bin/tsc'), '-p', 'tsconfig.lib.json']);

mkdirSync(join(pkg, 'assets'), { recursive: true });
for (const f of ['ort', 'vad']) cpSync(join(root, 'public', f), join(pkg, 'assets', f), { recursive: true });
const manifest = JSON.parse(readFileSync(join(root, 'public/models/manifest.json'), 'utf8'));
const models = [...new Set([manifest.default, manifest.live, manifest.lite].filter(Boolean))]; // the app's, live mode's, the lite one
mkdirSync(join(pkg, 'assets/models'));
for (const f of ['manifest.json', ...models.flatMap((m) => [`${m}.onnx`, `${m}.json`])])
  copyFileSync(join(root, 'public/models', f), join(pkg, 'assets/models', f));
mkdirSync(join(pkg, 'bin'));
copyFileSync(join(root, 'scripts/package/assets.mjs'), join(pkg, 'bin/assets.mjs'));
copyFileSync(join(root, 'docs/api.md'), join(pkg, 'README.md')); // the package's page: the API and embedding guide

writeFileSync(
  join(pkg, 'package.json'),
  `${JSON.stringify(
    {
      name: 's2m-net-web',
      version: app.version,
      description: app.description,
      type: 'module',
      license: app.license ?? 'UNLICENSED',
      exports: {
        '.': { types: './types/index.d.ts', default: './dist/index.js' },
        './element': { types: './types/element/define.d.ts', default: './dist/element.js' },
        './assets/*': './assets/*',
      },
      module: './dist/index.js',
      types: './types/index.d.ts',
      sideEffects: ['./dist/element.js'],
      bin: { 's2m-net-web-assets': './bin/assets.mjs' },
      files: ['dist', 'types', 'assets', 'bin', 'README.md'],
      peerDependencies: { three: app.dependencies.three },
    },
    null,
    2,
  )}\n`,
);

// The JS a page downloads (library + Workers), without the models and WASM, and without three.js (the host's).
const js = [];
const walk = (d) => {
  for (const f of readdirSync(d)) {
    const p = join(d, f);
    if (statSync(p).isDirectory()) walk(p);
    else if (p.endsWith('.js')) js.push(p);
  }
};
walk(join(pkg, 'dist'));
const gz = js.reduce((n, p) => n + gzipSync(readFileSync(p), { level: 9 }).length, 0);
const GOAL = 250 * 1024;
console.log(
  `package JS: ${js.length} files, ${(gz / 1024).toFixed(1)} KiB gzip (goal ≤ ${GOAL / 1024} KiB beyond three.js: ${gz <= GOAL ? 'met' : 'NOT met'})`,
);
const out = execFileSync('npm', ['pack', '--silent', '--pack-destination', pkg], { cwd: pkg, encoding: 'utf8' }).trim();
console.log(`package: ${join(pkg, out.split('\n').pop())}`);
