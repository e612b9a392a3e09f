/** Frame timing shared by every feature (contracts/features.json, docs/design.md "Time base"). */
import { type FeatureConfig, FPS, featureConfig } from '../contracts';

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

/** The sample range [a, b) that frames [k0, k1) of a recording of `total` samples read. */
export function sampleRange(
  total: number,
  k0: number,
  k1: number,
  cfg: FeatureConfig = featureConfig,
): [number, number] {
  const half = Math.max(cfg.f0.bufferSize, cfg.mfcc.bufferSize) >> 1;
  return [
    Math.max(0, frameCentre(k0, cfg.sampleRate) - half),
    Math.min(total, frameCentre(Math.max(k0, k1 - 1), cfg.sampleRate) + half),
  ];
}
