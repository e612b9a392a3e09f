/// <reference lib="webworker" />
import { featureConfig } from '../contracts';
import type { FromFeatures, ToFeatures } from '../inference/protocol';
import { extractFeatures } from './extract';

const scope = self as unknown as DedicatedWorkerGlobalScope;
const post = (m: FromFeatures, t: Transferable[] = []) => scope.postMessage(m, t);

scope.onmessage = (e: MessageEvent<ToFeatures>) => {
  const { id, samples } = e.data;
  try {
    const t0 = performance.now();
    const f = extractFeatures(samples, featureConfig, (done, total) => post({ type: 'progress', id, done, total }));
    post({ type: 'features', id, frames: f.frames, dim: f.dim, data: f.data, ms: performance.now() - t0 }, [f.data.buffer]);
  } catch (err) {
    post({ type: 'error', id, message: (err as Error).message });
  }
};
