/**
 * Any file Chromium decodes → the original AudioBuffer (for playback) and mono
 * 16 kHz samples (for features): channels averaged (the contract's "mean of
 * channels", not the Web Audio speaker downmix), then resampled by an
 * OfflineAudioContext.
 */
import { featureConfig } from '../contracts';

export class AudioDecodeError extends Error {
  override name = 'AudioDecodeError';
}

export interface DecodedAudio {
  buffer: AudioBuffer;
  mono16k: Float32Array;
  duration: number;
  peak: number;
}

export function mixToMono(buf: AudioBuffer): Float32Array {
  const out = new Float32Array(buf.length);
  for (let c = 0; c < buf.numberOfChannels; c++) {
    const d = buf.getChannelData(c);
    for (let i = 0; i < d.length; i++) out[i] += d[i];
  }
  if (buf.numberOfChannels > 1) for (let i = 0; i < out.length; i++) out[i] /= buf.numberOfChannels;
  return out;
}

export async function resampleMono(mono: Float32Array, fromRate: number, toRate = featureConfig.sampleRate): Promise<Float32Array> {
  if (fromRate === toRate) return mono.slice();
  const n = Math.max(1, Math.round((mono.length * toRate) / fromRate));
  const ctx = new OfflineAudioContext(1, n, toRate);
  const src = ctx.createBuffer(1, mono.length, fromRate);
  src.copyToChannel(mono as Float32Array<ArrayBuffer>, 0);
  const node = ctx.createBufferSource();
  node.buffer = src;
  node.connect(ctx.destination);
  node.start();
  const rendered = await ctx.startRendering();
  return rendered.getChannelData(0).slice();
}

export async function decodeAudio(bytes: ArrayBuffer, fileName: string): Promise<DecodedAudio> {
  if (bytes.byteLength === 0) throw new AudioDecodeError(`"${fileName}" is empty (0 bytes). Choose a recording that has sound in it.`);
  const ctx = new OfflineAudioContext(1, 1, 44100);
  let buffer: AudioBuffer;
  try {
    buffer = await ctx.decodeAudioData(bytes.slice(0));
  } catch {
    throw new AudioDecodeError(`"${fileName}" could not be decoded as audio. Choose a WAV, MP3, OGG, FLAC, WebM or M4A recording.`);
  }
  if (buffer.length === 0) throw new AudioDecodeError(`"${fileName}" decodes to no samples. Choose a recording that has sound in it.`);
  const mono = mixToMono(buffer);
  let peak = 0;
  for (let i = 0; i < mono.length; i++) peak = Math.max(peak, Math.abs(mono[i]));
  return { buffer, mono16k: await resampleMono(mono, buffer.sampleRate), duration: buffer.duration, peak };
}
