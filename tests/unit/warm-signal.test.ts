/** The feature Workers' warm-up sound reaches every path a recording does (src/features/warm-signal.ts). */
import { expect, it } from 'vitest';
import { featureConfig } from '../../src/contracts';
import { extractFeatures } from '../../src/features/extract';
import { speechLikeSignal } from '../../src/features/warm-signal';

it('is deterministic speech-like sound: voiced frames of low and high voices, gated noise, digital silence', () => {
  const sr = featureConfig.sampleRate;
  const x = speechLikeSignal(30, sr);
  expect(x.length).toBe(30 * sr);
  expect(speechLikeSignal(30, sr)).toEqual(x);
  // digital silence: runs of exact zeros longer than YIN's integration window (onsets right after them)
  let run = 0;
  let longest = 0;
  for (const v of x) {
    run = v === 0 ? run + 1 : 0;
    longest = Math.max(longest, run);
  }
  expect(longest).toBeGreaterThan(featureConfig.f0.bufferSize);
  // room noise: blocks that are not silent but under YIN's RMS gate
  const n = featureConfig.f0.bufferSize;
  let gated = 0;
  for (let i = 0; i + n <= x.length; i += n) {
    let e = 0;
    let nonzero = false;
    for (let j = i; j < i + n; j++) {
      e += x[j] * x[j];
      nonzero ||= x[j] !== 0;
    }
    if (nonzero && Math.sqrt(e / n) < featureConfig.f0.rmsGate) gated++;
  }
  expect(gated).toBeGreaterThan(10);
  const f = extractFeatures(x);
  const f0 = Array.from({ length: f.frames }, (_, k) => f.data[k * f.dim]).filter((v) => v > 0);
  expect(f0.length / f.frames).toBeGreaterThan(0.2);
  expect(f0.length / f.frames).toBeLessThan(0.8);
  expect(f0.filter((v) => v < 140).length).toBeGreaterThan(20); // men's voices
  expect(f0.filter((v) => v > 180).length).toBeGreaterThan(20); // women's
});
