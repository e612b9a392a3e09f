/**
 * Speech features F0 + MFCC 0–31 per 30 fps frame (contracts/features.json).
 * Pure and DOM-free: whole-signal extraction and a streaming extractor that
 * gives identical numbers for the same signal fed in chunks of any size.
 *
 * MFCC come from the allocation-free Mfcc (src/features/mfcc.ts), which
 * reproduces meyda 5.6.3 (max |diff| 0 on every test signal, 1e-4 allowed:
 * tests/unit/features-mfcc.test.ts); meyda
 * itself stays available as the reference and fallback: `mfccInto` in
 * src/features/meyda-mfcc.ts has the same signature as Mfcc.compute plus cfg.
 * F0 comes from the O(N log N) Yin, equal to YinReference (src/features/yin.ts).
 */
import { type FeatureConfig, featureConfig } from '../contracts';
import { frameCentre, frameCount, windowAt } from './framing';
import { Mfcc } from './mfcc';
import { Yin } from './yin';

export class AudioInputError extends Error {
  override name = 'AudioInputError';
}

/** Features of n frames, row-major [frames × dim]. */
export interface FeatureMatrix {
  frames: number;
  dim: number;
  data: Float32Array;
}

/** Throws AudioInputError for input no feature can be computed from. */
export function checkSamples(x: Float32Array): void {
  if (x.length === 0) throw new AudioInputError(EMPTY);
  checkFinite(x, 0, featureConfig.sampleRate);
}

const EMPTY = 'The audio is empty (0 samples). Choose a recording that has sound in it.';

class FrameComputer {
  readonly dim: number;
  private readonly yin: Yin;
  private readonly mfcc: Mfcc;
  private readonly mfccBuf: Float32Array;
  private readonly f0Buf: Float32Array;

  constructor(private readonly cfg: FeatureConfig) {
    this.dim = cfg.names.length;
    this.yin = new Yin(cfg);
    this.mfcc = new Mfcc(cfg);
    this.mfccBuf = new Float32Array(cfg.mfcc.bufferSize);
    this.f0Buf = new Float32Array(cfg.f0.bufferSize);
  }

  /** Frame k's features from x, where x[0] is absolute sample `offset`. */
  compute(x: Float32Array, offset: number, k: number, out: Float32Array, row: number): void {
    const c = frameCentre(k, this.cfg.sampleRate);
    out[row * this.dim] = this.yin.f0(windowAt(x, c, this.f0Buf, offset));
    this.mfcc.compute(windowAt(x, c, this.mfccBuf, offset), out, row * this.dim + 1);
  }
}

/**
 * Frames [k0, k1) of a recording of `total` samples, from `x` = samples
 * [offset, offset + x.length) of it (enough to cover those frames' windows:
 * see sampleRange). Lets several Workers share one recording.
 */
export function extractFrameRange(
  x: Float32Array,
  offset: number,
  total: number,
  k0: number,
  k1: number,
  cfg: FeatureConfig = featureConfig,
): FeatureMatrix {
  const r = new RangeExtractor(x, offset, total, cfg);
  const n = r.frameCount(k0, k1);
  const data = new Float32Array(n * r.dim);
  r.rows(k0, k0 + n, data, 0);
  return { frames: n, dim: r.dim, data };
}

/**
 * extractFrameRange in pieces (the feature Worker's path, for progress): the
 * samples are checked once, the tables built once, rows written in place.
 */
export class RangeExtractor {
  private readonly fc: FrameComputer;
  private readonly end: number; // frames of the recording

  /** Throws AudioInputError for a NaN or infinite sample in x. */
  constructor(
    private readonly x: Float32Array,
    private readonly offset: number,
    total: number,
    cfg: FeatureConfig = featureConfig,
  ) {
    checkFinite(x, offset, cfg.sampleRate);
    this.fc = new FrameComputer(cfg);
    this.end = frameCount(total, cfg.sampleRate);
  }

  get dim(): number {
    return this.fc.dim;
  }

  /** How many of frames [k0, k1) the recording has. */
  frameCount(k0: number, k1: number): number {
    return Math.max(0, Math.min(k1, this.end) - k0);
  }

  /** Rows of frames [k0, k1) (within the recording) into out from row `row` on. */
  rows(k0: number, k1: number, out: Float32Array, row: number): void {
    // Samples past the recording's end are zeros; x may stop earlier than the last window.
    for (let k = k0; k < k1; k++) this.fc.compute(this.x, this.offset, k, out, row + k - k0);
  }
}

/** Whole-signal extraction: mono samples at cfg.sampleRate → [frames × 33]. */
export function extractFeatures(
  x: Float32Array,
  cfg: FeatureConfig = featureConfig,
  onProgress?: (done: number, total: number) => void,
): FeatureMatrix {
  checkSamples(x);
  const fc = new FrameComputer(cfg);
  const frames = frameCount(x.length, cfg.sampleRate);
  const data = new Float32Array(frames * fc.dim);
  for (let k = 0; k < frames; k++) {
    fc.compute(x, 0, k, data, k);
    if (onProgress && (k % 512 === 511 || k === frames - 1)) onProgress(k + 1, frames);
  }
  return { frames, dim: fc.dim, data };
}

/**
 * Incremental extraction over a stream of chunks of any size. push() returns
 * the rows of every frame whose window is complete; finish() the rest (with
 * the same zero padding as the whole-signal path). Memory is bounded by one
 * window plus one chunk.
 */
export class StreamingExtractor {
  private readonly fc: FrameComputer;
  private readonly half: number;
  private buf = new Float32Array(0); // samples [bufStart, bufStart + buf.length)
  private bufStart = 0;
  private total = 0;
  private next = 0; // next frame to emit
  private done = false;

  constructor(private readonly cfg: FeatureConfig = featureConfig) {
    this.fc = new FrameComputer(cfg);
    this.half = Math.max(cfg.f0.bufferSize, cfg.mfcc.bufferSize) >> 1;
  }

  get dim(): number {
    return this.fc.dim;
  }

  push(chunk: Float32Array): FeatureMatrix {
    if (this.done) throw new Error('StreamingExtractor: push() after finish()');
    checkFinite(chunk, this.total, this.cfg.sampleRate);
    const merged = new Float32Array(this.buf.length + chunk.length);
    merged.set(this.buf);
    merged.set(chunk, this.buf.length);
    this.buf = merged;
    this.total += chunk.length;
    // Frame k is complete when its window's end c_k + half ≤ total.
    let last = this.next - 1;
    while (frameCentre(last + 1, this.cfg.sampleRate) + this.half <= this.total) last++;
    return this.emit(last);
  }

  finish(): FeatureMatrix {
    if (this.total === 0) throw new AudioInputError(EMPTY);
    this.done = true;
    return this.emit(frameCount(this.total, this.cfg.sampleRate) - 1);
  }

  private emit(last: number): FeatureMatrix {
    if (this.done) last = Math.min(last, frameCount(this.total, this.cfg.sampleRate) - 1);
    const n = Math.max(0, last - this.next + 1);
    const data = new Float32Array(n * this.fc.dim);
    // The buffer holds everything from bufStart; the window of frame k reads
    // [c_k − half, c_k + half) and the stream's past outside it is zeros only
    // before sample 0, so windowAt with the buffer offset is exact.
    for (let i = 0; i < n; i++) this.fc.compute(this.buf, this.bufStart, this.next + i, data, i);
    this.next += n;
    // Drop samples no future frame needs.
    const keepFrom = Math.max(0, frameCentre(this.next, this.cfg.sampleRate) - this.half);
    if (keepFrom > this.bufStart) {
      this.buf = this.buf.slice(keepFrom - this.bufStart);
      this.bufStart = keepFrom;
    }
    return { frames: n, dim: this.fc.dim, data };
  }
}

function checkFinite(x: Float32Array, offset: number, sr: number): void {
  for (let i = 0; i < x.length; i++) {
    if (!Number.isFinite(x[i])) {
      throw new AudioInputError(
        `The audio has a NaN or infinite sample (at ${((offset + i) / sr).toFixed(3)} s). Re-export it from your audio editor.`,
      );
    }
  }
}
