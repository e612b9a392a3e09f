/** Generate (or update) the motion from the recording and the marking; cancel. */
import type { Generation, Recording } from '../../src/inference/recording';
import { type ModelMeta, noiseChannels } from '../../src/model/meta';
import type { MotionClip } from '../../src/motion/clip';
import type { Segment } from '../../src/motion/marking';
import { persist } from './autosave';
import { els } from './dom';
import { refreshButtons, setClip, syncVoices } from './motion';
import { client } from './services';
import { state } from './state';
import { clearMessages, errorText, isAbort, say, setProgress } from './status';
import { markingChanged } from './timeline-panel';

/** When the job started, and how long after its first window became playable (ms; 0 until then). */
interface Timing {
  t0: number;
  first: number;
}

const showProgress = (done: number, total: number) =>
  setProgress(done / total, `Generating motion… ${Math.round((100 * done) / total)}%`);

/** Starts the job, showing its windows as they come while the recording is still the current one; null if it cannot. */
function startJob(
  recording: Recording,
  segments: Segment[],
  take: number,
  timing: Timing,
  current: () => boolean,
): Generation | null {
  try {
    setProgress(0, 'Generating motion…');
    return recording.generate(segments, {
      take,
      onPartial: (c, done, total) => {
        if (!current()) return;
        if (!timing.first) {
          timing.first = performance.now() - timing.t0;
          performance.mark('s2m:first-motion');
        }
        setClip(c, c.marking ?? null);
        showProgress(done, total);
      },
      onProgress: (done, total) => current() && showProgress(done, total),
    });
  } catch (e) {
    setProgress(null, '');
    say(errorText(e), 'error');
    return null;
  }
}

/** Keeps the finished motion in the project, shows it and says how long it took. */
function keepMotion(
  c: MotionClip,
  job: Generation,
  meta: ModelMeta,
  segments: Segment[],
  take: number,
  timing: Timing,
): void {
  performance.mark('s2m:motion-done');
  state.project.motion = { frames: c.frames, data: c.data, model: meta.name, trained: meta.trained, segments, take };
  setClip(c, job.marking);
  markingChanged(); // the overlap warning comes back after the messages were cleared
  persist('motion');
  const which =
    (job.computed === job.total
      ? `${job.total} windows`
      : `${job.computed} of ${job.total} windows regenerated (the rest unchanged)`) +
    (noiseChannels(meta) ? `, take ${take + 1}` : '');
  setProgress(
    null,
    'Motion ready: press Play (or Space) to watch.',
    `${c.frames} frames, ${which}, in ${(performance.now() - timing.t0).toFixed(0)} ms (first window playable after ${timing.first.toFixed(0)} ms).`,
  );
}

/** Waits for the running job and keeps its motion, or says why there is none; then puts the Cancel button away. */
async function awaitJob(job: Generation, current: () => boolean, keep: (c: MotionClip) => void): Promise<void> {
  state.running = job;
  els.cancel.hidden = false;
  refreshButtons();
  try {
    const c = await job.done;
    if (!current()) return;
    keep(c);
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

/**
 * Generates (or updates) the motion of the open recording from its marking: the shown motion's take, or `take` (a
 * generator with a noise input gives another sample of the motion for each take).
 */
export async function generate(take = state.project.motion?.take ?? 0): Promise<void> {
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
  const timing: Timing = { t0: performance.now(), first: 0 };
  /** The job's result belongs to this recording only: if another replaced it meanwhile, the result is dropped. */
  const current = () => state.recording === recording;
  syncVoices();
  const job = startJob(recording, segments, take, timing, current);
  if (!job) return;
  await awaitJob(job, current, (c) => keepMotion(c, job, meta, segments, take, timing));
}

export function installGenerate(): void {
  els.generate.addEventListener('click', () => void generate());
  els.take.addEventListener('click', () => void generate(((state.project.motion?.take ?? 0) + 1) >>> 0));
  els.cancel.addEventListener('click', () => state.running?.cancel());
}
