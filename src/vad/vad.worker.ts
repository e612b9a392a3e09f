/// <reference lib="webworker" />
/** Runs Silero VAD over one 16 kHz recording and returns per-frame speech probabilities. */
import { createVadSession, type VadSession } from '../inference/ort';

export type ToVad = { type: 'run'; id: number; modelUrl: string; wasmPaths: string; samples: Float32Array };
export type FromVad =
  | { type: 'progress'; id: number; done: number; total: number }
  | { type: 'probs'; id: number; probs: Float32Array }
  | { type: 'error'; id: number; message: string };

const scope = self as unknown as DedicatedWorkerGlobalScope;
let session: Promise<VadSession> | null = null;

scope.onmessage = async (e: MessageEvent<ToVad>) => {
  const m = e.data;
  try {
    session ??= fetch(m.modelUrl).then(async (r) => {
      if (!r.ok)
        throw new Error(
          `The voice-activity model ${m.modelUrl} is missing (HTTP ${r.status}); run \`npm run build\` to copy it into public/vad/.`,
        );
      return createVadSession(new Uint8Array(await r.arrayBuffer()), { numThreads: 1, wasmPaths: m.wasmPaths });
    });
    const s = await session;
    const probs = await s.probabilities(m.samples, (done, total) =>
      scope.postMessage({ type: 'progress', id: m.id, done, total } satisfies FromVad),
    );
    scope.postMessage({ type: 'probs', id: m.id, probs } satisfies FromVad, [probs.buffer]);
  } catch (err) {
    session = null;
    scope.postMessage({ type: 'error', id: m.id, message: (err as Error).message } satisfies FromVad);
  }
};
