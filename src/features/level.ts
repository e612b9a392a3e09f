/**
 * Speech level normalisation before features (contracts/speech-level.json; the twin of
 * export/s2m/shared/level.py). The features are level-dependent, so a recording is scaled to the training
 * corpus's level first: its 95th-percentile block level is brought to the contract's target, within the
 * contract's gain limits.
 */
import { speechLevel as CFG } from '../contracts';

/** The level (dB) of one block: 10·log10(mean(x²) + 1e-12), in float64. */
export function blockLevel(x: ArrayLike<number>, start: number, n: number = CFG.blockSamples): number {
  let s = 0;
  for (let i = start; i < start + n; i++) s += x[i] * x[i];
  return 10 * Math.log10(s / n + 1e-12);
}

/** The level of every whole block of mono samples. */
export function blockLevels(x: Float32Array): Float64Array {
  const n = CFG.blockSamples;
  const out = new Float64Array(Math.floor(x.length / n));
  for (let b = 0; b < out.length; b++) out[b] = blockLevel(x, b * n, n);
  return out;
}

/** The contract's percentile of block levels; null without a whole block. */
export function levelDb(levels: ArrayLike<number>): number | null {
  if (levels.length === 0) return null;
  const s = Float64Array.from(levels).sort();
  return s[Math.floor((CFG.percentile / 100) * (s.length - 1))];
}

/** The gain (dB) that brings `level` to the target: 0 for no level or silence, else clamped. */
export function gainDb(level: number | null): number {
  if (level === null || level < CFG.silenceDb) return 0;
  return Math.min(CFG.maxGainDb, Math.max(CFG.minGainDb, CFG.targetDb - level));
}

/** The gain (dB) that brings a whole recording to the target. */
export function recordingGainDb(x: Float32Array): number {
  return gainDb(levelDb(blockLevels(x)));
}

/** The float32 factor of a gain in dB. */
export function gainFactor(db: number): number {
  return Math.fround(10 ** (db / 20));
}

/** Scale samples in place by a float32 factor, as the Python twin does (float32 products). */
export function scaleInPlace(x: Float32Array, factor: number): Float32Array {
  if (factor !== 1) for (let i = 0; i < x.length; i++) x[i] = x[i] * factor;
  return x;
}

/**
 * A live stream's level: the contract's percentile over the last `historySeconds` of blocks, gain 0 until
 * `minSeconds` of blocks have arrived. push() takes samples of any length and keeps the partial block.
 */
export class LevelTracker {
  private readonly ring: Float64Array;
  private count = 0; // blocks seen
  private partial = new Float32Array(CFG.blockSamples);
  private fill = 0;
  private readonly minBlocks: number;
  private current = 0;
  private dirty = false;

  constructor(sampleRate: number) {
    this.ring = new Float64Array(Math.max(1, Math.round((CFG.live.historySeconds * sampleRate) / CFG.blockSamples)));
    this.minBlocks = Math.max(1, Math.round((CFG.live.minSeconds * sampleRate) / CFG.blockSamples));
  }

  push(x: Float32Array): void {
    const n = CFG.blockSamples;
    for (let i = 0; i < x.length; ) {
      const take = Math.min(n - this.fill, x.length - i);
      this.partial.set(x.subarray(i, i + take), this.fill);
      this.fill += take;
      i += take;
      if (this.fill === n) {
        this.ring[this.count % this.ring.length] = blockLevel(this.partial, 0, n);
        this.count++;
        this.fill = 0;
        this.dirty = true;
      }
    }
  }

  /**
   * The gain (dB) for the next samples `x`: the history's, lowered where it would lift them above the target by
   * more than the contract's headroom.
   */
  gainFor(x: Float32Array): number {
    const g = this.gain();
    if (g <= 0 || x.length === 0) return g;
    return Math.min(g, Math.max(0, CFG.targetDb + CFG.live.headroomDb - blockLevel(x, 0, x.length)));
  }

  /** The gain (dB) the history asks for. */
  gain(): number {
    if (this.dirty) {
      this.dirty = false;
      const k = Math.min(this.count, this.ring.length);
      this.current = k < this.minBlocks ? 0 : gainDb(levelDb(this.ring.subarray(0, k)));
    }
    return this.current;
  }
}

/** A recording at the target level: a scaled copy (the samples themselves when no gain applies) and the gain. */
export function atTargetLevel(x: Float32Array): { samples: Float32Array; gainDb: number } {
  const g = recordingGainDb(x);
  return { samples: g === 0 ? x : scaleInPlace(Float32Array.from(x), gainFactor(g)), gainDb: g };
}
