/** src/formats/bvh.ts against the shared vector tests/vectors/bvh.json (export/tests/data/test_bvh.py checks the Python writer). */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { CHANNELS, MOTION_DIM } from '../../src/contracts';
import { writeBvh } from '../../src/formats/bvh';

const vector: { person: number; motion44: number[][]; bvh: string } = JSON.parse(
  readFileSync('tests/vectors/bvh.json', 'utf8'),
);

describe('BVH writer (tests/vectors/bvh.json)', () => {
  it('writes the same text as the Python writer, number for number', () => {
    const frames = vector.motion44.length;
    const data = new Float32Array(frames * MOTION_DIM).fill(77); // the other interlocutors' channels must not leak in
    for (const [k, row] of vector.motion44.entries()) data.set(row, k * MOTION_DIM + vector.person * CHANNELS);
    const got = writeBvh({ frames, data }, vector.person).split('\n');
    const want = vector.bvh.split('\n');
    expect(got.length).toBe(want.length);
    want.forEach((line, i) => {
      expect(`${i + 1}: ${got[i]}`).toBe(`${i + 1}: ${line}`);
    });
  });
});
