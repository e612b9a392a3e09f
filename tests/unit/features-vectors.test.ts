/**
 * The TypeScript features against the committed vectors made by the Python
 * twin (python -m s2m.tools.vectors), within contracts/tolerances.json: MFCC max
 * |diff| ≤ 1e-4; F0 within 0.5 Hz on frames both call voiced; identical voicing
 * on ≥ 99.5 % of all frames.
 */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { SPEECH_DIM } from '../../src/contracts';
import { extractFeatures, extractFrameRange, RangeExtractor, StreamingExtractor } from '../../src/features/extract';
import { sampleRange } from '../../src/features/framing';
import { TOLERANCES } from './tolerances';
import { readWav } from './wav';

const TOL = TOLERANCES.features;

const DIR = 'tests/vectors/features';
const index = JSON.parse(readFileSync(`${DIR}/index.json`, 'utf8')) as Record<
  string,
  { samples: number; frames: number }
>;

function expected(name: string): Float32Array {
  const b = readFileSync(`${DIR}/${name}.f32`);
  return new Float32Array(b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength));
}

/** The TypeScript features of one vector file (computed once, whichever test asks first). */
const computed = new Map<string, ReturnType<typeof extractFeatures>>();
function features(name: string): ReturnType<typeof extractFeatures> {
  let f = computed.get(name);
  if (!f) {
    const { samples, sampleRate } = readWav(`${DIR}/${name}.wav`);
    expect(sampleRate).toBe(16000);
    f = extractFeatures(samples);
    computed.set(name, f);
  }
  return f;
}

describe('features equal the Python twin on the shared vectors', () => {
  for (const name of Object.keys(index)) {
    it(name, () => {
      const got = features(name);
      const want = expected(name);
      expect(got.frames).toBe(index[name].frames);
      expect(got.data.length).toBe(want.length);
      let mfccMax = 0;
      let f0Max = 0;
      for (let k = 0; k < got.frames; k++) {
        for (let j = 1; j < SPEECH_DIM; j++)
          mfccMax = Math.max(mfccMax, Math.abs(got.data[k * SPEECH_DIM + j] - want[k * SPEECH_DIM + j]));
        const a = got.data[k * SPEECH_DIM];
        const b = want[k * SPEECH_DIM];
        if (a > 0 && b > 0) f0Max = Math.max(f0Max, Math.abs(a - b));
      }
      expect(mfccMax).toBeLessThanOrEqual(TOL.mfccAbsolute);
      expect(f0Max).toBeLessThanOrEqual(TOL.f0Hz);
    });
  }
  it('voicing decisions agree on ≥ 99.5 % of frames', () => {
    // over every vector file, on its own (not from what the tests above counted)
    let totalFrames = 0;
    let agree = 0;
    for (const name of Object.keys(index)) {
      const got = features(name);
      const want = expected(name);
      for (let k = 0; k < got.frames; k++) {
        totalFrames++;
        if (got.data[k * SPEECH_DIM] > 0 === want[k * SPEECH_DIM] > 0) agree++;
      }
    }
    expect(totalFrames).toBeGreaterThan(500);
    expect(agree / totalFrames).toBeGreaterThanOrEqual(TOL.voicingAgreement);
  });
});

describe('streaming extraction equals whole-file extraction', () => {
  for (const chunk of [1, 37, 512, 533, 4096, 100_000]) {
    it(`chunks of ${chunk} samples`, () => {
      const { samples } = readWav(`${DIR}/espeak_female.wav`);
      const whole = extractFeatures(samples);
      const s = new StreamingExtractor();
      const parts: Float32Array[] = [];
      for (let i = 0; i < samples.length; i += chunk) parts.push(s.push(samples.subarray(i, i + chunk)).data);
      parts.push(s.finish().data);
      const all = new Float32Array(parts.reduce((n, p) => n + p.length, 0));
      let o = 0;
      for (const p of parts) {
        all.set(p, o);
        o += p.length;
      }
      expect(all).toEqual(whole.data);
    });
  }
});

describe('frame ranges (one per Worker) equal whole-file extraction', () => {
  it('split in 3 at arbitrary frames', () => {
    const { samples } = readWav(`${DIR}/espeak_male.wav`);
    const whole = extractFeatures(samples);
    const cuts = [0, 17, 61, whole.frames];
    const parts = cuts.slice(0, -1).map((k0, i) => {
      const [a, b] = sampleRange(samples.length, k0, cuts[i + 1]);
      return extractFrameRange(samples.slice(a, b), a, samples.length, k0, cuts[i + 1]).data;
    });
    const all = new Float32Array(whole.data.length);
    let o = 0;
    for (const p of parts) {
      all.set(p, o);
      o += p.length;
    }
    expect(all).toEqual(whole.data);
  });
  it('in slices written in place, as the feature Worker does', () => {
    const { samples } = readWav(`${DIR}/espeak_female.wav`);
    const whole = extractFeatures(samples);
    const [k0, k1] = [11, whole.frames + 5]; // past the end: clipped to the recording
    const [a, b] = sampleRange(samples.length, k0, k1);
    const r = new RangeExtractor(samples.slice(a, b), a, samples.length);
    const n = r.frameCount(k0, k1);
    expect(n).toBe(whole.frames - k0);
    const data = new Float32Array(n * r.dim);
    for (let i = 0; i < n; i += 7) r.rows(k0 + i, k0 + Math.min(n, i + 7), data, i);
    expect(data).toEqual(whole.data.subarray(k0 * r.dim));
  });
});
