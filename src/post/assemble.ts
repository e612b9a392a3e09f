/**
 * Generator windows → one continuous motion clip: joined (the crossfade on all
 * channels at once, or Algorithm 1 per interlocutor), Savitzky–Golay per
 * channel, trimmed to the recording, denormalised to degrees. Parameters come
 * from the model metadata.
 */
import { CHANNELS, MOTION_DIM, PEOPLE } from '../contracts';
import type { ModelMeta } from '../model/meta';
import { denormalize, type MotionClip } from '../motion/clip';
import { concatenate } from './concat';
import { savgol } from './savgol';

/**
 * windows: [n × T × 132] normalised model outputs, in window order (window i
 * starts at frame i·hop), either concatenated or one array per window (the
 * window cache's, not copied). Returns the clip of `frames` frames.
 */
export function assembleMotion(
  windows: Float32Array | readonly Float32Array[],
  nWindows: number,
  frames: number,
  meta: ModelMeta,
): MotionClip {
  const T = meta.io.windowFrames;
  const { overlap, concatEpsilon, savgolWindow, savgolOrder } = meta.post;
  const join = meta.post.join ?? 'algorithm1';
  if (T - meta.io.inferenceHop !== overlap)
    throw new Error('model metadata: windowFrames − inferenceHop must equal post.overlap');
  const joinedFrames = (nWindows - 1) * (T - overlap) + T;
  const win = (w: number): Float32Array =>
    windows instanceof Float32Array ? windows.subarray(w * T * MOTION_DIM, (w + 1) * T * MOTION_DIM) : windows[w];
  const smooth = (x: Float32Array, channels: number) => savgol(x, joinedFrames, channels, savgolWindow, savgolOrder);
  let norm: Float32Array;
  if (join === 'crossfade') {
    // every channel alike: all 132 joined and smoothed at once, in the windows' own layout (the same numbers as one
    // interlocutor at a time, without splitting and merging them)
    const all = Array.from({ length: nWindows }, (_, w) => ({ frames: T, channels: MOTION_DIM, data: win(w) }));
    norm = smooth(concatenate(all, overlap, concatEpsilon, join).data, MOTION_DIM);
  } else {
    // Algorithm 1 picks each interlocutor's join frame from their own 44 channels: one interlocutor at a time
    norm = new Float32Array(joinedFrames * MOTION_DIM);
    for (let p = 0; p < PEOPLE; p++) {
      const series = Array.from({ length: nWindows }, (_, w) => {
        const d = new Float32Array(T * CHANNELS);
        const x = win(w);
        for (let t = 0; t < T; t++)
          d.set(x.subarray(t * MOTION_DIM + p * CHANNELS, t * MOTION_DIM + (p + 1) * CHANNELS), t * CHANNELS);
        return { frames: T, channels: CHANNELS, data: d };
      });
      const one = smooth(concatenate(series, overlap, concatEpsilon, join).data, CHANNELS);
      for (let t = 0; t < joinedFrames; t++)
        norm.set(one.subarray(t * CHANNELS, (t + 1) * CHANNELS), t * MOTION_DIM + p * CHANNELS);
    }
  }
  const n = Math.min(frames, joinedFrames);
  return {
    frames: n,
    data: denormalize(norm.subarray(0, n * MOTION_DIM), meta.motionRange.min, meta.motionRange.max, true),
  };
}
