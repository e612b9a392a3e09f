/**
 * The allocation-free MFCC (src/features/mfcc.ts) against meyda 5.6.3 itself
 * (src/features/meyda-mfcc.ts) on every frame of every committed feature
 * input and of seeded random and speech-like signals: ≤ 1e-4 absolute.
 */
import Meyda from 'meyda';
import { describe, expect, it } from 'vitest';
import { featureConfig } from '../../src/contracts';
import { frameCentre, frameCount, windowAt } from '../../src/features/framing';
import { mfccInto } from '../../src/features/meyda-mfcc';
import { Mfcc, meydaHann, meydaMelFilterBank } from '../../src/features/mfcc';
import { committedInputs, rng, syntheticSignals } from './features-signals';

const cfg = featureConfig;
const n = cfg.mfcc.numberOfMFCCCoefficients;

/** Max |fast − meyda| over every frame of x (and the frame count). */
function compare(x: Float32Array): { max: number; frames: number } {
  const fast = new Mfcc(cfg);
  const w = new Float32Array(cfg.mfcc.bufferSize);
  const a = new Float32Array(n);
  const b = new Float32Array(n);
  const frames = frameCount(x.length, cfg.sampleRate);
  let max = 0;
  for (let k = 0; k < frames; k++) {
    windowAt(x, frameCentre(k, cfg.sampleRate), w);
    fast.compute(w, a, 0);
    mfccInto(cfg, w, b, 0);
    for (let i = 0; i < n; i++) {
      const d = Math.abs(a[i] - b[i]);
      if (!(d <= max)) max = d; // NaN propagates as a failure
    }
  }
  return { max, frames };
}

describe('fast MFCC equals meyda 5.6.3', () => {
  it('builds the same window and filterbank as meyda', () => {
    const w = new Float32Array(cfg.mfcc.bufferSize);
    mfccInto(cfg, w, new Float32Array(n), 0); // makes meyda build its filterbank
    const bank = (Meyda as unknown as { melFilterBank: number[][] }).melFilterBank;
    const mine = meydaMelFilterBank(Math.max(cfg.mfcc.melBands, n), cfg.sampleRate, cfg.mfcc.bufferSize);
    expect(mine.length).toBe(bank.length);
    for (let b = 0; b < bank.length; b++) expect(Array.from(mine[b])).toEqual(bank[b]);
    const hann = meydaHann(cfg.mfcc.bufferSize);
    expect(hann[0]).toBe(0);
    expect(hann[hann.length - 1]).toBe(Math.fround(0.5 - 0.5 * Math.cos(2 * Math.PI)));
  });

  let worst = 0;
  for (const { name, samples } of committedInputs()) {
    it(`committed input ${name}`, () => {
      const { max, frames } = compare(samples);
      worst = Math.max(worst, max);
      expect(frames).toBeGreaterThan(0);
      expect(max).toBeLessThanOrEqual(1e-4);
    });
  }
  for (const { name, samples } of syntheticSignals()) {
    it(`signal ${name}`, () => {
      const { max } = compare(samples);
      worst = Math.max(worst, max);
      expect(max).toBeLessThanOrEqual(1e-4);
    });
  }
  it('random windows of random scale (one window per draw)', () => {
    const r = rng(7);
    const fast = new Mfcc(cfg);
    const w = new Float32Array(cfg.mfcc.bufferSize);
    const a = new Float32Array(n);
    const b = new Float32Array(n);
    let max = 0;
    for (let t = 0; t < 2000; t++) {
      const scale = 10 ** (-6 + 6.5 * r());
      for (let i = 0; i < w.length; i++) w[i] = scale * (2 * r() - 1);
      fast.compute(w, a, 0);
      mfccInto(cfg, w, b, 0);
      for (let i = 0; i < n; i++) max = Math.max(max, Math.abs(a[i] - b[i]));
    }
    worst = Math.max(worst, max);
    expect(max).toBeLessThanOrEqual(1e-4);
  });
  it('reports the largest difference', () => {
    console.log(`fast MFCC vs meyda: max |diff| = ${worst.toExponential(3)}`);
    expect(worst).toBeLessThanOrEqual(1e-4);
  });

  it('writes at the offset and leaves the rest alone', () => {
    const fast = new Mfcc(cfg);
    const w = Float32Array.from({ length: cfg.mfcc.bufferSize }, (_, i) => Math.sin(i / 3));
    const out = new Float32Array(n + 2).fill(7);
    fast.compute(w, out, 1);
    expect(out[0]).toBe(7);
    expect(out[n + 1]).toBe(7);
    expect(() => fast.compute(new Float32Array(100), out, 0)).toThrow(/512/);
  });
});
