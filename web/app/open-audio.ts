/**
 * Opening a recording: check it completely (decode, features) without
 * touching the open project, then — once it is known to be valid and the user
 * agreed — make it the project's recording.
 */
import { type DecodedAudio, decodeAudio } from '../../src/audio/decode';
import { FPS, WINDOW } from '../../src/contracts';
import type { Recording } from '../../src/inference/recording';
import type { SavedFeatures } from '../../src/inference/saved-features';
import type { Segment } from '../../src/motion/marking';
import type { StoredFile } from '../../src/project/project';
import { persist } from './autosave';
import { els, onFiles } from './dom';
import { cancelGeneration, refreshButtons, setClip } from './motion';
import { mayReplace } from './replace';
import { client } from './services';
import { state } from './state';
import { clearMessages, errorText, fmtTime, say, setProgress } from './status';
import { showLoop, timeline } from './timeline-panel';

export interface CheckedAudio {
  file: StoredFile;
  decoded: DecodedAudio;
  recording: Recording;
  /** Milliseconds the features took. */
  ms: number;
  /** Its features were those kept with it in the autosave (not extracted). */
  featuresKept: boolean;
}

export async function fileOf(f: File): Promise<StoredFile> {
  return { name: f.name, type: f.type, bytes: await f.arrayBuffer() };
}

/**
 * Decode `file` and extract its features (or take `savedFeatures`, kept with it in the autosave, when they are its
 * own: src/inference/saved-features.ts). Changes nothing; throws a readable error.
 */
export async function checkAudio(file: StoredFile, savedFeatures?: unknown): Promise<CheckedAudio> {
  setProgress(-1, `Decoding ${file.name}…`);
  try {
    const decoded = await decodeAudio(file.bytes, file.name);
    performance.mark('s2m:decoded');
    setProgress(0, 'Extracting speech features…');
    const t0 = performance.now();
    const recording = await client.prepare(decoded.mono16k, {
      onProgress: (d, t) => setProgress(d / t, `Extracting speech features… ${Math.round((100 * d) / t)}%`),
      saved: savedFeatures,
    });
    const featuresKept = !!savedFeatures && recording.features.data === (savedFeatures as SavedFeatures).data;
    performance.mark(featuresKept ? 's2m:features-kept' : 's2m:features'); // npm run bench:visit reads these marks
    return { file, decoded, recording, ms: performance.now() - t0, featuresKept };
  } finally {
    setProgress(null);
  }
}

/** What the level normalisation did, when it did something a user would notice. */
function levelNote(db: number): string {
  if (Math.abs(db) < 1) return '';
  const dir = db > 0 ? 'raised' : 'lowered';
  return `, its level ${dir} ${Math.abs(db).toFixed(1)} dB to the speech level the model was trained at`;
}

/** Make the checked recording the project's: player, waveform, state. Its marking and motion are the caller's. */
export function useAudio({ file, decoded, recording, ms }: CheckedAudio): void {
  cancelGeneration();
  state.audio = decoded;
  state.recording = recording;
  state.project.audio = file;
  if (els.player.src) URL.revokeObjectURL(els.player.src);
  els.player.src = URL.createObjectURL(new Blob([file.bytes], { type: file.type || 'audio/*' }));
  timeline.setAudio(decoded.mono16k, decoded.duration);
  setProgress(
    null,
    `${file.name}: ${fmtTime(decoded.duration)}.`,
    `${recording.frames} frames at ${FPS} fps; speech features in ${ms.toFixed(0)} ms${levelNote(recording.gainDb)}.`,
  );
  if (decoded.peak < 1e-3)
    say(
      'The recording is silent (its peak is below −60 dBFS). The avatars can only listen; check the file or the microphone.',
      'warn',
    );
  if (recording.frames < WINDOW)
    say(
      `The recording is ${decoded.duration.toFixed(1)} s, shorter than one generator window (${(WINDOW / FPS).toFixed(0)} s); it is padded with silence and the motion trimmed to its length.`,
      'warn',
    );
  refreshButtons();
}

/** No recording (a project without one, or a new project): player and waveform empty, no generation under way. */
export function clearAudio(): void {
  cancelGeneration();
  state.audio = null;
  state.recording = null;
  if (els.player.src) URL.revokeObjectURL(els.player.src);
  els.player.removeAttribute('src');
  els.player.load();
  timeline.setAudio(new Float32Array(0), 0);
}

/** A new recording is open: `segments` (or none), no motion, no loop. */
export function freshProject(segments: Segment[]): void {
  timeline.setSegments(segments, false);
  state.project.motion = null;
  state.project.voices = null; // mouths follow the recording until per-person recordings are imported
  setClip(null, null);
  state.project.view.loop = null;
  showLoop();
  els.sampleAbout.hidden = true;
  persist('audio', 'motion', 'doc');
}

/**
 * Check `file`, ask (unless `ask` is false: the user agreed already), then open
 * it as a new project with `segments`. False when it was refused or declined.
 */
export async function openRecording(file: StoredFile, segments: Segment[] = [], ask = true): Promise<boolean> {
  let checked: CheckedAudio;
  try {
    checked = await checkAudio(file);
  } catch (e) {
    say(`${errorText(e)} Your current project is unchanged.`, 'error');
    return false;
  }
  if (ask && !mayReplace(`Opening ${file.name}`)) {
    setProgress(null, `${file.name} was not opened; your project is unchanged.`);
    return false;
  }
  useAudio(checked);
  freshProject(segments);
  return true;
}

export function installOpenAudio(): void {
  onFiles('file', async ([f]) => {
    clearMessages();
    if (await openRecording(await fileOf(f)))
      say(
        'Now mark who speaks when (hold 1, 2 or 3 while it plays, or drag on a lane), or import labels, then press Generate.',
      );
  });
}
