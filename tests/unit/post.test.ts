import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { CHANNELS, MOTION_DIM, PEOPLE } from '../../src/contracts';
import { plannedLength, planWindows, sliceWindow } from '../../src/inference/windows';
import type { ModelMeta } from '../../src/model/meta';
import { denormalize } from '../../src/motion/clip';
import { assembleMotion } from '../../src/post/assemble';
import { concatenate, concatPair } from '../../src/post/concat';
import { savgol } from '../../src/post/savgol';

const vec = JSON.parse(readFileSync('tests/vectors/contracts.json', 'utf8')).savgol;

describe('Savitzky–Golay equals scipy.signal.savgol_filter (mode interp)', () => {
  const x = new Float64Array(vec.x.flat());
  const frames = vec.x.length;
  for (const c of vec.cases) {
    it(`window ${c.window}, order ${c.order}`, () => {
      const y = savgol(new Float32Array(x), frames, 3, c.window, c.order);
      const want = c.y.flat();
      let err = 0;
      for (let i = 0; i < want.length; i++) err = Math.max(err, Math.abs(y[i] - want[i]));
      expect(err).toBeLessThan(1e-4); // float32 storage of inputs/outputs
    });
  }
  it('a series shorter than the window is returned unchanged; bad parameters are refused', () => {
    const x = new Float32Array([1, 2, 3]);
    expect(Array.from(savgol(x, 3, 1, 9, 3))).toEqual([1, 2, 3]);
    expect(() => savgol(new Float32Array(20), 20, 1, 8, 3)).toThrow(/odd/);
    expect(() => savgol(new Float32Array(20), 20, 1, 5, 5)).toThrow(/less than the window/);
  });
});

describe('Algorithm 1 (concatenation)', () => {
  const series = (frames: number, f: (t: number) => number) => ({
    frames,
    channels: 1,
    data: Float32Array.from({ length: frames }, (_, t) => f(t)),
  });
  it('keeps the timeline: two windows of 120 with overlap 30 give 210 frames', () => {
    const j = concatPair(
      series(120, (t) => t),
      series(120, (t) => t + 90),
      30,
      5e-4,
    );
    expect(j.frames).toBe(210);
    // Identical overlap: joined is exactly the ramp, every frame at its time.
    for (let t = 0; t < 210; t++) expect(j.data[t]).toBeCloseTo(t, 5);
  });
  it('cuts at the least-different frame and blends toward it', () => {
    // seq1 is constant 0; seq2 rises from 1 at its start to 0 at its frame 20, then stays 0.
    const a = series(120, () => 0);
    const b = series(120, (t) => Math.max(0, 1 - t / 20));
    const j = concatPair(a, b, 30, 1e9); // huge ε: offset = minFrame
    expect(j.frames).toBe(210);
    for (let t = 0; t < 210; t++) expect(j.data[t]).toBeCloseTo(0, 6); // never shows seq2's jump
    const j2 = concatPair(
      a,
      series(120, () => 1),
      30,
      5e-4,
    ); // every overlap frame differs by 1
    // minFrame 0, minDis 1 → offset 0: switches at the overlap start
    expect(j2.data[89]).toBe(0);
    expect(j2.data[90]).toBe(1);
  });
  it('joins many windows to (n − 1)·90 + 120 frames', () => {
    const ws = Array.from({ length: 5 }, (_, i) => series(120, (t) => i * 90 + t));
    expect(concatenate(ws, 30, 5e-4).frames).toBe(4 * 90 + 120);
  });
});

describe('window planning', () => {
  it('covers the recording with windows every 90 frames', () => {
    expect(planWindows(1, 120, 90)).toEqual([0]);
    expect(planWindows(120, 120, 90)).toEqual([0]);
    expect(planWindows(121, 120, 90)).toEqual([0, 90]);
    expect(planWindows(390, 120, 90)).toEqual([0, 90, 180, 270]);
    for (const n of [1, 57, 120, 300, 6427]) {
      const s = planWindows(n, 120, 90);
      expect(plannedLength(s, 120)).toBeGreaterThanOrEqual(n);
      if (n <= 120) expect(s).toEqual([0]);
      else expect(plannedLength(s, 120) - n).toBeLessThan(90); // no window more than needed
    }
    expect(() => planWindows(0, 120, 90)).toThrow();
  });
  it('pads the last window with zeros', () => {
    const src = Float32Array.from({ length: 10 * 2 }, (_, i) => i + 1);
    const out = new Float32Array(4 * 2).fill(-1);
    sliceWindow(src, 10, 2, 8, 4, out);
    expect(Array.from(out)).toEqual([17, 18, 19, 20, 0, 0, 0, 0]);
  });
});

describe('both joins equal their Python twins (s2m.shared.post) on the shared vector', () => {
  const j = JSON.parse(readFileSync('tests/vectors/contracts.json', 'utf8')).joins as {
    windows: number[][][];
    overlap: number;
    epsilon: number;
    algorithm1: number[][];
    crossfade: number[][];
  };
  const series = j.windows.map((w) => ({ frames: w.length, channels: w[0].length, data: new Float32Array(w.flat()) }));
  for (const mode of ['algorithm1', 'crossfade'] as const) {
    it(mode, () => {
      const out = concatenate(series, j.overlap, j.epsilon, mode);
      const want = j[mode].flat();
      expect(out.frames).toBe(j[mode].length);
      let worst = 0;
      for (let i = 0; i < want.length; i++) worst = Math.max(worst, Math.abs(out.data[i] - want[i]));
      expect(worst).toBeLessThanOrEqual(1e-6);
    });
  }

  it('the crossfade spreads a steady offset over the overlap instead of jumping', () => {
    const a = { frames: 120, channels: 1, data: new Float32Array(120).fill(0) };
    const b = { frames: 120, channels: 1, data: new Float32Array(120).fill(1) };
    const steps = (s: { data: Float32Array }) =>
      Math.max(
        ...Array.from(s.data)
          .slice(1)
          .map((v, i) => Math.abs(v - s.data[i])),
      );
    expect(steps(concatenate([a, b], 30, 5e-4, 'crossfade'))).toBeCloseTo(1 / 31, 6);
    expect(steps(concatenate([a, b], 30, 5e-4, 'algorithm1'))).toBeGreaterThan(0.2);
  });
});

describe('assembleMotion', () => {
  // per interlocutor: their 44 channels of every window, joined, smoothed, put back; then denormalised
  function perPerson(wins: Float32Array[], frames: number, meta: ModelMeta, join: 'algorithm1' | 'crossfade') {
    const T = meta.io.windowFrames;
    const { overlap, concatEpsilon, savgolWindow, savgolOrder } = meta.post;
    const joinedFrames = (wins.length - 1) * (T - overlap) + T;
    const norm = new Float32Array(joinedFrames * MOTION_DIM);
    for (let p = 0; p < PEOPLE; p++) {
      const series = wins.map((x) => {
        const d = new Float32Array(T * CHANNELS);
        for (let t = 0; t < T; t++)
          d.set(x.subarray(t * MOTION_DIM + p * CHANNELS, t * MOTION_DIM + (p + 1) * CHANNELS), t * CHANNELS);
        return { frames: T, channels: CHANNELS, data: d };
      });
      const joined = concatenate(series, overlap, concatEpsilon, join);
      const smooth = savgol(joined.data, joined.frames, CHANNELS, savgolWindow, savgolOrder);
      for (let t = 0; t < joinedFrames; t++)
        norm.set(smooth.subarray(t * CHANNELS, (t + 1) * CHANNELS), t * MOTION_DIM + p * CHANNELS);
    }
    const n = Math.min(frames, joinedFrames);
    return denormalize(norm.subarray(0, n * MOTION_DIM), meta.motionRange.min, meta.motionRange.max);
  }

  for (const join of ['algorithm1', 'crossfade'] as const) {
    it(`joins all 132 channels as one interlocutor at a time would (${join}), to the bit`, () => {
      const meta = JSON.parse(readFileSync('public/models/s2m-conv-gan.json', 'utf8')) as ModelMeta;
      meta.post = { ...meta.post, join };
      const T = meta.io.windowFrames;
      let seed = 7;
      const rand = () => {
        seed = (seed * 1103515245 + 12345) >>> 0;
        return seed / 2 ** 32;
      };
      const wins = Array.from({ length: 9 }, (_, w) => {
        const x = new Float32Array(T * MOTION_DIM);
        for (let i = 0; i < x.length; i++) x[i] = 0.5 + 0.3 * Math.sin(i * 0.013 + w) + 0.05 * rand();
        return x;
      });
      const frames = 8 * meta.io.inferenceHop + 37; // ends inside the last window
      const clip = assembleMotion(wins, wins.length, frames, meta);
      const want = perPerson(wins, frames, meta, join);
      expect(clip.frames).toBe(frames);
      expect(Array.from(clip.data)).toEqual(Array.from(want));
    });
  }
});
