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
): { mono: Float32Array; channels: number; peak?: number } {
  const c = w.channels;
  const frames = w.data.bytes / w.blockAlign;
  const out = alloc(frames);
  const int = w.format === 1;
  const size = int ? 2 : 4;
  const n = frames * c;
  if (w.data.at % size === 0) {
    // typed views where the samples are aligned (the usual 44-byte header): one tight loop per layout
    if (int) return { mono: out, channels: c, peak: intSamples(new Int16Array(bytes, w.data.at, n), c, out) };
    floatSamples(new Float32Array(bytes, w.data.at, n), c, out);
    return { mono: out, channels: c };
  }
  const dv = new DataView(bytes, w.data.at, w.data.bytes);
  const f = Math.fround;
  for (let i = 0, j = 0; i < frames; i++) {
    let s = 0; // summed in float32, as mixToMono sums the decoder's channels
    for (let ch = 0; ch < c; ch++, j++)
      s = f(s + (int ? intSample(dv.getInt16(j * 2, true)) : dv.getFloat32(j * 4, true)));
    out[i] = c > 1 ? s / c : s;
  }
  return { mono: out, channels: c };
}

const UP = Math.fround(1 / 32767); // the decoder's float32 scale for positive samples

/** A 16-bit sample as the decoder gives it: negative / 32768, positive / 32767 (float32). */
function intSample(x: number): number {
  return x < 0 ? x / 32768 : Math.fround(x * UP);
}

/** Mono samples of interleaved 16-bit ones into out; a mono file's peak |sample| comes back too (one pass). */
function intSamples(v: Int16Array, c: number, out: Float32Array): number | undefined {
  const f = Math.fround;
  if (c === 1) {
    let lo = 0;
    let hi = 0;
    for (let i = 0; i < v.length; i++) {
      const x = v[i];
      out[i] = x < 0 ? x / 32768 : x * UP; // the store rounds to float32, as intSample does
      if (x < lo) lo = x;
      else if (x > hi) hi = x;
    }
    return Math.max(-lo / 32768, f(hi * UP));
  }
  for (let i = 0, j = 0; i < out.length; i++) {
    let s = 0;
    for (let ch = 0; ch < c; ch++, j++) s = f(s + intSample(v[j]));
    out[i] = s / c;
  }
  return undefined;
}

function floatSamples(v: Float32Array, c: number, out: Float32Array): void {
  if (c === 1) {
    out.set(v);
    return;
  }
  const f = Math.fround;
  for (let i = 0, j = 0; i < out.length; i++) {
    let s = 0;
    for (let ch = 0; ch < c; ch++, j++) s = f(s + v[j]);
    out[i] = s / c;
  }
}
