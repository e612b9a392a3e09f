/**
 * Long WAV files decoded piece by piece, so that a 60-minute recording never
 * exists in memory as a whole-file AudioBuffer beside its 16 kHz mono copy.
 *
 * Each piece is a small WAV (the file's own 'fmt ' chunk, a slice of its
 * 'data') decoded by the browser at 16 kHz with half a second of the file on
 * either side; only the middle is kept. Pieces start on input samples where the
 * input and the 16 kHz output grids coincide (multiples of rate / gcd(rate,
 * 16000)), so the browser's resampler sees the same samples in the same phase as
 * in a whole-file decode: the kept samples equal the whole-file decode to a
 * float ulp (measured in Chromium 156 at 8, 22.05, 44.1 and 48 kHz; the browser
 * test "long WAVs decode in pieces" checks it).
 */

export interface WavLayout {
  /** Byte offset and length of the 'fmt ' chunk, header included. */
  fmt: { at: number; bytes: number };
  /** Byte offset of the first sample, and the data bytes present (whole frames). */
  data: { at: number; bytes: number };
  rate: number;
  channels: number;
  /** Bytes per sample frame (all channels). */
  blockAlign: number;
  /** The format tag (1 integer PCM, 3 IEEE float; WAVE_FORMAT_EXTENSIBLE gives its sub-format's) and bits per sample. */
  format: number;
  bits: number;
}

export const FMT = 0x666d7420; // 'fmt '
export const DATA = 0x64617461; // 'data'

/** The chunks of a RIFF/WAVE file in order (id, offset of its 8-byte header, declared size); none if not a WAV. */
export function* riffChunks(bytes: ArrayBuffer): Generator<{ id: number; at: number; size: number; v: DataView }> {
  const v = new DataView(bytes);
  if (bytes.byteLength < 12 || v.getUint32(0, false) !== 0x52494646 || v.getUint32(8, false) !== 0x57415645) return;
  for (let at = 12; at + 8 <= bytes.byteLength; ) {
    const size = v.getUint32(at + 4, true);
    yield { id: v.getUint32(at, false), at, size, v };
    at += 8 + size + (size & 1);
  }
}

/** A data size that streaming writers put in the header when the length is not known yet (0, or ≥ 0x7FFFF000). */
export const sizeUnknown = (size: number): boolean => size === 0 || size >= 0x7ffff000;

/** Where the samples of a RIFF/WAVE file lie, or null (not a WAV, or a header this reader does not trust). */
export function wavLayout(bytes: ArrayBuffer): WavLayout | null {
  let fmt: WavLayout['fmt'] | null = null;
  let rate = 0;
  let channels = 0;
  let blockAlign = 0;
  let format = 0;
  let bits = 0;
  for (const { id, at, size, v } of riffChunks(bytes)) {
    if (id === FMT && at + 24 <= bytes.byteLength) {
      fmt = { at, bytes: 8 + size };
      format = v.getUint16(at + 8, true);
      channels = v.getUint16(at + 10, true);
      rate = v.getUint32(at + 12, true);
      blockAlign = v.getUint16(at + 20, true);
      bits = v.getUint16(at + 22, true);
      // WAVE_FORMAT_EXTENSIBLE: the sub-format GUID's first two bytes are the format tag
      if (format === 0xfffe && size >= 40 && at + 34 <= bytes.byteLength) format = v.getUint16(at + 32, true);
    } else if (id === DATA) {
      // a size not known to its writer is left to the browser's decoder (decoded whole)
      if (!fmt || sizeUnknown(size) || !(rate > 0) || !(channels > 0) || !(blockAlign > 0)) return null;
      const present = Math.min(size, bytes.byteLength - at - 8);
      const data = { at: at + 8, bytes: present - (present % blockAlign) };
      return { fmt, data, rate, channels, blockAlign, format, bits };
    }
  }
  return null;
}

const gcd = (a: number, b: number): number => (b ? gcd(b, a % b) : a);

/** A WAV holding the file's format and sample frames [f0, f1). */
function pieceWav(bytes: ArrayBuffer, w: WavLayout, f0: number, f1: number): ArrayBuffer {
  const n = (f1 - f0) * w.blockAlign;
  const out = new Uint8Array(12 + w.fmt.bytes + 8 + n);
  const v = new DataView(out.buffer);
  out.set(new Uint8Array(bytes, 0, 12), 0);
  v.setUint32(4, out.length - 8, true);
  out.set(new Uint8Array(bytes, w.fmt.at, w.fmt.bytes), 12);
  const d = 12 + w.fmt.bytes;
  v.setUint32(d, 0x64617461, false);
  v.setUint32(d + 4, n, true);
  out.set(new Uint8Array(bytes, w.data.at + f0 * w.blockAlign, n), d + 8);
  return out.buffer;
}

/**
 * Decode the WAV in pieces of about `pieceSeconds` at `outRate`, averaging its channels into `alloc(length)`.
 * decode(wav) is the browser's decoder at outRate (an OfflineAudioContext's decodeAudioData).
 */
export async function decodeWavInPieces(
  bytes: ArrayBuffer,
  w: WavLayout,
  outRate: number,
  decode: (wav: ArrayBuffer) => Promise<AudioBuffer>,
  alloc: (n: number) => Float32Array,
  pieceSeconds = 60,
): Promise<{ mono: Float32Array; channels: number }> {
  const frames = w.data.bytes / w.blockAlign;
  const g = gcd(w.rate, outRate);
  const q = w.rate / g; // input frames per grid step
  const p = outRate / g; // output samples per grid step
  const step = Math.max(1, Math.round((pieceSeconds * w.rate) / q)) * q;
  const margin = Math.ceil((0.5 * w.rate) / q) * q;
  let mono = alloc(Math.ceil((frames * p) / q));
  for (let a = 0; ; a += step) {
    const b = Math.min(frames, a + step);
    const f0 = Math.max(0, a - margin);
    const f1 = Math.min(frames, b + margin);
    const buf = await decode(pieceWav(bytes, w, f0, f1));
    const skip = ((a - f0) / q) * p;
    const outAt = (a / q) * p;
    // the last piece ends where the file ends: its own length says how long a whole-file decode is
    const keep = Math.max(0, b === frames ? buf.length - skip : ((b - a) / q) * p);
    if (outAt + keep > mono.length) {
      const longer = alloc(outAt + keep);
      longer.set(mono);
      mono = longer;
    }
    const c = buf.numberOfChannels;
    for (let ch = 0; ch < c; ch++) {
      const d = buf.getChannelData(ch);
      for (let i = 0; i < keep; i++) mono[outAt + i] += d[skip + i];
    }
    if (c > 1) for (let i = 0; i < keep; i++) mono[outAt + i] /= c;
    if (b === frames) return { mono: mono.subarray(0, outAt + keep), channels: c };
  }
}
