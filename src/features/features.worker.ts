/// <reference lib="webworker" />
import { featureConfig } from '../contracts';
import { extractFrameRange } from './extract';
import type { FromFeatures, ToFeatures } from './protocol';

const scope = self as unknown as DedicatedWorkerGlobalScope;
const post = (m: FromFeatures, t: Transferable[] = []) => scope.postMessage(m, t);

scope.onmessage = (e: MessageEvent<ToFeatures>) => {
  const { id, samples, offset, total, k0, k1 } = e.data;
  try {
    const t0 = performance.now();
    // In slices of 1024 frames, so that progress reaches the page.
    const parts = [];
    for (let a = k0; a < k1; a += 1024) {
      parts.push(extractFrameRange(samples, offset, total, a, Math.min(k1, a + 1024), featureConfig));
      post({ type: 'progress', id, done: Math.min(k1, a + 1024) - k0, total: k1 - k0 });
    }
    const data = new Float32Array(parts.reduce((n, p) => n + p.data.length, 0));
    let o = 0;
    for (const p of parts) {
      data.set(p.data, o);
      o += p.data.length;
    }
    const f = { frames: k1 - k0, dim: featureConfig.names.length, data };
    post({ type: 'features', id, frames: f.frames, dim: f.dim, data: f.data, ms: performance.now() - t0 }, [
      f.data.buffer,
    ]);
  } catch (err) {
    post({ type: 'error', id, message: (err as Error).message });
  }
};
