/** Frame timing shared by every feature (contracts/features.json, DESIGN "Time base"). */
import { FPS } from '../contracts';

/** Frames of a recording of n samples at rate sr: floor(n·30/sr) + 1. */
export function frameCount(n: number, sr: number): number {
  return Math.floor((n * FPS) / sr) + 1;
}

/** Centre sample of frame k: floor((2·k·sr + 30) / 60), integer arithmetic. */
export function frameCentre(k: number, sr: number): number {
  return Math.floor((2 * k * sr + FPS) / (2 * FPS));
}

/** Copy x[c − size/2, c + size/2) into out, zeros outside [0, x.length). */
export function windowAt(x: Float32Array, centre: number, out: Float32Array, offset = 0): Float32Array {
  const half = out.length >> 1;
  const start = centre - half - offset;
  const lo = Math.max(0, -start);
  const hi = Math.min(out.length, x.length - start);
  out.fill(0);
  if (hi > lo) out.set(x.subarray(start + lo, start + hi), lo);
  return out;
}
