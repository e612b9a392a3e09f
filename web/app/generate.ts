/** Generate (or update) the motion from the recording and the marking; cancel. */
import { WindowCache } from '../../src/inference/window-cache';
import { checkSegments, rasterizeMarking } from '../../src/motion/marking';
import { persist } from './autosave';
import { els } from './dom';
import { refreshButtons, setClip } from './motion';
import { client } from './services';
import { state } from './state';
import { clearMessages, errorText, isAbort, say, setProgress } from './status';
import { markingChanged } from './timeline-panel';

export async function generate(): Promise<void> {
  const { audio, features } = state;
  const meta = client.meta;
  if (!audio || !features || !meta) return;
  clearMessages();
  const segments = state.project.segments;
  if (segments.length === 0)
    return void say(
      'No speaker is marked yet. Hold 1, 2 or 3 while it plays, drag on a lane, or import labels, then press Generate again.',
      'error',
    );
  try {
    checkSegments(segments, audio.duration);
  } catch (e) {
    return void say(errorText(e), 'error');
  }
  const marking = rasterizeMarking(segments, features.frames);
  const t0 = performance.now();
  let first = 0;
  const progress = (done: number, total: number) =>
    setProgress(done / total, `Generating motion… ${Math.round((100 * done) / total)}%`);
  setProgress(0, 'Generating motion…');
  state.cache ??= new WindowCache(features.frames, meta.io.inferenceHop);
  /** The job's result belongs to this recording only: if another replaced it meanwhile, the result is dropped. */
  const current = () => state.audio === audio;
  const job = client.generate(features.data, marking, features.frames, state.cache, {
    onPartial: (c, done, total) => {
      if (!current()) return;
      if (!first) first = performance.now() - t0;
      setClip(c, marking);
      progress(done, total);
    },
    onProgress: (done, total) => current() && progress(done, total),
  });
  state.running = job.id;
  els.cancel.hidden = false;
  refreshButtons();
  try {
    const c = await job.done;
    if (!current()) return;
    state.project.motion = { frames: c.frames, data: c.data, model: meta.name, trained: meta.trained, segments };
    setClip(c, marking);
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
    if (state.running === job.id) {
      state.running = null;
      els.cancel.hidden = true;
    }
    refreshButtons();
  }
}

export function installGenerate(): void {
  els.generate.addEventListener('click', () => void generate());
  els.cancel.addEventListener('click', () => state.running !== null && client.cancel(state.running));
}
