/**
 * Speech features kept with the autosaved audio (src/inference/saved-features.ts): used again only for the samples
 * they were computed from, under today's contracts; anything else read back from storage is refused.
 */
import { describe, expect, it } from 'vitest';
import { featureConfig, SPEECH_DIM } from '../../src/contracts';
import { extractFeatures } from '../../src/features/extract';
import { atTargetLevel } from '../../src/features/level';
import { featureFingerprint, samplesDigest, savedFor, toSaved } from '../../src/inference/saved-features';
import { speechLike } from './features-signals';

describe('saved speech features', () => {
  const x = speechLike(3, 5);
  const { samples, gainDb } = atTargetLevel(x);
  const f = extractFeatures(samples);
  const saved = toSaved({ ...f, gainDb }, x);

  it('are taken back for the samples they came from', () => {
    const back = savedFor(structuredClone(saved), x);
    expect(back?.data).toEqual(f.data);
    expect(back?.frames).toBe(f.frames);
    expect(back?.gainDb).toBe(gainDb);
    expect(featureFingerprint()).toMatch(/^[0-9a-f]{8}$/);
  });

  it.each([
    ['another contract', (s: typeof saved) => ({ ...s, fingerprint: '00000000' })],
    ['another frame count', (s: typeof saved) => ({ ...s, frames: s.frames + 1 })],
    ['another level', (s: typeof saved) => ({ ...s, gainDb: s.gainDb + 0.1 })],
    ['other samples', (s: typeof saved) => ({ ...s, samples: '00000000' })],
    ['a short array', (s: typeof saved) => ({ ...s, data: s.data.subarray(SPEECH_DIM) })],
    ['a NaN', (s: typeof saved) => ({ ...s, data: s.data.map((v, i) => (i === 3 ? Number.NaN : v)) })],
    ['not a Float32Array', (s: typeof saved) => ({ ...s, data: Array.from(s.data) })],
    ['nothing', () => null],
    ['a string', () => 'features'],
  ])('are refused when they hold %s', (_, edit) => {
    expect(savedFor(edit(saved), x)).toBeNull();
  });

  it('are refused for other audio: one sample changed, the same length at another level, or a second longer', () => {
    const one = x.slice();
    one[1000] += 1e-3;
    expect(savedFor(saved, one)).toBeNull();
    expect(
      savedFor(
        saved,
        x.map((v) => v * 0.5),
      ),
    ).toBeNull();
    const longer = new Float32Array(x.length + featureConfig.sampleRate);
    longer.set(x);
    expect(savedFor(saved, longer)).toBeNull();
  });

  it('are refused for a long recording with one sample changed anywhere (every sample is in the digest)', () => {
    const long = speechLike(40, 6);
    const kept = toSaved({ frames: 1200, data: new Float32Array(1200 * SPEECH_DIM), gainDb: 0 }, long);
    for (const at of [1001, 333_333, long.length - 1]) {
      const one = long.slice();
      one[at] += 1e-3;
      expect(samplesDigest(one), String(at)).not.toBe(kept.samples);
    }
    expect(samplesDigest(long.slice())).toBe(kept.samples);
  });
});
