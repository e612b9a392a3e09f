/**
 * Live mode's streaming resampler (src/live/resample.ts): tones kept, aliasing removed, chunking invisible, and its
 * polyphase table equal to the windowed sinc it tabulates (an independent evaluation here).
 */
import { describe, expect, it } from 'vitest';
import { StreamResampler } from '../../src/live/resample';

const tone = (rate: number, hz: number, seconds: number) =>
  Float32Array.from({ length: Math.round(rate * seconds) }, (_, i) => 0.5 * Math.sin((2 * Math.PI * hz * i) / rate));

function chunked(r: StreamResampler, x: Float32Array, sizes: number[]): Float32Array {
  const parts: Float32Array[] = [];
  let i = 0;
  for (let j = 0; i < x.length; j++) {
    const n = sizes[j % sizes.length];
    parts.push(r.push(x.subarray(i, i + n)));
    i += n;
  }
  const out = new Float32Array(parts.reduce((n, p) => n + p.length, 0));
  let o = 0;
  for (const p of parts) {
    out.set(p, o);
    o += p.length;
  }
  return out;
}

/** The definition, sample by sample: a Blackman-windowed sinc at 0.9 × the lower Nyquist rate, 16 zero crossings. */
function direct(x: Float32Array, from: number, to: number): Float64Array {
  const c = Math.min(1, to / from) * 0.9;
  const half = Math.ceil(16 / c);
  const n = Math.floor(((x.length - half) * to - 1) / from) + 1;
  const y = new Float64Array(Math.max(0, n));
  for (let j = 0; j < y.length; j++) {
    const t = (j * from) / to;
    for (let k = Math.floor(t) - half + 1; k <= Math.floor(t) + half; k++) {
      if (k < 0) continue;
      const d = t - k;
      const u = d / half;
      const w = 0.42 + 0.5 * Math.cos(Math.PI * u) + 0.08 * Math.cos(2 * Math.PI * u);
      y[j] += x[k] * c * (d === 0 ? 1 : Math.sin(Math.PI * c * d) / (Math.PI * c * d)) * w;
    }
  }
  return y;
}

describe('StreamResampler', () => {
  it.each([48000, 44100, 22050, 8000])('%i Hz → 16 kHz keeps a 440 Hz tone (error < 1e-3 after the start)', (rate) => {
    const y = new StreamResampler(rate, 16000).push(tone(rate, 440, 1));
    const ideal = tone(16000, 440, 1);
    expect(Math.abs(y.length - 16000)).toBeLessThan(200);
    let err = 0;
    for (let i = 400; i < y.length; i++) err = Math.max(err, Math.abs(y[i] - ideal[i]));
    expect(err).toBeLessThan(1e-3);
  });

  it('gives the same samples in chunks of any size as in one push', () => {
    const x = tone(48000, 300, 0.5);
    const whole = new StreamResampler(48000, 16000).push(x);
    const parts = chunked(new StreamResampler(48000, 16000), x, [128, 7, 1000, 333]);
    expect(parts.length).toBe(whole.length);
    for (let i = 0; i < whole.length; i++) expect(parts[i]).toBeCloseTo(whole[i], 6);
  });

  it('removes a tone above the new Nyquist rate (no aliasing into the MFCC bands)', () => {
    const y = new StreamResampler(48000, 16000).push(tone(48000, 11000, 1));
    const rms = Math.sqrt(y.subarray(400).reduce((s, v) => s + v * v, 0) / (y.length - 400));
    expect(rms).toBeLessThan(0.01 * (0.5 / Math.SQRT2));
  });

  // 44101 Hz: 16,000 phases, past the table's limit, so its kernel is evaluated per sample
  it.each([48000, 44100, 22050, 8000, 44101])(
    '%i Hz → 16 kHz is the windowed sinc it tabulates (|Δ| < 1e-6, float32 output)',
    (rate) => {
      let s = 7;
      const x = Float32Array.from({ length: Math.round(rate * 0.3) }, () => {
        s = (s * 1103515245 + 12345) % 2147483648;
        return s / 2147483648 - 0.5;
      });
      const y = chunked(new StreamResampler(rate, 16000), x, [480, 1, 129]);
      const ref = direct(x, rate, 16000);
      expect(y.length).toBe(ref.length);
      let err = 0;
      for (let i = 0; i < y.length; i++) err = Math.max(err, Math.abs(y[i] - ref[i]));
      expect(err).toBeLessThan(1e-6); // float32 output of a float64 sum
    },
  );

  it.each([
    [0, 16000],
    [44100.5, 16000],
    [Number.NaN, 16000],
  ])('refuses %s Hz → %i Hz, naming the rates', (from, to) => {
    expect(() => new StreamResampler(from, to)).toThrow(/Cannot resample from .* Hz to 16000 Hz/);
  });
});
