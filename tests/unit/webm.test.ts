import { describe, expect, it } from 'vitest';
import { setWebmDuration, WebmError, webmDuration } from '../../src/formats/webm';

/** EBML element: id bytes, 1-byte size (< 127), payload. */
const el = (id: number[], payload: number[]) => [...id, 0x80 | payload.length, ...payload];

/** The shape MediaRecorder writes: EBML header, Segment of unknown size, Info without Duration, Tracks, a Cluster. */
function liveWebm(): Uint8Array {
  const header = el(
    [0x1a, 0x45, 0xdf, 0xa3],
    el(
      [0x42, 0x82],
      [...'webm'].map((c) => c.charCodeAt(0)),
    ),
  );
  const info = el(
    [0x15, 0x49, 0xa9, 0x66],
    [...el([0x2a, 0xd7, 0xb1], [0x0f, 0x42, 0x40]), ...el([0x4d, 0x80], [0x43, 0x68])],
  );
  const tracks = el([0x16, 0x54, 0xae, 0x6b], el([0xae], el([0xd7], [1])));
  const cluster = [0x1f, 0x43, 0xb6, 0x75, 0x01, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, ...el([0xe7], [0])];
  return new Uint8Array([
    ...header,
    0x18,
    0x53,
    0x80,
    0x67,
    0x01,
    0xff,
    0xff,
    0xff,
    0xff,
    0xff,
    0xff,
    0xff,
    ...info,
    ...tracks,
    ...cluster,
  ]);
}

describe('WebM duration', () => {
  it('adds Segment ▸ Info ▸ Duration and keeps every other byte', () => {
    const live = liveWebm();
    expect(webmDuration(live)).toBeNull();
    const fixed = setWebmDuration(live, 12.345);
    expect(webmDuration(fixed)).toBeCloseTo(12.345, 9);
    expect(fixed.length).toBe(live.length + 11 + 7); // Duration element + 8-byte Info size
    const tail = live.subarray(live.length - 25);
    expect(Array.from(fixed.subarray(fixed.length - 25))).toEqual(Array.from(tail));
    // again: replaced, not duplicated
    const twice = setWebmDuration(fixed, 3);
    expect(webmDuration(twice)).toBeCloseTo(3, 9);
    expect(twice.length).toBe(fixed.length);
  });

  it('refuses what is not WebM', () => {
    expect(() => setWebmDuration(new Uint8Array([1, 2, 3, 4, 5, 6]), 1)).toThrow(WebmError);
  });
});
