/**
 * A WAV already at the app's rate (16 kHz) holds the samples the app works on: read them straight from the file
 * (16-bit integer or 32-bit float PCM), channels averaged, with no decoder and no AudioBuffer. The values are
 * those Chromium's decodeAudioData gives for these files (16-bit: negative samples / 32768, positive / 32767;
 * floats as stored; the browser test "a 16 kHz WAV is read directly" compares them bit for bit).
 */
import type { WavLayout } from './wav-chunks';

/** Whether `w` can be read directly at `rate`. */
export function readsDirectly(w: WavLayout, rate: number): boolean {
  return (
    w.rate === rate &&
    ((w.format === 1 && w.bits === 16) || (w.format === 3 && w.bits === 32)) &&
    w.blockAlign === (w.channels * w.bits) / 8
  );
}

/** The file's samples, channels averaged, into `alloc(frames)`. */
export function readWavDirect(
  bytes: ArrayBuffer,
  w: WavLayout,
  alloc: (n: number) => Float32Array,
): { mono: Float32Array; channels: number } {
  const c = w.channels;
  const frames = w.data.bytes / w.blockAlign;
  const out = alloc(frames);
  const int = w.format === 1;
  const size = int ? 2 : 4;
  const n = frames * c;
  // typed views where the samples are aligned (the usual 44-byte header), else a DataView (little-endian reads)
  const view =
    w.data.at % size === 0 ? (int ? new Int16Array(bytes, w.data.at, n) : new Float32Array(bytes, w.data.at, n)) : null;
  const dv = new DataView(bytes, w.data.at, w.data.bytes);
  const at = (j: number) => (view ? view[j] : int ? dv.getInt16(j * 2, true) : dv.getFloat32(j * 4, true));
  const f = Math.fround;
  const up = f(1 / 32767); // the decoder's float32 scale for positive samples
  for (let i = 0, j = 0; i < frames; i++) {
    let s = 0; // summed in float32, as mixToMono sums the decoder's channels
    for (let ch = 0; ch < c; ch++, j++) {
      const x = at(j);
      s = f(s + (int ? (x < 0 ? x / 32768 : f(x * up)) : x));
    }
    out[i] = c > 1 ? s / c : s;
  }
  return { mono: out, channels: c };
}
