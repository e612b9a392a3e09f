/**
 * The open project and what the page derived from it, in one place. Page
 * modules read and write it; nothing here touches the DOM.
 */
import type { DecodedAudio } from '../../src/audio/decode';
import type { Generation, Recording } from '../../src/inference/recording';
import type { MotionClip } from '../../src/motion/clip';
import { emptyProject, type Project } from '../../src/project/project';

export const state = {
  /** What is autosaved and exported. */
  project: emptyProject() as Project,
  audio: null as DecodedAudio | null,
  /** The open recording made ready for generation (its features and the windows generated for it). */
  recording: null as Recording | null,
  clip: null as MotionClip | null,
  /** The generation under way, or null. */
  running: null as Generation | null,
  /** A cancellable job other than generation (the video export), or null. */
  busy: null as AbortController | null,
  /** True while a saved or opened project is being applied: changes then are not autosaved. */
  restoring: true,
  /**
   * Why the work saved in this browser could not be opened, while it is kept: autosave is paused (so it is not
   * overwritten) until the user agrees to replace it or starts a new project. Null when there is nothing kept.
   */
  keptSaved: null as string | null,
};
