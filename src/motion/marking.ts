/**
 * Speaker marking: segments (start s, end s, interlocutor) edited by the user,
 * rasterised to 3 flags per 30 fps frame in one shared way (Python twin:
 * export/s2m/shared/marking.py). Frame k (time k/30) is marked for p when some
 * segment of p has start ≤ k/30 < end.
 */
import { FPS, PEOPLE } from '../contracts';

export interface Segment {
  start: number; // seconds
  end: number; // seconds, > start
  who: number; // the person, 0-based (a label file names up to 8; the model says how many it animates)
}

export class MarkingError extends Error {
  override name = 'MarkingError';
}

/**
 * Throws MarkingError when a segment names a person beyond the `people` that `who` (a model, the editor) animates,
 * naming both numbers and the fix (twin: marking.check_people in export/s2m/shared/marking.py).
 */
export function checkPeople(segs: Segment[], people: number, who: string): void {
  const most = segs.reduce((m, s) => Math.max(m, s.who + 1), 0);
  if (most > people)
    throw new MarkingError(
      `the marking names ${most} people (up to P${most}), but ${who} animates ${people} (P1 … P${people}): mark at most ${people}, or use a model made for ${most}`,
    );
}

/** Throws MarkingError naming the first malformed segment. */
export function checkSegments(segs: Segment[], duration?: number): void {
  segs.forEach((s, i) => {
    const where = `segment ${i + 1} (${s.start.toFixed(2)}–${s.end.toFixed(2)} s)`;
    if (!Number.isInteger(s.who) || s.who < 0)
      throw new MarkingError(`${where}: the person must be a whole number from 0, got ${s.who}`);
    if (s.who >= PEOPLE)
      throw new MarkingError(
        `${where}: names person ${s.who + 1} (P${s.who + 1}), but this model animates ${PEOPLE} (P1 … P${PEOPLE}): mark at most ${PEOPLE}`,
      );
    if (!Number.isFinite(s.start) || !Number.isFinite(s.end)) throw new MarkingError(`${where}: times must be numbers`);
    if (s.start < 0) throw new MarkingError(`${where}: starts before 0 s`);
    if (s.end <= s.start) throw new MarkingError(`${where}: ends before it starts`);
    if (duration !== undefined && s.start >= duration)
      throw new MarkingError(`${where}: starts after the audio ends (${duration.toFixed(2)} s)`);
  });
}

/** [frames × 3] flags. Segments past the end are clipped to the recording. */
export function rasterizeMarking(segs: Segment[], frames: number): Float32Array {
  const out = new Float32Array(frames * PEOPLE);
  for (const s of segs) {
    const k0 = Math.max(0, Math.ceil(s.start * FPS - 1e-9));
    const k1 = Math.min(frames, Math.ceil(s.end * FPS - 1e-9)); // exclusive
    for (let k = k0; k < k1; k++) out[k * PEOPLE + s.who] = 1;
  }
  return out;
}

/** Seconds during which two or more interlocutors are marked at once. */
export function overlapSeconds(segs: Segment[], frames: number): number {
  const m = rasterizeMarking(segs, frames);
  let n = 0;
  for (let k = 0; k < frames; k++) if (m[k * 3] + m[k * 3 + 1] + m[k * 3 + 2] > 1) n++;
  return n / FPS;
}
