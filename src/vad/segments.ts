/**
 * Voice activity → speaker segments. Per-frame speech probabilities (Silero,
 * 32 ms frames) become segments with hysteresis, in the manner of Silero's own
 * `get_speech_timestamps`: speech starts when p ≥ `on`, ends when p < `off`
 * has lasted `minSilence`; segments shorter than `minSpeech` are dropped and
 * each is padded by `pad` on both sides. Pauses inside a turn (< minSilence)
 * stay inside it: the marking is of turns, not of words.
 */
import { featureConfig, VAD_FRAME } from '../contracts';
import type { Segment } from '../motion/marking';

export interface VadOptions {
  frameSeconds: number;
  on: number;
  off: number;
  minSilence: number;
  minSpeech: number;
  pad: number;
}

export const DEFAULT_VAD: VadOptions = {
  frameSeconds: VAD_FRAME / featureConfig.sampleRate, // Silero's 512-sample frames of the app's 16 kHz audio
  on: 0.5,
  off: 0.35,
  minSilence: 0.7,
  minSpeech: 0.25,
  pad: 0.03,
};

export function speechSegments(
  probs: ArrayLike<number>,
  who: number,
  duration: number,
  o: Partial<VadOptions> = {},
): Segment[] {
  const opt = { ...DEFAULT_VAD, ...o };
  const out: Segment[] = [];
  let start = -1;
  let silentSince = -1;
  const close = (endFrame: number) => {
    const s = Math.max(0, start * opt.frameSeconds - opt.pad);
    const e = Math.min(duration, endFrame * opt.frameSeconds + opt.pad);
    if (e - s >= opt.minSpeech) out.push({ start: s, end: e, who });
  };
  for (let i = 0; i < probs.length; i++) {
    const p = probs[i];
    if (start < 0) {
      if (p >= opt.on) {
        start = i;
        silentSince = -1;
      }
    } else if (p < opt.off) {
      if (silentSince < 0) silentSince = i;
      if ((i + 1 - silentSince) * opt.frameSeconds >= opt.minSilence) {
        close(silentSince);
        start = -1;
        silentSince = -1;
      }
    } else if (p >= opt.on) silentSince = -1;
  }
  if (start >= 0) close(silentSince >= 0 ? silentSince : probs.length);
  return out;
}
