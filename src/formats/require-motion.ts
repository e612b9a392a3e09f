/** The check every motion export starts with, and its error. */
import type { MotionClip } from '../motion/clip';

export class ExportError extends Error {
  override name = 'ExportError';
}

export function requireMotion(clip: MotionClip | null | undefined): MotionClip {
  if (!clip || clip.frames === 0)
    throw new ExportError('There is no motion to export yet: generate motion first (press Generate), then export.');
  return clip;
}
