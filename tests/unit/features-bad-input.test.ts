import { describe, expect, it } from 'vitest';
import { AudioInputError, extractFeatures, StreamingExtractor } from '../../src/features/extract';

const tone = (n: number, f = 150, a = 0.5) =>
  Float32Array.from({ length: n }, (_, i) => a * Math.sin((2 * Math.PI * f * i) / 16000));

describe('features: bad and edge input', () => {
  it('NaN or Inf samples are refused, naming the time', () => {
    const x = tone(16000);
    x[8000] = NaN;
    expect(() => extractFeatures(x)).toThrow(/NaN or infinite sample \(at 0\.500 s\)/);
    x[8000] = Infinity;
    expect(() => extractFeatures(x)).toThrow(AudioInputError);
    const s = new StreamingExtractor();
    s.push(tone(100));
    expect(() => s.push(Float32Array.of(0, -Infinity))).toThrow(/at 0\.006 s/);
  });
  it('zero length is refused; one sample gives one defined frame', () => {
    expect(() => extractFeatures(new Float32Array(0))).toThrow(/empty/);
    expect(() => new StreamingExtractor().finish()).toThrow(/empty/);
    const f = extractFeatures(Float32Array.of(0.5));
    expect(f.frames).toBe(1);
    expect(Array.from(f.data).every(Number.isFinite)).toBe(true);
  });
  it('all-zero input: unvoiced, finite MFCC', () => {
    const f = extractFeatures(new Float32Array(16000));
    for (let k = 0; k < f.frames; k++) expect(f.data[k * 33]).toBe(0);
    expect(Array.from(f.data).every(Number.isFinite)).toBe(true);
  });
  it('clipping keeps the pitch; a constant (DC) is not voiced', () => {
    const clipped = tone(16000).map((v) => Math.max(-0.2, Math.min(0.2, v * 10)));
    const f = extractFeatures(clipped);
    for (let k = 2; k < f.frames - 2; k++) expect(Math.abs(f.data[k * 33] - 150)).toBeLessThan(1);
    const dc = extractFeatures(new Float32Array(16000).fill(0.4));
    for (let k = 0; k < dc.frames; k++) expect(dc.data[k * 33]).toBe(0);
  });
});
