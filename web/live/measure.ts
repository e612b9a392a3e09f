/**
 * Latency of live motion, measured on what the page shows. An onset is a participant's stream turning audible
 * (LiveSession.audibleOnsets: the capture time of the loud audio, i.e. the speech as it arrived in the stream)
 * while they were shown listening — a turn, not a pause inside one. From each, the time until
 * - the speaker is shown with a pose generated knowing they speak (the marking the generator was given), and
 * - both listeners are shown looking at the speaker (src/motion/gaze.ts lookedAt), when they were not already;
 * and how much the speaker's arms move in the 2 s after the onset against the 2 s before (they listened then).
 */
import { layout } from '../../src/contracts';
import { lookedAt } from '../../src/motion/gaze';

export interface Shown {
  /** performance.now() when it was shown. */
  wall: number;
  /** performance.now() when the audio of the frame shown was captured. */
  heardAt: number;
  pose: Float32Array;
  marking: Float32Array;
}
export interface Onset {
  who: number;
  /** performance.now() ms at which the onset's audio was captured. */
  wall: number;
}
export interface Latency {
  speakerMs: number[];
  gazeMs: number[];
  /** Per onset: the speaker's mean arm change per frame after ÷ before (> 1: they gesture more when speaking). */
  armRatio: number[];
}

const { start: A0, end: A1 } = layout.armChannels;

/** Mean change per shown frame of who's arm channels, over frames whose audio was heard in [t0, t1) ms. */
function armSpeed(shown: Shown[], who: number, t0: number, t1: number): number {
  let s = 0;
  let n = 0;
  for (let i = 1; i < shown.length; i++) {
    const h = shown[i].heardAt;
    if (h < t0 || h >= t1 || h <= shown[i - 1].heardAt) continue;
    for (let c = A0; c < A1; c++) s += Math.abs(shown[i].pose[who * 44 + c] - shown[i - 1].pose[who * 44 + c]);
    n++;
  }
  return n ? s / n : 0;
}

/** Onsets of turns: the participant was not shown speaking just before (the last 5 samples, if any). */
export function turnOnsets(shown: Shown[], onsets: Onset[]): Onset[] {
  return onsets.filter((o) =>
    shown
      .filter((s) => s.wall < o.wall)
      .slice(-5)
      .every((s) => s.marking[o.who] < 0.5),
  );
}

export function measureLatency(shown: Shown[], onsets: Onset[]): Latency {
  const out: Latency = { speakerMs: [], gazeMs: [], armRatio: [] };
  for (const o of onsets) {
    const wall = o.wall;
    const after = shown.filter((s) => s.wall >= wall);
    // shown speaking, in a frame heard after the onset was sent (not the end of an earlier turn of theirs)
    const spoke = after.find((s) => s.heardAt >= wall - 100 && s.marking[o.who] > 0.5);
    if (spoke) out.speakerMs.push(spoke.wall - wall);
    const listeners = [0, 1, 2].filter((q) => q !== o.who);
    const looks = (s: Shown) => listeners.every((q) => lookedAt(s.pose, q) === o.who);
    const before = shown.filter((s) => s.wall < wall).slice(-5);
    if (before.length && !before.every(looks)) {
      const turned = after.find(looks);
      if (turned) out.gazeMs.push(turned.wall - wall);
    }
    const b = armSpeed(shown, o.who, wall - 2000, wall);
    const a = armSpeed(shown, o.who, wall, wall + 2000);
    if (b > 0) out.armRatio.push(a / b);
  }
  return out;
}
