import { describe, expect, it } from 'vitest';
import { speechSegments } from '../../src/vad/segments';

const F = 512 / 16000;
/** Probabilities: speech over the given [start, end) seconds. */
function probs(seconds: number, speech: [number, number][], level = 0.9): Float32Array {
  const n = Math.ceil(seconds / F);
  const p = new Float32Array(n).fill(0.05);
  for (const [a, b] of speech) for (let i = Math.floor(a / F); i < Math.ceil(b / F); i++) p[i] = level;
  return p;
}

describe('VAD probabilities → turns', () => {
  it('finds speech with hysteresis, padding and the turn boundaries within a frame', () => {
    const segs = speechSegments(
      probs(10, [
        [1, 3],
        [6, 8.5],
      ]),
      1,
      10,
    );
    expect(segs).toHaveLength(2);
    expect(segs[0].who).toBe(1);
    expect(Math.abs(segs[0].start - 1)).toBeLessThan(F + 0.031);
    expect(Math.abs(segs[1].end - 8.5)).toBeLessThan(F + 0.031);
  });

  it('keeps pauses shorter than minSilence inside the turn and drops blips', () => {
    const segs = speechSegments(
      probs(10, [
        [1, 2],
        [2.4, 3],
        [5, 5.1],
      ]),
      0,
      10,
    );
    expect(segs).toHaveLength(1);
    expect(segs[0].end).toBeGreaterThan(2.9);
  });

  it('values between the thresholds neither start nor end speech; speech at the end closes at the end', () => {
    expect(speechSegments(probs(5, [[1, 3]], 0.4), 0, 5)).toEqual([]);
    const segs = speechSegments(probs(5, [[4, 5]]), 2, 5);
    expect(segs).toHaveLength(1);
    expect(segs[0].end).toBe(5);
  });
});
