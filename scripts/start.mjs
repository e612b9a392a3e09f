// `npm start`: install node modules if needed, build the app with the bundled
// model, serve it (COOP/COEP on, so inference runs on 2 threads) and print the URL.
import { ensureNode, ensureOrtAssets, run } from './setup.mjs';

ensureNode();
ensureOrtAssets();
run('npx', ['vite', 'build', '--logLevel', 'warn']);
const { preview } = await import('vite');
const server = await preview({ configFile: 'vite.config.ts' });
const url = server.resolvedUrls?.local[0] ?? 'http://localhost:4173/';
console.log(`\nS2M-Net Web is running at ${url}\n(open it in Chrome, Edge or Firefox; Ctrl+C stops the server)`);
