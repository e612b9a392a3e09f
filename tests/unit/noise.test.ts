/** A take's noise: bit-equal to the Python twin (tests/vectors/contracts.json `noise`), and what the generator relies on. */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { generatorIO } from '../../src/contracts';
import { knot, noiseFrames } from '../../src/inference/noise';

const vec = JSON.parse(readFileSync('tests/vectors/contracts.json', 'utf8')).noise as {
  seed: number;
  channels: number;
  first: number;
  values: number[];
}[];

describe("a take's noise", () => {
  it('is bit-equal to s2m.shared.noise on every vector case', () => {
    expect(vec.length).toBeGreaterThanOrEqual(4);
    for (const c of vec) {
      const got = noiseFrames(c.seed, c.channels, c.first, c.values.length / c.channels);
      expect(Array.from(got)).toEqual(c.values);
    }
  });
  it('depends on the absolute frame only: overlapping windows agree, into an offset of a batch', () => {
    const whole = noiseFrames(3, 4, 0, 300);
    const batch = new Float32Array(2 * 120 * 4);
    noiseFrames(3, 4, 0, 120, batch, 0);
    noiseFrames(3, 4, 90, 120, batch, 120 * 4);
    expect(Array.from(batch.subarray(0, 480))).toEqual(Array.from(whole.subarray(0, 480)));
    expect(Array.from(batch.subarray(480))).toEqual(Array.from(whole.subarray(90 * 4, 210 * 4)));
  });
  it('knots have mean 0 and variance 1; frames between knots are on the line; takes and channels differ', () => {
    const k = Array.from({ length: 20000 }, (_, j) => knot(11, j % 5, j));
    const mean = k.reduce((s, v) => s + v, 0) / k.length;
    const variance = k.reduce((s, v) => s + (v - mean) ** 2, 0) / k.length;
    expect(Math.abs(mean)).toBeLessThan(0.03);
    expect(Math.abs(variance - 1)).toBeLessThan(0.04);
    const K = generatorIO.noise.knotFrames;
    const x = noiseFrames(11, 1, 0, 2 * K + 1);
    expect(x[0]).toBeCloseTo(knot(11, 0, 0), 6);
    expect(x[K]).toBeCloseTo(knot(11, 0, 1), 6);
    expect(x[Math.floor(K / 2)]).toBeCloseTo(
      knot(11, 0, 0) + ((knot(11, 0, 1) - knot(11, 0, 0)) * Math.floor(K / 2)) / K,
      6,
    );
    expect(knot(11, 0, 5)).not.toBe(knot(12, 0, 5));
    expect(knot(11, 0, 5)).not.toBe(knot(11, 1, 5));
  });
  it('refuses a negative or fractional first frame', () => {
    expect(() => noiseFrames(0, 1, -1, 4)).toThrow(/frames count from 0/);
    expect(() => noiseFrames(0, 1, 0.5, 4)).toThrow(/frames count from 0/);
  });
});
