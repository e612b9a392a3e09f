import { defineConfig, type Plugin } from 'vite';
import { ortExternWasm } from './vite.config';

// The npm package (pkg/): src/index.ts in Vite's library mode, ESM only. three.js is the host page's (a peer
// dependency, left external); onnxruntime-web and three-vrm are bundled, ORT in its build that loads its
// WASM from the assets folder instead of embedding a copy. The Workers become files of their own beside it.
// Vite writes each Worker's URL as `new URL("assets/x.js", import.meta.url)` (or, without base './', an absolute
// `/* @vite-ignore */` form that a host page's bundler skips, losing the Worker file). A host bundler (Vite,
// webpack 5, Rollup) emits the file only for a relative `./` URL, so the finished chunks get that form.
const bundlerVisibleWorkers = (): Plugin => ({
  name: 's2m-bundler-visible-workers',
  enforce: 'post',
  generateBundle(_options, bundle) {
    for (const chunk of Object.values(bundle))
      if (chunk.type === 'chunk')
        chunk.code = chunk.code.replace(
          /new URL\((?:\s*\/\* @vite-ignore \*\/)?\s*"(?:\.?\/)?(assets\/[\w.-]+\.js)",\s*(?:"" \+ )?import\.meta\.url\s*\)/g,
          'new URL("./$1", import.meta.url)',
        );
  },
});

export default defineConfig({
  base: './',
  publicDir: false,
  plugins: [bundlerVisibleWorkers()],
  resolve: ortExternWasm,
  worker: { format: 'es' },
  build: {
    outDir: 'pkg/dist',
    emptyOutDir: true,
    target: 'es2022',
    minify: true,
    lib: { entry: { index: 'src/index.ts', element: 'src/element/define.ts' }, formats: ['es'] },
    rollupOptions: { external: [/^three($|\/)/] },
  },
});
