/**
 * What may replace the open project. Every path that opens something new
 * (audio, recording, project, sample) first checks the new thing completely,
 * then asks here, then replaces: a bad file never costs the user their work.
 */
import type { Segment } from '../../src/motion/marking';
import { sameSegments } from '../../src/timeline/edit';
import { releaseKeptSave } from './autosave';
import { state } from './state';

export const SAMPLE_NAME = 'sample conversation.ogg';
const SAMPLE_MISSING =
  'The sample conversation is missing from this build (public/samples/ holds it; docs/user-guide.md in the project says how to regenerate it).';

/** The sample's true marking: fetched once, for opening the sample and for telling it apart from the user's work. */
let sampleSegments: Segment[] | null = null;
let sampleText: Promise<string> | null = null;

export const sampleLabels = (): Promise<string> =>
  (sampleText ??= fetch('samples/conversation.txt').then((r) => {
    if (!r.ok) throw new Error(SAMPLE_MISSING);
    return r.text();
  }));

/** The sample's marking as the editor holds it (`exact`: from the opened sample, which wins over the early parse). */
export function rememberSampleSegments(segs: Segment[], exact = false): void {
  if (exact || !sampleSegments) sampleSegments = segs.map((s) => ({ ...s }));
}

export const sampleMissing = (): Error => new Error(SAMPLE_MISSING);

/** True when replacing the project would throw away marking the user made (the untouched sample does not count). */
export function hasUserWork(): boolean {
  const p = state.project;
  if (!p.audio || p.segments.length === 0) return false;
  return !(p.audio.name === SAMPLE_NAME && sampleSegments && sameSegments(sampleSegments, p.segments));
}

/** Ask before `what` replaces the user's work (or the saved work that could not be opened); true when they agree. */
export function mayReplace(what: string): boolean {
  const p = state.project;
  if (state.keptSaved !== null) {
    if (
      !confirm(
        `${what} replaces the work saved in this browser, which could not be opened (${state.keptSaved}). Continue?`,
      )
    )
      return false;
    releaseKeptSave();
    return true;
  }
  return (
    !hasUserWork() ||
    confirm(
      `${what} replaces the open project (${p.audio?.name}, ${p.segments.length} marked segments). Export ▸ Project first to keep it. Continue?`,
    )
  );
}
