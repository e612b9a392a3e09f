/**
 * Any file Chromium decodes → mono 16 kHz samples (for features). The file is
 * decoded straight at 16 kHz (decodeAudioData resamples every channel to the
 * context's rate), then the channels are averaged — the contract's "mean of
 * channels", not the Web Audio speaker downmix; both steps are linear, so the
 * order does not matter. Playback uses the file itself (an <audio> element).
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
  /** The file's own sample rate where the container says it (WAV), else the decoded rate. */
  sourceRate: number;
}

/** The sample rate in a WAV header, or null for other containers. */
function sourceRate(bytes: ArrayBuffer): number | null {
  const v = new DataView(bytes);
  if (bytes.byteLength < 28 || v.getUint32(0, false) !== 0x52494646 || v.getUint32(8, false) !== 0x57415645)
    return null;
  return v.getUint32(24, true);
}

export function mixToMono(buf: AudioBuffer): Float32Array {
  if (buf.numberOfChannels === 1) return buf.getChannelData(0); // no copy for mono files
  const out = new Float32Array(buf.length);
  for (let c = 0; c < buf.numberOfChannels; c++) {
    const d = buf.getChannelData(c);
    for (let i = 0; i < d.length; i++) out[i] += d[i];
  }
  for (let i = 0; i < out.length; i++) out[i] /= buf.numberOfChannels;
  return out;
}

export async function decodeAudio(bytes: ArrayBuffer, fileName: string): Promise<DecodedAudio> {
  if (bytes.byteLength === 0)
    throw new AudioDecodeError(`"${fileName}" is empty (0 bytes). Choose a recording that has sound in it.`);
  const ctx = new OfflineAudioContext(1, 1, featureConfig.sampleRate);
  let buffer: AudioBuffer;
  try {
    buffer = await ctx.decodeAudioData(bytes.slice(0));
  } catch {
    throw new AudioDecodeError(
      `"${fileName}" could not be decoded as audio. Choose a WAV, MP3, OGG, FLAC, WebM or M4A recording.`,
    );
  }
  if (buffer.length === 0)
    throw new AudioDecodeError(`"${fileName}" decodes to no samples. Choose a recording that has sound in it.`);
  const mono = mixToMono(buffer);
  let peak = 0;
  for (let i = 0; i < mono.length; i++) peak = Math.max(peak, Math.abs(mono[i]));
  // decodeAudioData has resampled every channel to the context's rate (16 kHz).
  return { buffer, mono16k: mono, duration: buffer.duration, peak, sourceRate: sourceRate(bytes) ?? buffer.sampleRate };
}
