/** Typed messages between the page and a feature Worker (src/features/features.worker.ts). */

/**
 * Frames [k0, k1) of a recording of `total` samples; `samples` starts at sample `offset`. `gain`: the float32
 * factor the samples are scaled by before their features (src/features/level.ts).
 */
export type ToFeatures = {
  type: 'extract';
  id: number;
  samples: Float32Array;
  gain: number;
  offset: number;
  total: number;
  k0: number;
  k1: number;
};

export type FromFeatures =
  | { type: 'progress'; id: number; done: number; total: number }
  | { type: 'features'; id: number; frames: number; dim: number; data: Float32Array; ms: number }
  | { type: 'error'; id: number; message: string };
