/** mixTracks against the shared vector tests/vectors/mix.json (export/tests/shared/test_audio_mix.py runs it on s2m.shared.audio.mix_tracks). */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { mixTracks } from '../../src/audio/wav';

const vector: { cases: { name: string; tracks: number[][]; mix: number[] }[] } = JSON.parse(
  readFileSync('tests/vectors/mix.json', 'utf8'),
);

describe('track mixing (tests/vectors/mix.json)', () => {
  it.each(vector.cases.map((c) => [c.name, c] as const))('%s', (_name, c) => {
    const got = mixTracks(c.tracks.map((t) => Float32Array.from(t)));
    expect(Array.from(got)).toEqual(c.mix); // bit for bit: both sides sum and divide in float32
  });
});
