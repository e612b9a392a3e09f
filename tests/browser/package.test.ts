/**
 * The npm package as a user meets it: `npm run package` (pkg/s2m-net-web-<version>.tgz), the tarball installed
 * into a scratch Vite project with three.js, its assets copied by the one-liner, the project type-checked against
 * the package's .d.ts and built, and the built page (a plain static host) generating motion with the element and
 * with the client API.
 */
import { execFileSync } from 'node:child_process';
import { cpSync, mkdirSync, mkdtempSync, readdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import type { Browser } from 'playwright-core';
import { afterAll, beforeAll, expect, it } from 'vitest';
import { launchChromium } from './harness';
import { type StaticServer, serveStatic } from './static-server';

const root = process.cwd();
const app = JSON.parse(readFileSync(join(root, 'package.json'), 'utf8'));
let dir = '';
let server: StaticServer;
let plain: StaticServer;
let browser: Browser;

/** The API example of docs/api.md (the ts block after its api-example marker), exactly as a reader copies it. */
function readmeExample(): string {
  const m = readFileSync(join(root, 'docs/api.md'), 'utf8').match(/<!-- api-example[^>]*-->\n```ts\n([\s\S]*?)```/);
  if (!m) throw new Error('docs/api.md has no api-example block');
  return m[1];
}

function sh(cmd: string, args: string[], cwd: string): string {
  try {
    return execFileSync(cmd, args, { cwd, encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'], timeout: 300_000 });
  } catch (e) {
    const x = e as { stdout?: string; stderr?: string; message: string };
    throw new Error(`${cmd} ${args.join(' ')} failed in ${cwd}:\n${x.stdout ?? ''}${x.stderr ?? ''}`);
  }
}

beforeAll(async () => {
  const built = sh(process.execPath, ['scripts/build-package.mjs'], root);
  console.log(
    built
      .split('\n')
      .filter((l) => l.startsWith('package'))
      .join('\n'),
  );
  const tgz = readdirSync(join(root, 'pkg')).find((f) => f.endsWith('.tgz'))!;
  dir = mkdtempSync(join(tmpdir(), 's2m-package-'));
  writeFileSync(
    join(dir, 'package.json'),
    JSON.stringify({
      name: 'scratch',
      private: true,
      type: 'module',
      dependencies: { 's2m-net-web': `file:${join(root, 'pkg', tgz)}`, three: app.dependencies.three },
      devDependencies: {
        vite: app.devDependencies.vite,
        typescript: app.devDependencies.typescript,
        '@types/three': app.devDependencies['@types/three'],
      },
    }),
  );
  sh('npm', ['install', '--prefer-offline', '--no-audit', '--no-fund', '--loglevel=error'], dir);
  sh('npx', ['s2m-net-web-assets', 'public'], dir); // the documented one-liner
  mkdirSync(join(dir, 'public/samples'));
  for (const f of ['conversation.ogg', 'conversation.txt'])
    cpSync(join(root, 'public/samples', f), join(dir, 'public/samples', f));
  writeFileSync(
    join(dir, 'index.html'),
    `<!doctype html><html><head><meta charset="utf-8"><link rel="icon" href="data:,"></head><body>
<s2m-conversation id="el" src="samples/conversation.ogg" labels="samples/conversation.txt"></s2m-conversation>
<script type="module" src="./main.ts"></script></body></html>`,
  );
  writeFileSync(join(dir, 'api.ts'), readmeExample());
  writeFileSync(
    join(dir, 'main.ts'),
    `import 's2m-net-web/element';
import { show } from './api';

const w = window as unknown as { motionFrames: number; apiFrames: number; errors: string[] };
w.errors = [];
const el = document.querySelector('s2m-conversation')!; // typed: S2MConversation, its events typed too
el.addEventListener('motion', (e) => { w.motionFrames = e.detail.frames; });
el.addEventListener('error', (e) => w.errors.push(e.detail.message));

const canvas = document.body.appendChild(document.createElement('canvas'));
const player = document.body.appendChild(document.createElement('audio'));
show(canvas, player).then((clip) => (w.apiFrames = clip.frames), (e) => w.errors.push(String(e)));

`,
  );
  writeFileSync(
    join(dir, 'tsconfig.json'),
    JSON.stringify({
      compilerOptions: {
        target: 'ES2022',
        module: 'ESNext',
        moduleResolution: 'Bundler',
        lib: ['ES2022', 'DOM'],
        strict: true,
        noEmit: true,
        skipLibCheck: false,
        types: [],
      },
      include: ['main.ts', 'api.ts'],
    }),
  );
  // A page with no bundler at all: an import map for three.js, one module script, the element.
  writeFileSync(
    join(dir, 'plain.html'),
    `<!doctype html><html><head><meta charset="utf-8"><link rel="icon" href="data:,">
<script type="importmap">{"imports": {"three": "./node_modules/three/build/three.module.js",
  "three/examples/jsm/": "./node_modules/three/examples/jsm/"}}</script></head><body>
<s2m-conversation src="public/samples/conversation.ogg" labels="public/samples/conversation.txt" assets="public/">
</s2m-conversation>
<script type="module">
  import './node_modules/s2m-net-web/dist/element.js';
  window.errors = [];
  const el = document.querySelector('s2m-conversation');
  el.addEventListener('motion', (e) => { window.motionFrames = e.detail.frames; window.apiFrames = e.detail.frames; });
  el.addEventListener('error', (e) => window.errors.push(e.detail.message));
</script></body></html>`,
  );
  sh('npx', ['tsc', '-p', '.'], dir); // the package's types check a user's code
  sh('npx', ['vite', 'build', '--logLevel', 'warn'], dir);
  server = await serveStatic(join(dir, 'dist'));
  plain = await serveStatic(dir);
  browser = await launchChromium();
}, 600_000);

afterAll(async () => {
  await browser?.close();
  server?.close();
  plain?.close();
  if (dir) rmSync(dir, { recursive: true, force: true });
});

async function generated(url: string): Promise<{ motionFrames: number; apiFrames: number; errors: string[] }> {
  const page = await browser.newPage();
  const errors: string[] = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(url);
  await page.waitForFunction(
    () => {
      const w = window as unknown as { motionFrames?: number; apiFrames?: number; errors: string[] };
      return (w.motionFrames && w.apiFrames) || w.errors.length > 0;
    },
    null,
    { timeout: 150_000 },
  );
  const got = await page.evaluate(() => {
    const w = window as unknown as { motionFrames: number; apiFrames: number; errors: string[] };
    return { motionFrames: w.motionFrames, apiFrames: w.apiFrames, errors: w.errors };
  });
  await page.close();
  return { ...got, errors: [...got.errors, ...errors] };
}

it('installed from its tarball into a Vite project, the element and the API generate motion', async () => {
  const got = await generated(server.url);
  expect(got.errors).toEqual([]);
  expect(got.motionFrames).toBeGreaterThan(900); // 34.6 s at 30 fps
  expect(got.apiFrames).toBe(got.motionFrames);
}, 200_000);

it('without a bundler: an import map for three.js and one module script', async () => {
  const got = await generated(`${plain.url}plain.html`);
  expect(got.errors).toEqual([]);
  expect(got.motionFrames).toBeGreaterThan(900);
}, 200_000);
