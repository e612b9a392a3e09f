/** The direct read of a 16 kHz WAV (src/audio/wav-direct.ts) against a plain per-sample reference. */
import { expect, it } from 'vitest';
import { wavLayout } from '../../src/audio/wav-chunks';
import { readWavDirect } from '../../src/audio/wav-direct';

const f = Math.fround;

/** A WAV of interleaved samples (Int16 or Float32 values), with a `pad`-byte chunk before its data. */
function wav(values: number[], channels: number, float: boolean, pad = 0): ArrayBuffer {
  const size = float ? 4 : 2;
  const extra = pad ? 8 + pad + (pad & 1) : 0;
  const b = new DataView(new ArrayBuffer(44 + extra + values.length * size));
  const text = (at: number, s: string) => {
    for (let i = 0; i < s.length; i++) b.setUint8(at + i, s.charCodeAt(i));
  };
  text(0, 'RIFF');
  b.setUint32(4, b.byteLength - 8, true);
  text(8, 'WAVE');
  text(12, 'fmt ');
  b.setUint32(16, 16, true);
  b.setUint16(20, float ? 3 : 1, true);
  b.setUint16(22, channels, true);
  b.setUint32(24, 16000, true);
  b.setUint32(28, 16000 * channels * size, true);
  b.setUint16(32, channels * size, true);
  b.setUint16(34, size * 8, true);
  let at = 36;
  if (pad) {
    text(at, 'junk');
    b.setUint32(at + 4, pad, true);
    at += extra;
  }
  text(at, 'data');
  b.setUint32(at + 4, values.length * size, true);
  for (let i = 0; i < values.length; i++)
    if (float) b.setFloat32(at + 8 + 4 * i, values[i], true);
    else b.setInt16(at + 8 + 2 * i, values[i], true);
  return b.buffer;
}

/** What Chromium's decoder gives, one sample at a time (the reference the fast loops must equal bit for bit). */
function reference(values: number[], channels: number, float: boolean): Float32Array {
  const out = new Float32Array(values.length / channels);
  for (let i = 0; i < out.length; i++) {
    let s = 0;
    for (let c = 0; c < channels; c++) {
      const x = values[i * channels + c];
      s = f(s + (float ? f(x) : x < 0 ? x / 32768 : f(x * f(1 / 32767))));
    }
    out[i] = channels > 1 ? s / channels : s;
  }
  return out;
}

const ints = [0, 1, -1, 32767, -32768, 12345, -23456, 7, -7, 30000, -29999, 2];
const read = (bytes: ArrayBuffer) => {
  const layout = wavLayout(bytes);
  if (!layout) throw new Error('not a WAV');
  return readWavDirect(bytes, layout, (n) => new Float32Array(n));
};

it('16-bit mono and stereo equal the per-sample reference, with the extremes; mono gives its peak', () => {
  for (const channels of [1, 2, 3]) {
    const r = read(wav(ints, channels, false));
    expect(Array.from(r.mono)).toEqual(Array.from(reference(ints, channels, false)));
    expect(r.channels).toBe(channels);
    if (channels === 1)
      expect(r.peak).toBe(1); // −32768 / 32768
    else expect(r.peak).toBeUndefined(); // the caller measures it
  }
  const quiet = [3, -2, 5, 0];
  expect(read(wav(quiet, 1, false)).peak).toBe(Math.max(...reference(quiet, 1, false).map(Math.abs)));
});

it('32-bit float, aligned and after a 2-byte chunk (read through a DataView), mono and stereo', () => {
  const floats = [0.5, -0.25, 1e-8, -1, 0.999, 0.1, -0.3, 0.7];
  for (const pad of [0, 2]) {
    for (const channels of [1, 2]) {
      const r = read(wav(floats, channels, true, pad));
      expect(Array.from(r.mono)).toEqual(Array.from(reference(floats, channels, true)));
    }
  }
});
