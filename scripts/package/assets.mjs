#!/usr/bin/env node
// s2m-net-web-assets <folder>: copies the package's runtime assets (onnxruntime-web's WASM, the bundled model,
// the Silero VAD model) into the folder the page is served from, e.g. `npx s2m-net-web-assets public/` in a Vite
// project. The element and the client then find them beside the page (ort/, models/, vad/), or under the URL
// given to the element's `assets` attribute.
import { cpSync, existsSync, mkdirSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const dest = process.argv[2];
if (!dest || dest === '--help' || dest === '-h') {
  console.error('usage: s2m-net-web-assets <folder the page is served from>   (e.g. public/)');
  process.exit(dest ? 0 : 2);
}
const from = join(dirname(fileURLToPath(import.meta.url)), '..', 'assets');
if (!existsSync(from)) {
  console.error(`s2m-net-web-assets: ${from} is missing; reinstall the package.`);
  process.exit(1);
}
mkdirSync(resolve(dest), { recursive: true });
for (const folder of ['ort', 'models', 'vad'])
  cpSync(join(from, folder), join(resolve(dest), folder), { recursive: true });
console.log(`s2m-net-web-assets: ort/, models/ and vad/ copied into ${resolve(dest)}`);
