import { defaultClientConditions, defineConfig } from 'vite';

// COOP/COEP make the page cross-origin isolated, so onnxruntime-web can run
// two WASM threads (SharedArrayBuffer). Static hosts must send them too.
const isolation = {
  'Cross-Origin-Opener-Policy': 'same-origin',
  'Cross-Origin-Embedder-Policy': 'require-corp',
};

// ORT's own wasm + glue are served from public/ort/ (scripts/copy-ort.mjs); this condition picks the ORT build
// that does not embed a second copy. The package's build (vite.lib.config.ts) uses it too.
export const ortExternWasm = { conditions: ['onnxruntime-web-use-extern-wasm', ...defaultClientConditions] };

export default defineConfig({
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
