/**
 * The open project and what the page derived from it, in one place. Page
 * modules read and write it; nothing here touches the DOM.
 */
import type { DecodedAudio } from '../../src/audio/decode';
import type { WindowCache } from '../../src/inference/window-cache';
import type { MotionClip } from '../../src/motion/clip';
import { emptyProject, type Project } from '../../src/project/project';

export interface Features {
  frames: number;
  data: Float32Array;
}

export const state = {
  /** What is autosaved and exported. */
  project: emptyProject() as Project,
  audio: null as DecodedAudio | null,
  features: null as Features | null,
  clip: null as MotionClip | null,
  /** The generation job under way (its id), or null. */
  running: null as number | null,
  /** Windows already generated for this recording, reused when only part of the marking changes. */
  cache: null as WindowCache | null,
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
