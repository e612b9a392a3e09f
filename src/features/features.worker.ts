/// <reference lib="webworker" />
import { featureConfig } from '../contracts';
import { RangeExtractor } from './extract';
import { scaleInPlace } from './level';
import type { FromFeatures, ToFeatures } from './protocol';

const scope = self as unknown as DedicatedWorkerGlobalScope;
const post = (m: FromFeatures, t: Transferable[] = []) => scope.postMessage(m, t);

scope.onmessage = (e: MessageEvent<ToFeatures>) => {
  const { id, samples, gain, offset, total, k0, k1 } = e.data;
  try {
    const t0 = performance.now();
    // A shared buffer is the page's: scale a copy. A transferred range is this Worker's own.
    const own = typeof SharedArrayBuffer === 'undefined' || !(samples.buffer instanceof SharedArrayBuffer);
    const x = gain === 1 ? samples : scaleInPlace(own ? samples : samples.slice(), gain);
    const r = new RangeExtractor(x, offset, total, featureConfig);
    const frames = r.frameCount(k0, k1);
    const data = new Float32Array(frames * r.dim);
    // In slices of 1024 frames, so that progress reaches the page.
    for (let a = 0; a < frames; a += 1024) {
      const b = Math.min(frames, a + 1024);
      r.rows(k0 + a, k0 + b, data, a);
      post({ type: 'progress', id, done: b, total: k1 - k0 });
    }
    post({ type: 'features', id, frames: k1 - k0, dim: r.dim, data, ms: performance.now() - t0 }, [data.buffer]);
  } catch (err) {
    post({ type: 'error', id, message: (err as Error).message });
  }
};
