/**
 * A recording's speech features kept beside its audio in the autosave, so that a repeat visit restores the work
 * without extracting them again (160 ms for the sample on 2 cores, on both cores while the model loads). They are a
 * function of the audio and of the feature and level contracts, so they are used only when all of that still
 * holds: the contracts' fingerprint, the decoded audio's frame count, level (the gain the features were scaled by)
 * and a digest of its samples (a browser whose decoder gives other samples for the same file extracts again) are
 * checked against what they were computed from; anything else, and they are extracted again.
 */
import { featureConfig, SPEECH_DIM, speechLevel } from '../contracts';
import { frameCount } from '../features/framing';
import { recordingGainDb } from '../features/level';

export interface SavedFeatures {
  /** featureFingerprint() when they were computed. */
  fingerprint: string;
  frames: number;
  gainDb: number;
  /** samplesDigest() of the decoded samples they were computed from. */
  samples: string;
  /** [frames × SPEECH_DIM] */
  data: Float32Array;
}

/** FNV-1a (32-bit) over `n` words, `word(i)` each, from `seed`; as 8 hex digits. */
function fnv1a(n: number, word: (i: number) => number, seed = 0x811c9dc5): string {
  let h = seed;
  for (let i = 0; i < n; i++) h = Math.imul(h ^ word(i), 0x01000193) >>> 0;
  return h.toString(16).padStart(8, '0');
}

let fingerprint: string | undefined;

/** FNV-1a of the contracts the features depend on (computed once). */
export function featureFingerprint(): string {
  if (fingerprint === undefined) {
    const text = JSON.stringify({ featureConfig, speechLevel });
    fingerprint = fnv1a(text.length, (i) => text.charCodeAt(i));
  }
  return fingerprint;
}

/** FNV-1a of every sample's float32 bits (~1 ms per minute of 16 kHz audio), with the length. */
export function samplesDigest(x: Float32Array): string {
  const bits = new Uint32Array(x.buffer, x.byteOffset, x.length);
  return fnv1a(bits.length, (i) => bits[i], 0x811c9dc5 ^ x.length);
}

/** The features to keep for a recording's audio (its decoded mono 16 kHz samples). */
export function toSaved(
  f: { frames: number; data: Float32Array; gainDb?: number },
  samples: Float32Array,
): SavedFeatures {
  return {
    fingerprint: featureFingerprint(),
    frames: f.frames,
    gainDb: f.gainDb ?? 0,
    samples: samplesDigest(samples),
    data: f.data,
  };
}

/**
 * The saved features when they were computed from these samples (mono, 16 kHz) under today's contracts, else null
 * (anything read back from storage is checked: shape, type, every value finite).
 */
export function savedFor(
  saved: unknown,
  samples: Float32Array,
): { frames: number; data: Float32Array; gainDb: number } | null {
  const s = saved as Partial<SavedFeatures> | null;
  if (!s || s.fingerprint !== featureFingerprint() || !(s.data instanceof Float32Array)) return null;
  const frames = frameCount(samples.length, featureConfig.sampleRate);
  if (s.frames !== frames || s.data.length !== frames * SPEECH_DIM) return null;
  if (s.samples !== samplesDigest(samples) || s.gainDb !== recordingGainDb(samples)) return null;
  for (let i = 0; i < s.data.length; i++) if (!Number.isFinite(s.data[i])) return null;
  return { frames, data: s.data, gainDb: s.gainDb };
}
