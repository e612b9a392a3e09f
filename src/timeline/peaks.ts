/**
 * Waveform peaks for the timeline: the maximum |x| of every block of samples,
 * computed once per recording, so that drawing any zoom is a scan of blocks.
 */
import { featureConfig } from '../contracts';

/** Samples per peak block. */
export const PEAK_BLOCK = 256;

export interface Peaks {
  /** max |x| of each block of PEAK_BLOCK samples. */
  blocks: Float32Array;
  /** Blocks per second. */
  rate: number;
}

export const NO_PEAKS: Peaks = { blocks: new Float32Array(0), rate: featureConfig.sampleRate / PEAK_BLOCK };

/** Peaks of a mono recording at `sampleRate` (the app's 16 kHz by default). */
export function computePeaks(mono: Float32Array, sampleRate = featureConfig.sampleRate): Peaks {
  const n = Math.ceil(mono.length / PEAK_BLOCK);
  const blocks = new Float32Array(n);
  for (let b = 0; b < n; b++) {
    let m = 0;
    const end = Math.min(mono.length, (b + 1) * PEAK_BLOCK);
    for (let j = b * PEAK_BLOCK; j < end; j++) {
      const v = Math.abs(mono[j]);
      if (v > m) m = v;
    }
    blocks[b] = m;
  }
  return { blocks, rate: sampleRate / PEAK_BLOCK };
}

/** The peak over [t0, t1) seconds (at least one block). */
export function peakIn(peaks: Peaks, t0: number, t1: number): number {
  const b0 = Math.floor(t0 * peaks.rate);
  const b1 = Math.max(b0 + 1, Math.floor(t1 * peaks.rate));
  let m = 0;
  for (let b = Math.max(0, b0); b < b1 && b < peaks.blocks.length; b++) if (peaks.blocks[b] > m) m = peaks.blocks[b];
  return m;
}
