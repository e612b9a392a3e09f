/** Generate (or update) the motion from the recording and the marking; cancel. */
import type { Generation } from '../../src/inference/recording';
import { persist } from './autosave';
import { els } from './dom';
import { refreshButtons, setClip, syncVoices } from './motion';
import { client } from './services';
import { state } from './state';
import { clearMessages, errorText, isAbort, say, setProgress } from './status';
import { markingChanged } from './timeline-panel';

export async function generate(): Promise<void> {
  const { audio, recording } = state;
  const meta = client.meta;
  if (!audio || !recording || !meta) return;
  clearMessages();
  const segments = state.project.segments;
  if (segments.length === 0)
    return void say(
      'No speaker is marked yet. Hold 1, 2 or 3 while it plays, drag on a lane, or import labels, then press Generate again.',
      'error',
    );
  const t0 = performance.now();
  let first = 0;
  const progress = (done: number, total: number) =>
    setProgress(done / total, `Generating motion… ${Math.round((100 * done) / total)}%`);
  /** The job's result belongs to this recording only: if another replaced it meanwhile, the result is dropped. */
  const current = () => state.recording === recording;
  syncVoices();
  let job: Generation;
  try {
    setProgress(0, 'Generating motion…');
    job = recording.generate(segments, {
      onPartial: (c, marking, done, total) => {
        if (!current()) return;
        if (!first) first = performance.now() - t0;
        setClip(c, marking);
        progress(done, total);
      },
      onProgress: (done, total) => current() && progress(done, total),
    });
  } catch (e) {
    setProgress(null, '');
    return void say(errorText(e), 'error');
  }
  state.running = job;
  els.cancel.hidden = false;
  refreshButtons();
  try {
    const c = await job.done;
    if (!current()) return;
    state.project.motion = { frames: c.frames, data: c.data, model: meta.name, trained: meta.trained, segments };
    setClip(c, job.marking);
    markingChanged(); // the overlap warning comes back after the messages were cleared
    persist('motion');
    const which =
      job.computed === job.total
        ? `${job.total} windows`
        : `${job.computed} of ${job.total} windows regenerated (the rest unchanged)`;
    setProgress(
      null,
      'Motion ready: press Play (or Space) to watch.',
      `${c.frames} frames, ${which}, in ${(performance.now() - t0).toFixed(0)} ms (first window playable after ${first.toFixed(0)} ms).`,
    );
  } catch (e) {
    if (!current()) return;
    setProgress(null, isAbort(e) ? 'Generation cancelled.' : '');
    if (!isAbort(e)) say(errorText(e), 'error');
  } finally {
    if (state.running === job) {
      state.running = null;
      els.cancel.hidden = true;
    }
    refreshButtons();
  }
}

export function installGenerate(): void {
  els.generate.addEventListener('click', () => void generate());
  els.cancel.addEventListener('click', () => state.running?.cancel());
}
