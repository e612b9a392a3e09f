/**
 * Live voice activity → who speaks at each 30 fps frame. The hysteresis of src/vad/segments.ts (DEFAULT_VAD: on,
 * off, minSilence, pad) run causally: a turn starts at the first VAD frame with p ≥ on (its frames are marked back
 * to that onset, less the pad, so the generator sees the turn from its first syllable) and ends once p < off has
 * lasted minSilence (the marking is of turns, not words). minSpeech cannot be waited for live: it would add its
 * 0.25 s to every onset. A frame that is loud (RMS ≥ LOUD_RMS, −34 dBFS) starts a turn already at p ≥ off: soft
 * onsets cross `on` a few frames late (measured: 1–3 frames after Opus), and each participant's own stream is
 * quiet while they listen.
 *
 * Onsets before the VAD is sure: Silero's probability can take 100–450 ms to cross `on` on a soft onset, so the
 * energy leads. A frame ONSET_RISE_DB above the stream's noise floor (and above ONSET_MIN_RMS, with a VAD
 * probability of at least ONSET_MIN_P) starts a tentative turn at once. The VAD then confirms it (the usual start condition within CONFIRM_SECONDS) or it is retracted:
 * its frames are marked listening again, and push() returns the first of them, as for any change. A cough, a
 * click or a breath is thus marked for at most CONFIRM_SECONDS.
 *
 * Turn-taking: a turn ends only after minSilence (0.7 s) of silence, so a reply that follows within it would be
 * generated beside a speaker still marked speaking. When another participant's turn is confirmed by the VAD (an
 * energy onset that may yet be retracted does not count), LiveEngine calls yieldFloor() on the others: a speaker
 * silent for at least YIELD_SILENCE_SECONDS (p < off now, and no frame since the silence began reached `on`) is marked listening from their silence's
 * start at once, which is where the offline marking ends their turn if they stay silent; if they speak again
 * within minSilence, live mode starts a new turn where offline would have kept one.
 */
export const LOUD_RMS = 0.02;
/** dB above the noise floor that start a tentative turn. */
export const ONSET_RISE_DB = 15;
/** The quietest frame (RMS, about −48 dBFS) that may start one. */
export const ONSET_MIN_RMS = 0.004;
/**
 * The least VAD probability with which the energy may start one (clicks and keys score ~0; speech rises at once).
 * Measured in tests/unit/onsets.test.ts with the re-armed VAD (contracts/vad-io.json): at 0.1, 9 of two minutes'
 * noise events started a tentative turn (retracted); at 0.2, 2, with the same onset latency (p50 31 / p95 59 ms).
 */
export const ONSET_MIN_P = 0.2;
/** The least silence of a speaker that another's confirmed turn ends at once (a shorter one is a breath). */
export const YIELD_SILENCE_SECONDS = 0.15;
/** How long a tentative turn waits for the VAD. */
export const CONFIRM_SECONDS = 0.45;
/** How fast the noise floor follows a rising level (dB per second); it follows a falling one at once. */
export const FLOOR_RISE_DB_PER_S = 1.5;

import { FPS } from '../contracts';
import { DEFAULT_VAD, type VadOptions } from '../vad/segments';

export class LiveMarker {
  private speaking = false;
  private silentSince = -1; // VAD frame where the current silence began
  private vadFrames = 0;
  /** Frames (30 fps) known so far and who speaks in each (1/0). */
  private marks: number[] = [];
  private readonly o: VadOptions;
  private floorDb = Number.POSITIVE_INFINITY; // the stream's noise floor
  private tentativeSince = -1; // VAD frame of an unconfirmed onset
  private tentativeFrame = -1; // its first 30 fps frame
  private lastP = 0; // the newest frame's probability
  /** Onsets retracted so far (the VAD never confirmed them). */
  retracted = 0;

  /** energyOnsets false: turns start only when the VAD is sure (the reference the onsets are measured against). */
  constructor(
    o: Partial<VadOptions> = {},
    private readonly energyOnsets = true,
  ) {
    this.o = { ...DEFAULT_VAD, ...o };
  }

  /** Feed the next VAD frame's probability (and RMS); returns the first 30 fps frame whose marking changed, or -1. */
  push(p: number, rms = 0): number {
    const i = this.vadFrames++;
    this.lastP = p;
    const { frameSeconds, on, off, pad } = this.o;
    const endFrame = Math.floor((i + 1) * frameSeconds * FPS); // frames that start before this VAD frame's end
    const db = 20 * Math.log10(rms + 1e-9);
    const rise = this.energyOnsets && p >= ONSET_MIN_P && db >= this.floorDb + ONSET_RISE_DB && rms >= ONSET_MIN_RMS;
    this.floorDb = Math.min(db, this.floorDb + FLOOR_RISE_DB_PER_S * frameSeconds);
    const sure = p >= on || (p >= off && rms >= LOUD_RMS);
    const onsetFrame = () => Math.max(0, Math.ceil((i * frameSeconds - pad) * FPS - 1e-9)); // as rasterizeMarking
    let changed = -1;
    if (this.tentativeSince >= 0) {
      changed = this.settle(i, sure);
      if (changed >= 0) this.floorDb = Math.max(this.floorDb, db); // the retracted sound is background now
    } else if (!this.speaking) {
      if (sure || rise) {
        this.speaking = true;
        this.silentSince = -1;
        changed = onsetFrame();
        // the first frame this turn marks: its onset frame, or the newest frame if the onset is not known yet
        if (!sure) [this.tentativeSince, this.tentativeFrame] = [i, Math.min(changed, this.marks.length)];
      }
    } else changed = this.continueTurn(i, p);
    const value = this.speaking ? 1 : 0;
    if (changed >= 0) for (let k = changed; k < this.marks.length; k++) this.marks[k] = value;
    while (this.marks.length < endFrame) this.marks.push(value);
    return changed >= 0 && changed < this.marks.length ? changed : -1;
  }

  /** A tentative turn: confirmed by the VAD (it goes on as a turn), retracted after CONFIRM_SECONDS, or waiting. */
  private settle(i: number, sure: boolean): number {
    if (sure) {
      this.tentativeSince = -1;
      return -1;
    }
    if ((i + 1 - this.tentativeSince) * this.o.frameSeconds < CONFIRM_SECONDS) return -1;
    this.speaking = false;
    this.tentativeSince = -1;
    this.retracted++;
    return this.tentativeFrame;
  }

  /** A confirmed turn: it ends once p < off has lasted minSilence. */
  private continueTurn(i: number, p: number): number {
    const { frameSeconds, on, off, minSilence } = this.o;
    if (p >= on) this.silentSince = -1;
    if (p >= off) return -1;
    if (this.silentSince < 0) this.silentSince = i;
    if ((i + 1 - this.silentSince) * frameSeconds < minSilence) return -1;
    return this.endAtSilence();
  }

  /** End the turn where its silence began (plus the pad): frames after it are not the speaker's. Returns that frame. */
  private endAtSilence(): number {
    this.speaking = false;
    const changed = Math.ceil((this.silentSince * this.o.frameSeconds + this.o.pad) * FPS - 1e-9);
    this.silentSince = -1;
    return changed;
  }

  /**
   * Another participant took the floor: a turn whose speaker is already silent (p < off, not yet for minSilence)
   * ends where that silence began, as it would have once minSilence had passed. Returns the first frame changed,
   * or -1 (not speaking, or still sounding).
   */
  yieldFloor(): number {
    if (!this.speaking || this.silentSince < 0 || this.tentativeSince >= 0 || this.lastP >= this.o.off) return -1;
    if ((this.vadFrames - this.silentSince) * this.o.frameSeconds < YIELD_SILENCE_SECONDS) return -1;
    const changed = this.endAtSilence();
    for (let k = changed; k < this.marks.length; k++) this.marks[k] = 0;
    return changed < this.marks.length ? changed : -1;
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

  /** Speaking on the energy alone, the VAD not yet sure. */
  get isTentative(): boolean {
    return this.tentativeSince >= 0;
  }
}
