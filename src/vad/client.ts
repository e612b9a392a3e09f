/** Page side of the VAD Workers (one per core, up to 2): speech probabilities of 16 kHz recordings, then speaker segments. */
import { featureConfig } from '../contracts';
import type { Segment } from '../motion/marking';
import { speechSegments } from './segments';
import type { FromVad, ToVad } from './vad.worker';

export class VadClient {
  private workers: Worker[] = [];
  private nextId = 1;

  constructor(private readonly baseUrl: string) {}

  private worker(i: number): Worker {
    const n = Math.max(1, Math.min(2, globalThis.navigator?.hardwareConcurrency ?? 1));
    while (this.workers.length < n)
      this.workers.push(new Worker(new URL('./vad.worker.ts', import.meta.url), { type: 'module' }));
    return this.workers[i % this.workers.length];
  }

  probabilities(
    samples: Float32Array,
    onProgress?: (done: number, total: number) => void,
    slot = 0,
  ): Promise<Float32Array> {
    const w = this.worker(slot);
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      const on = (e: MessageEvent<FromVad>) => {
        const m = e.data;
        if (m.id !== id) return;
        if (m.type === 'progress') onProgress?.(m.done, m.total);
        else {
          w.removeEventListener('message', on);
          if (m.type === 'probs') resolve(m.probs);
          else reject(new Error(m.message));
        }
      };
      w.addEventListener('message', on);
      const copy = samples.slice();
      const msg: ToVad = {
        type: 'run',
        id,
        modelUrl: new URL('vad/silero_vad_v5.onnx', this.baseUrl).href,
        wasmPaths: new URL('ort/', this.baseUrl).href,
        samples: copy,
      };
      w.postMessage(msg, [copy.buffer]);
    });
  }

  /** Segments of each interlocutor from their own recording (16 kHz), tracks spread over the Workers; progress in [0, 1]. */
  async turns(tracks: Float32Array[], onProgress?: (fraction: number) => void): Promise<Segment[]> {
    const done = tracks.map(() => 0);
    const total = tracks.reduce((n, t) => n + t.length, 0) || 1;
    const per = await Promise.all(
      tracks.map((t, who) =>
        this.probabilities(
          t,
          (d, n) => {
            done[who] = (d / n) * t.length;
            onProgress?.(done.reduce((a, b) => a + b, 0) / total);
          },
          who,
        ).then((p) => speechSegments(p, who, t.length / featureConfig.sampleRate)),
      ),
    );
    return per.flat();
  }
}
