/**
 * The motion shown on the stage and the Generate button's state: whether
 * there is motion, and whether it is up to date with the marking.
 */
import { noiseChannels } from '../../src/model/meta';
import type { MotionClip } from '../../src/motion/clip';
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
  b.disabled = !state.audio || !state.recording || !client.meta || state.running !== null;
  // another take: only a generator with a noise input has more than one
  els.take.hidden = !client.meta || noiseChannels(client.meta) === 0 || !state.clip;
  els.take.disabled = b.disabled;
  els.take.textContent = `Another take (now ${(state.project.motion?.take ?? 0) + 1})`;
  els.play.disabled = !state.audio;
}

/** Stop a generation under way (its recording is being replaced: its result must not land in the new project). */
export function cancelGeneration(): void {
  state.running?.cancel();
}

/** The marking the shown motion is drawn with (its mouths are gated by it). */
let shownMarking: Float32Array | null = null;

/** The recording's mouths follow the project's per-person voices where it has them (else the mix). */
export function syncVoices(): void {
  if (state.recording) state.recording.voices = state.project.voices;
}

/** Show `c` (or no motion: everyone at rest) with its marking. */
export function setClip(c: MotionClip | null, marking: Float32Array | null): void {
  // new motion comes with its face and idle life; a restored project's motion gets it here
  syncVoices();
  if (c && marking && state.recording && !c.life) c.life = state.recording.lifeFor(c, marking);
  if (c) c.marking = marking ?? undefined;
  state.clip = c;
  shownMarking = marking;
  stage.setMotion(c);
  refreshButtons();
}

/** The voices changed (per-person recordings imported): the shown motion's faces follow them. */
export function refreshLife(): void {
  if (!state.clip || !shownMarking) return;
  state.clip.life = undefined;
  setClip(state.clip, shownMarking);
}
