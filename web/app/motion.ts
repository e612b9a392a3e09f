/**
 * The motion shown on the stage and the Generate button's state: whether
 * there is motion, and whether it is up to date with the marking.
 */
import type { MotionClip } from '../../src/motion/clip';
import { lifeFromFeatures } from '../../src/motion/life';
import { sameSegments } from '../../src/timeline/edit';
import { els } from './dom';
import { client, stage } from './services';
import { state } from './state';

/** Whether the motion was generated from the marking as it is now. */
export function motionUpToDate(): boolean {
  return !!state.clip && sameSegments(state.project.motion?.segments, state.project.segments);
}

export function refreshButtons(): void {
  const stale = !!state.clip && !motionUpToDate();
  const b = els.generate;
  b.textContent = !state.clip ? 'Generate motion' : stale ? 'Update motion (marking changed)' : 'Motion up to date ✓';
  b.title = !state.clip
    ? 'Generate the three avatars’ motion from the recording and the marking'
    : stale
      ? 'The marking changed since the motion was generated: regenerate the windows it touches'
      : 'The motion matches the marking; press to generate it again';
  b.classList.toggle('stale', stale);
  b.disabled = !state.audio || !state.features || !client.meta || state.running !== null;
  els.play.disabled = !state.audio;
}

/** Stop a generation under way (its recording is being replaced: its result must not land in the new project). */
export function cancelGeneration(): void {
  if (state.running !== null) client.cancel(state.running);
}

/** Show `c` (or no motion: everyone at rest) with its marking. */
export function setClip(c: MotionClip | null, marking: Float32Array | null): void {
  // a restored project's motion gets its face and idle life back from the recording (the client adds it to new motion)
  if (c && !c.life && marking && state.features)
    c.life = lifeFromFeatures(state.features.data, marking, c.data, Math.min(c.frames, state.features.frames));
  state.clip = c;
  stage.setMotion(c, marking);
  refreshButtons();
}
