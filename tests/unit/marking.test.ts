import { describe, expect, it } from 'vitest';
import { checkPeople, checkSegments, MarkingError, overlapSeconds, rasterizeMarking } from '../../src/motion/marking';

describe('speaker marking', () => {
  it('rasterises start ≤ k/30 < end', () => {
    const m = rasterizeMarking(
      [
        { start: 0, end: 1, who: 0 },
        { start: 1, end: 1.5, who: 2 },
      ],
      60,
    );
    expect(m[29 * 3]).toBe(1);
    expect(m[30 * 3]).toBe(0);
    expect(m[30 * 3 + 2]).toBe(1);
    expect(m[45 * 3 + 2]).toBe(0);
  });
  it('marking past the audio is clipped; ending early leaves the rest unmarked (listening)', () => {
    const m = rasterizeMarking([{ start: 0.5, end: 100, who: 1 }], 30);
    expect(m.length).toBe(90);
    expect(m[29 * 3 + 1]).toBe(1);
    const early = rasterizeMarking([{ start: 0, end: 0.5, who: 0 }], 30);
    expect(Array.from(early.subarray(15 * 3)).every((v) => v === 0)).toBe(true);
  });
  it('refuses malformed segments with a message naming them', () => {
    expect(() => checkSegments([{ start: -1, end: 1, who: 0 }])).toThrow(/segment 1 .* starts before 0 s/);
    expect(() => checkSegments([{ start: 2, end: 1, who: 0 }])).toThrow(MarkingError);
    expect(() => checkSegments([{ start: 0, end: 1, who: 3 }])).toThrow(
      /names person 4 \(P4\), but this model animates 3/,
    );
    expect(() => checkSegments([{ start: 0, end: 1, who: -1 }])).toThrow(/whole number from 0/);
    expect(() => checkPeople([{ start: 0, end: 1, who: 4 }], 3, 's2m-conv-gan')).toThrow(
      /names 5 people \(up to P5\), but s2m-conv-gan animates 3 \(P1 … P3\)/,
    );
    expect(() => checkPeople([{ start: 0, end: 1, who: 2 }], 3, 's2m-conv-gan')).not.toThrow();
    expect(() => checkSegments([{ start: 12, end: 13, who: 0 }], 10)).toThrow(/after the audio ends/);
  });
  it('measures overlap between speakers', () => {
    expect(
      overlapSeconds(
        [
          { start: 0, end: 2, who: 0 },
          { start: 1, end: 3, who: 1 },
        ],
        120,
      ),
    ).toBeCloseTo(1, 5);
  });
});
