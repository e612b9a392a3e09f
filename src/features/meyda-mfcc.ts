/**
 * The one module that imports meyda (pinned 5.6.3). The feature path uses the
 * allocation-free src/features/mfcc.ts, which reproduces these numbers
 * (tests/unit/features-mfcc.test.ts); this stays the reference and the
 * fallback: to compute with meyda itself, call mfccInto(cfg, frame, out, offset)
 * where src/features/extract.ts calls Mfcc.compute(frame, out, offset). Meyda is a shared
 * singleton whose mel filterbank is built on the first extract and goes stale
 * if bufferSize or sampleRate change afterwards (docs/field-notes.md), so it is
 * configured exactly once per realm, here, and a second configuration is refused.
 */
import Meyda from 'meyda';
import type { FeatureConfig } from '../contracts';

type MeydaLike = {
  bufferSize: number;
  sampleRate: number;
  melBands: number;
  numberOfMFCCCoefficients: number;
  windowingFunction: string;
  extract: (feature: string, signal: Float32Array) => unknown;
};

const meyda = Meyda as unknown as MeydaLike;
let configured: string | null = null;

function configure(cfg: FeatureConfig): void {
  const key = JSON.stringify([cfg.sampleRate, cfg.mfcc]);
  if (configured === key) return;
  if (configured !== null) {
    throw new Error(
      'meyda is already configured with other MFCC settings in this realm; use one feature configuration per Worker',
    );
  }
  meyda.bufferSize = cfg.mfcc.bufferSize;
  meyda.sampleRate = cfg.sampleRate;
  meyda.melBands = cfg.mfcc.melBands;
  meyda.numberOfMFCCCoefficients = cfg.mfcc.numberOfMFCCCoefficients;
  meyda.windowingFunction = cfg.mfcc.windowingFunction;
  configured = key;
}

/** MFCC 0…n−1 of one window (length cfg.mfcc.bufferSize) written into out at offset. */
export function mfccInto(cfg: FeatureConfig, frame: Float32Array, out: Float32Array, offset: number): void {
  configure(cfg);
  const c = meyda.extract('mfcc', frame) as ArrayLike<number>;
  for (let i = 0; i < cfg.mfcc.numberOfMFCCCoefficients; i++) out[offset + i] = c[i];
}
