/** Page side of the VAD Worker: speech probabilities of a 16 kHz recording, then speaker segments. */
import type { Segment } from '../motion/marking';
import { speechSegments } from './segments';
import type { FromVad, ToVad } from './vad.worker';

export class VadClient {
  private worker: Worker | null = null;
  private nextId = 1;

  constructor(private readonly baseUrl: string) {}

  probabilities(samples: Float32Array, onProgress?: (done: number, total: number) => void): Promise<Float32Array> {
    this.worker ??= new Worker(new URL('./vad.worker.ts', import.meta.url), { type: 'module' });
    const w = this.worker;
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
      const msg: ToVad = { type: 'run', id, modelUrl: new URL('vad/silero_vad_v5.onnx', this.baseUrl).href, wasmPaths: new URL('ort/', this.baseUrl).href, samples: copy };
      w.postMessage(msg, [copy.buffer]);
    });
  }

  /** Segments of interlocutor `who` from their own recording (16 kHz). */
  async segments(samples: Float32Array, who: number, onProgress?: (done: number, total: number) => void): Promise<Segment[]> {
    const probs = await this.probabilities(samples, onProgress);
    return speechSegments(probs, who, samples.length / 16000);
  }
}
