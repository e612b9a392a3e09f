/** Typed messages between the page and the inference Worker. */
import type { ModelMeta } from '../model/meta';

export type ToInference =
  | { type: 'load'; modelUrl: string; metaUrl: string; wasmPaths?: string; numThreads: number }
  /**
   * `features` ([frames × 33], raw) come once per recording, with a `recording` number; later generations for the
   * same recording leave them out and the Worker reuses its normalised copy.
   */
  | {
      type: 'generate';
      id: number;
      recording?: number;
      features?: Float32Array;
      frames: number;
      marking: Float32Array;
      starts?: number[];
    }
  | { type: 'cancel'; id: number };

export type FromInference =
  | { type: 'ready'; meta: ModelMeta; threads: number; warmupMs: number }
  | { type: 'windows'; id: number; first: number; count: number; total: number; starts: number[]; data: Float32Array }
  | { type: 'done'; id: number; ms: number; windows: number }
  | { type: 'cancelled'; id: number }
  | { type: 'error'; id?: number; message: string };
