/** Typed messages between the page and the inference Worker. */
import type { ModelMeta } from '../model/meta';

export type ToInference =
  | ({ type: 'load'; wasmPaths?: string; numThreads: number } & ModelUrls)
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
      /** The take (noise seed, a uint32) of a generator with a noise input; 0 when absent. */
      take?: number;
      /** false: the first run is a whole batch too (the Worker does not serve the recording's first windows). */
      quickFirst?: boolean;
    }
  | { type: 'cancel'; id: number }
  /**
   * A port for live mode's Worker: single windows on request (LiveWindowRequest), answered on the same port, by the
   * loaded model or by `live`, a generator of its own (a causal one: src/model/meta.ts liveLookahead).
   */
  | { type: 'attach'; port: MessagePort; live?: ModelUrls };

export type ModelUrls = { modelUrl: string; metaUrl: string };

/**
 * Live mode: one window of raw features [WINDOW × 33] and marking [WINDOW × 3] → normalised motion. `first`: the
 * absolute frame of its row 0 (negative before the stream's frame WINDOW), for a generator's noise (take 0).
 */
export type LiveWindowRequest = { id: number; speech: Float32Array; marking: Float32Array; first?: number };
/** id 0 comes first: the metadata of the generator that answers (or why it could not be loaded). */
export type LiveWindowReply =
  { id: number; motion: Float32Array } | { id: number; error: string } | { id: 0; meta: ModelMeta };

export type FromInference =
  | { type: 'ready'; meta: ModelMeta; threads: number; warmupMs: number }
  | { type: 'windows'; id: number; first: number; count: number; total: number; starts: number[]; data: Float32Array }
  | { type: 'done'; id: number; ms: number; windows: number }
  | { type: 'cancelled'; id: number }
  | { type: 'error'; id?: number; message: string };
