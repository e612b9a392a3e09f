/** A motion clip: 132 channels (degrees) at 30 fps, with denormalisation and sampling. */
import { S2MUsageError } from '../api/usage-error';
import { CHANNELS, FPS, MOTION_DIM, PEOPLE } from '../contracts';
/** Life of a whole clip: face [frames × 3 × 7], breath [frames × 3] in [0, 1], saccade [frames × 3 × 2] degrees. */
export interface Life {
  frames: number;
  face: Float32Array;
  breath: Float32Array;
  saccade: Float32Array;
}

export interface MotionClip {
  frames: number;
  data: Float32Array; // [frames × 132] degrees, the generator's output after post-processing
  /** Face and idle life added on top (src/motion/life.ts): mouths, blinks, breathing, saccades. */
  life?: Life;
  /** Who speaks in each frame [frames × 3] (1 speaking, 0 listening): the marking the motion follows. */
  marking?: Float32Array;
}

/**
 * Throws an S2MUsageError unless `clip` is a motion clip whose data and marking fit its frames: a clip put together
 * by hand, or given another recording's marking, is refused before it is shown.
 */
export function checkClip(clip: MotionClip, call = 'Stage.setMotion'): void {
  const fix =
    'Pass the clip a generation resolved with (await recording.generate(segments).done): it carries its marking.';
  if (
    typeof clip !== 'object' ||
    !Number.isInteger(clip.frames) ||
    clip.frames < 0 ||
    !(clip.data instanceof Float32Array)
  )
    throw new S2MUsageError(call, 'this is not a motion clip ({ frames, data: Float32Array })', fix);
  if (clip.data.length < clip.frames * MOTION_DIM)
    throw new S2MUsageError(
      call,
      `the clip has ${clip.frames} frames but data for ${Math.floor(clip.data.length / MOTION_DIM)} (${MOTION_DIM} channels a frame)`,
      fix,
    );
  if (clip.marking && clip.marking.length !== clip.frames * PEOPLE)
    throw new S2MUsageError(
      call,
      `the clip has ${clip.frames} frames but its marking ${clip.marking.length / PEOPLE} (another recording's marking?)`,
      fix,
    );
}

/** Model output in [0, 1] → degrees with the per-channel range of the model metadata. */
export function denormalize(
  norm: Float32Array,
  min: ArrayLike<number>,
  max: ArrayLike<number>,
  inPlace = false,
): Float32Array {
  const out = inPlace ? norm : new Float32Array(norm.length);
  const lo = Float64Array.from({ length: MOTION_DIM }, (_, c) => min[c]);
  const span = Float64Array.from({ length: MOTION_DIM }, (_, c) => max[c] - min[c]);
  for (let row = 0; row < norm.length; row += MOTION_DIM) {
    const n = Math.min(MOTION_DIM, norm.length - row);
    for (let c = 0; c < n; c++) out[row + c] = lo[c] + norm[row + c] * span[c];
  }
  return out;
}

/** Interlocutor p's 44 channels at time t (seconds), linearly interpolated between frames. */
export function sampleClip(
  clip: MotionClip,
  p: number,
  t: number,
  out: Float32Array = new Float32Array(CHANNELS),
): Float32Array {
  const f = Math.max(0, Math.min(clip.frames - 1, t * FPS));
  const k = Math.floor(f);
  const k1 = Math.min(clip.frames - 1, k + 1);
  const u = f - k;
  const a = k * MOTION_DIM + p * CHANNELS;
  const b = k1 * MOTION_DIM + p * CHANNELS;
  for (let c = 0; c < CHANNELS; c++) out[c] = clip.data[a + c] * (1 - u) + clip.data[b + c] * u;
  return out;
}
