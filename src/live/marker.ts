/**
 * Live voice activity → who speaks at each 30 fps frame. The hysteresis of src/vad/segments.ts (DEFAULT_VAD: on,
 * off, minSilence, pad) run causally: a turn starts at the first VAD frame with p ≥ on (its frames are marked back
 * to that onset, less the pad, so the generator sees the turn from its first syllable) and ends once p < off has
 * lasted minSilence (the marking is of turns, not words). minSpeech cannot be waited for live: it would add its
 * 0.25 s to every onset; a short false start is marked. A frame that is loud (RMS ≥ LOUD_RMS, −34 dBFS) starts a
 * turn already at p ≥ off: soft onsets cross `on` a few frames late (measured: 1–3 frames after Opus), and each
 * participant's own stream is quiet while they listen.
 */
export const LOUD_RMS = 0.02;

import { FPS } from '../contracts';
import { DEFAULT_VAD, type VadOptions } from '../vad/segments';

export class LiveMarker {
  private speaking = false;
  private silentSince = -1; // VAD frame where the current silence began
  private vadFrames = 0;
  /** Frames (30 fps) known so far and who speaks in each (1/0). */
  private marks: number[] = [];
  private readonly o: VadOptions;

  constructor(o: Partial<VadOptions> = {}) {
    this.o = { ...DEFAULT_VAD, ...o };
  }

  /** Feed the next VAD frame's probability (and RMS); returns the first 30 fps frame whose marking changed, or -1. */
  push(p: number, rms = 0): number {
    const i = this.vadFrames++;
    const { frameSeconds, on, off, minSilence, pad } = this.o;
    const endFrame = Math.floor((i + 1) * frameSeconds * FPS); // frames that start before this VAD frame's end
    let changed = -1;
    if (!this.speaking) {
      if (p >= on || (p >= off && rms >= LOUD_RMS)) {
        this.speaking = true;
        this.silentSince = -1;
        changed = Math.max(0, Math.ceil((i * frameSeconds - pad) * FPS - 1e-9)); // as rasterizeMarking rounds
      }
    } else if (p < off) {
      if (this.silentSince < 0) this.silentSince = i;
      if ((i + 1 - this.silentSince) * frameSeconds >= minSilence) {
        this.speaking = false;
        // the turn ended where the silence began (plus the pad): frames after it are not the speaker's
        changed = Math.ceil((this.silentSince * frameSeconds + pad) * FPS - 1e-9);
        this.silentSince = -1;
      }
    } else if (p >= on) this.silentSince = -1;
    const value = this.speaking ? 1 : 0;
    if (changed >= 0) for (let k = changed; k < this.marks.length; k++) this.marks[k] = value;
    while (this.marks.length < endFrame) this.marks.push(value);
    return changed >= 0 && changed < this.marks.length ? changed : -1;
  }

  /** Marking of frame k (0 past what is known). */
  at(k: number): number {
    return this.marks[k] ?? 0;
  }

  get frames(): number {
    return this.marks.length;
  }

  get isSpeaking(): boolean {
    return this.speaking;
  }
}
