import { describe, expect, it } from 'vitest';
import { cacheControl } from '../../vite.config';

describe('what npm start lets a browser keep', () => {
  it('content-hashed bundles for a year without asking; pages, models, WASM and samples revalidated', () => {
    expect(cacheControl('/assets/client-Be41Nhjp.js')).toBe('public, max-age=31536000, immutable');
    expect(cacheControl('/assets/features.worker-BopJY1eV.js')).toBe('public, max-age=31536000, immutable');
    for (const p of [
      '/',
      '/index.html',
      '/models/s2m-conv-gan.onnx',
      '/models/manifest.json',
      '/ort/ort-wasm-simd-threaded.wasm',
      '/samples/conversation.ogg',
      '/assets/',
    ])
      expect(cacheControl(p), p).toBe('no-cache');
  });
});
