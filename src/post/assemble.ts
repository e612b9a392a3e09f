/**
 * Generator windows → one continuous motion clip: split into interlocutors,
 * Algorithm 1 per interlocutor, Savitzky–Golay per channel, trim to the
 * recording, denormalise to degrees. Parameters come from the model metadata.
 */
import { CHANNELS, MOTION_DIM, PEOPLE } from '../contracts';
import type { ModelMeta } from '../model/meta';
import { denormalize, type MotionClip } from '../motion/clip';
import { concatenate, crossfadeInto } from './concat';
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
  const norm =
    join === 'crossfade'
      ? crossfadeAll(win, nWindows, T, overlap, joinedFrames, savgolWindow, savgolOrder)
      : algorithm1PerPerson(win, nWindows, T, overlap, concatEpsilon, joinedFrames, savgolWindow, savgolOrder);
  const n = Math.min(frames, joinedFrames);
  return {
    frames: n,
    data: denormalize(norm.subarray(0, n * MOTION_DIM), meta.motionRange.min, meta.motionRange.max, true),
  };
}

/**
 * The crossfade treats every channel alike, so all 132 are joined and smoothed at once, in the windows' own
 * layout: the same numbers as one interlocutor at a time, without splitting and merging them.
 */
function crossfadeAll(
  win: (w: number) => Float32Array,
  nWindows: number,
  T: number,
  overlap: number,
  joinedFrames: number,
  savgolWindow: number,
  savgolOrder: number,
): Float32Array {
  const joined = new Float32Array(joinedFrames * MOTION_DIM);
  joined.set(win(0));
  for (let w = 1, end = T; w < nWindows; w++, end += T - overlap)
    crossfadeInto(joined, MOTION_DIM, end - overlap, win(w), overlap);
  return savgol(joined, joinedFrames, MOTION_DIM, savgolWindow, savgolOrder);
}

/** Algorithm 1 picks each interlocutor's join frame from their own 44 channels: one interlocutor at a time. */
function algorithm1PerPerson(
  win: (w: number) => Float32Array,
  nWindows: number,
  T: number,
  overlap: number,
  concatEpsilon: number,
  joinedFrames: number,
  savgolWindow: number,
  savgolOrder: number,
): Float32Array {
  const norm = new Float32Array(joinedFrames * MOTION_DIM);
  for (let p = 0; p < PEOPLE; p++) {
    const series = Array.from({ length: nWindows }, (_, w) => {
      const d = new Float32Array(T * CHANNELS);
      const x = win(w);
      for (let t = 0; t < T; t++)
        d.set(x.subarray(t * MOTION_DIM + p * CHANNELS, t * MOTION_DIM + (p + 1) * CHANNELS), t * CHANNELS);
      return { frames: T, channels: CHANNELS, data: d };
    });
    const joined = concatenate(series, overlap, concatEpsilon, 'algorithm1');
    const smooth = savgol(joined.data, joined.frames, CHANNELS, savgolWindow, savgolOrder);
    for (let t = 0; t < joinedFrames; t++)
      norm.set(smooth.subarray(t * CHANNELS, (t + 1) * CHANNELS), t * MOTION_DIM + p * CHANNELS);
  }
  return norm;
}
