/**
 * Window planning for inference: windows of 120 frames start every 90 (overlap
 * 30); the last one is padded (features by repeating nothing: zeros after
 * normalisation, i.e. the training mean; marking by zeros) and the joined
 * result is trimmed to the recording's length.
 */

/** Start frames of the windows covering `frames` frames. */
export function planWindows(frames: number, window: number, hop: number): number[] {
  if (frames <= 0) throw new Error('planWindows: no frames');
  const starts = [0];
  while (starts[starts.length - 1] + window < frames) starts.push(starts[starts.length - 1] + hop);
  return starts;
}

/** Frames covered by the joined windows (≥ frames). */
export function plannedLength(starts: number[], window: number): number {
  return starts[starts.length - 1] + window;
}

/**
 * Copy rows [start, start + window) of a [frames × dim] matrix into out at
 * row offset 0, zero-filling rows past the end.
 */
export function sliceWindow(
  src: Float32Array,
  frames: number,
  dim: number,
  start: number,
  window: number,
  out: Float32Array,
  outOffset = 0,
): void {
  const n = Math.max(0, Math.min(window, frames - start));
  out.set(src.subarray(start * dim, (start + n) * dim), outOffset);
  out.fill(0, outOffset + n * dim, outOffset + window * dim);
}
