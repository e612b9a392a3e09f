// onnxruntime-web (WASM, in Node: the same kernels as the browser) speed of the
// float32 bundled model vs its int8 dynamic quantization written by
// `python -m s2m.tools.quantize` (test-output/quant/). Prints ms per window.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { root } from './setup.mjs';

const ort = await import('onnxruntime-web');
ort.env.wasm.numThreads = 1;
const name = JSON.parse(readFileSync(join(root, 'public/models/manifest.json'), 'utf8')).default;
const models = {
  float32: join(root, 'public/models', `${name}.onnx`),
  int8: join(root, 'test-output/quant', `${name}-int8.onnx`),
};
const B = 8;
const speech = new ort.Tensor(
  'float32',
  new Float32Array(B * 120 * 33).map((_, i) => Math.sin(i)),
  [B, 120, 33],
);
const marking = new ort.Tensor('float32', new Float32Array(B * 120 * 3), [B, 120, 3]);
// a generator with a noise input (metadata sizes.noise) gets it too: its values do not change the timing
const channels = JSON.parse(readFileSync(join(root, 'public/models', `${name}.json`), 'utf8')).sizes.noise ?? 0;
const feeds = { speech, marking };
if (channels) feeds.noise = new ort.Tensor('float32', new Float32Array(B * 120 * channels), [B, 120, channels]);
for (const [label, path] of Object.entries(models)) {
  const s = await ort.InferenceSession.create(readFileSync(path), { executionProviders: ['wasm'] });
  await s.run(feeds);
  const t0 = performance.now();
  for (let i = 0; i < 5; i++) await s.run(feeds);
  console.log(
    `${label}: ${((performance.now() - t0) / (5 * B)).toFixed(2)} ms per window (onnxruntime-web WASM, 1 thread, batch ${B})`,
  );
}
