import { defaultClientConditions, defineConfig, type Plugin } from 'vite';

// COOP/COEP make the page cross-origin isolated, so onnxruntime-web can run
// two WASM threads (SharedArrayBuffer). Static hosts must send them too.
const isolation = {
  'Cross-Origin-Opener-Policy': 'same-origin',
  'Cross-Origin-Embedder-Policy': 'require-corp',
};

// ORT's own wasm + glue are served from public/ort/ (scripts/copy-ort.mjs); this condition picks the ORT build
// that does not embed a second copy. The package's build (vite.lib.config.ts) uses it too.
export const ortExternWasm = { conditions: ['onnxruntime-web-use-extern-wasm', ...defaultClientConditions] };

/**
 * How long a browser may keep what `npm start` serves: Vite's content-hashed bundles (assets/) never change under
 * their name, so a repeat visit takes them without asking; everything else (pages, the model, ORT's WASM, the VAD,
 * the samples) is revalidated (a 304 when unchanged), so a new model or build is seen on the next load.
 */
export function cacheControl(path: string): string {
  return /^\/assets\/[^/]+-[A-Za-z0-9_-]{8,}\.[a-z0-9]+$/.test(path)
    ? 'public, max-age=31536000, immutable'
    : 'no-cache';
}

const caching = (): Plugin => ({
  name: 's2m-cache-control',
  configurePreviewServer(server) {
    server.middlewares.use((req, res, next) => {
      res.setHeader('Cache-Control', cacheControl(new URL(req.url ?? '/', 'http://x').pathname));
      next();
    });
  },
});

export default defineConfig({
  plugins: [caching()],
  root: 'web',
  publicDir: '../public',
  base: './',
  resolve: ortExternWasm,
  worker: { format: 'es' },
  build: {
    outDir: '../dist',
    emptyOutDir: true,
    target: 'es2022',
    chunkSizeWarningLimit: 2000,
    rollupOptions: {
      input: {
        main: 'web/index.html',
        bench: 'web/bench.html',
        embed: 'web/embed.html',
        study: 'web/study.html',
        studyRender: 'web/study-render.html',
        element: 'web/element.html',
        live: 'web/live.html',
      },
    },
  },
  server: { headers: isolation, port: 5173 },
  preview: { headers: isolation, port: 4173 },
});
