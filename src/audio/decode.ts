/**
 * Any file Chromium decodes → mono 16 kHz samples (for features). The file is
 * decoded straight at 16 kHz (decodeAudioData resamples every channel to the
 * context's rate), then the channels are averaged — the contract's "mean of
 * channels", not the Web Audio speaker downmix; both steps are linear, so the
 * order does not matter. WAV files over 10 minutes are decoded in pieces
 * (wav-chunks.ts), everything else whole; a WAV already at 16 kHz is read without a decoder (wav-direct.ts).
 * Playback uses the file itself (an <audio> element).
 */
import { featureConfig } from '../contracts';
import { DATA, decodeWavInPieces, FMT, riffChunks, sizeUnknown, wavLayout } from './wav-chunks';
import { readsDirectly, readWavDirect } from './wav-direct';

export class AudioDecodeError extends Error {
  override name = 'AudioDecodeError';
}

export interface DecodedAudio {
  /** Channels in the file (the decoded AudioBuffer itself is not kept: it would hold every channel for as long as
   * the recording is open, several times the 16 kHz mono the app works on). */
  channels: number;
  mono16k: Float32Array;
  duration: number;
  peak: number;
  /** The file's own sample rate where the container says it (WAV), else the decoded rate. */
  sourceRate: number;
  /** How it was read: straight from a 16 kHz WAV, or by the browser's decoder (whole or in pieces). */
  via: 'file' | 'decoder' | 'pieces';
}

/** The sample rate in a WAV header, or null for other containers. */
function sourceRate(bytes: ArrayBuffer): number | null {
  for (const { id, at, v } of riffChunks(bytes))
    if (id === FMT && at + 16 <= bytes.byteLength) return v.getUint32(at + 12, true);
  return null;
}

/** The shortest recording the page opens: shorter ones cannot be marked or animated meaningfully. */
export const MIN_SECONDS = 0.5;

/**
 * A WAV whose data chunk announces more bytes than the file holds was cut off
 * (an interrupted download or copy): decoders play the part that is there,
 * which would open a silent 0.0 s "recording". Returns the announced and the
 * present seconds, or null when the file is not a truncated WAV. Sizes of 0
 * or ≥ 0x7FFFF000 are streaming writers' "unknown" and are not counted.
 */
export function wavTruncation(bytes: ArrayBuffer): { announced: number; present: number } | null {
  let bytesPerSecond = 0;
  for (const { id, at, size, v } of riffChunks(bytes)) {
    if (id === FMT && at + 20 <= bytes.byteLength) bytesPerSecond = v.getUint32(at + 16, true);
    if (id === DATA) {
      const present = bytes.byteLength - at - 8;
      // a size its writer did not know yet (0xFFFFFFFF among them) promises nothing
      if (sizeUnknown(size) || size <= present || bytesPerSecond === 0) return null;
      return { announced: size / bytesPerSecond, present: present / bytesPerSecond };
    }
  }
  return null;
}

/**
 * Samples the feature Workers can read without a copy each: shared memory where the page is cross-origin isolated
 * (as the app is: npm start sends COOP/COEP), else an ordinary array (the Workers then get copies).
 */
export function sharedSamples(n: number): Float32Array {
  const shared = typeof SharedArrayBuffer !== 'undefined' && globalThis.crossOriginIsolated === true;
  return shared ? new Float32Array(new SharedArrayBuffer(n * 4)) : new Float32Array(n);
}

export function mixToMono(buf: AudioBuffer): Float32Array {
  const out = sharedSamples(buf.length);
  if (buf.numberOfChannels === 1) {
    out.set(buf.getChannelData(0)); // the AudioBuffer itself is dropped after decoding
    return out;
  }
  for (let c = 0; c < buf.numberOfChannels; c++) {
    const d = buf.getChannelData(c);
    for (let i = 0; i < d.length; i++) out[i] += d[i];
  }
  for (let i = 0; i < out.length; i++) out[i] /= buf.numberOfChannels;
  return out;
}

/** WAVs longer than this are decoded in pieces (wav-chunks.ts); shorter ones whole, which is ~40 ms faster for 214 s. */
export const PIECES_OVER_SECONDS = 600;

export async function decodeAudio(
  bytes: ArrayBuffer,
  fileName: string,
  opts: { piecesOverSeconds?: number; viaDecoder?: boolean } = {},
): Promise<DecodedAudio> {
  if (bytes.byteLength === 0)
    throw new AudioDecodeError(`"${fileName}" is empty (0 bytes). Choose a recording that has sound in it.`);
  const cut = wavTruncation(bytes);
  if (cut)
    throw new AudioDecodeError(
      `"${fileName}" is cut off: its header announces ${cut.announced.toFixed(1)} s of audio but the file holds only ${cut.present.toFixed(1)} s (an interrupted download or copy?). Copy or export the recording again.`,
    );
  const sr = featureConfig.sampleRate;
  // decodeAudioData detaches what it is given, hence the copies (the caller keeps its bytes)
  const decode = (b: ArrayBuffer) => new OfflineAudioContext(1, 1, sr).decodeAudioData(b);
  const wav = wavLayout(bytes);
  let mono: Float32Array;
  let channels: number;
  let via: DecodedAudio['via'] = 'decoder';
  let peak: number | undefined; // the direct read of a mono 16-bit file finds it on the way
  try {
    const over = opts.piecesOverSeconds ?? PIECES_OVER_SECONDS;
    if (wav && wav.data.bytes > 0 && readsDirectly(wav, sr) && !opts.viaDecoder) {
      ({ mono, channels, peak } = readWavDirect(bytes, wav, sharedSamples));
      via = 'file';
    } else if (wav && wav.data.bytes > 0 && wav.data.bytes / wav.blockAlign / wav.rate > over) {
      ({ mono, channels } = await decodeWavInPieces(bytes, wav, sr, decode, sharedSamples));
      via = 'pieces';
    } else {
      const buffer = await decode(bytes.slice(0));
      mono = mixToMono(buffer);
      channels = buffer.numberOfChannels;
    }
  } catch (e) {
    if (e instanceof RangeError) {
      // an allocation the tab was refused: the decoded audio alone needs 4 bytes per sample at 16 kHz
      const minutes = wav ? wav.data.bytes / wav.blockAlign / wav.rate / 60 : null;
      throw new AudioDecodeError(
        `"${fileName}" is too long for the memory this browser tab may use${minutes ? ` (${minutes.toFixed(0)} minutes need about ${Math.ceil((minutes * 60 * sr * 4 * 2.5) / 2 ** 20)} MiB)` : ''}. Close other tabs and try again, or split the recording into parts of an hour or less; nothing open was changed.`,
      );
    }
    throw new AudioDecodeError(
      `"${fileName}" could not be decoded as audio. Choose a WAV, MP3, OGG, FLAC, WebM or M4A recording.`,
    );
  }
  const duration = mono.length / sr; // decodeAudioData resampled every channel to the context's rate (16 kHz)
  if (mono.length === 0)
    throw new AudioDecodeError(`"${fileName}" decodes to no samples. Choose a recording that has sound in it.`);
  if (duration < MIN_SECONDS)
    throw new AudioDecodeError(
      `"${fileName}" is only ${duration.toFixed(2)} s long; a conversation needs at least ${MIN_SECONDS} s. Choose the full recording.`,
    );
  if (peak === undefined) {
    peak = 0;
    for (let i = 0; i < mono.length; i++) peak = Math.max(peak, Math.abs(mono[i]));
  }
  return { channels, mono16k: mono, duration, peak, sourceRate: sourceRate(bytes) ?? sr, via };
}
