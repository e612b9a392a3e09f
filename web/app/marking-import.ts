/**
 * Marking from files: a label track (Audacity or CSV), or one recording per
 * interlocutor, marked by voice activity (Silero VAD in a Worker). Either is
 * checked completely before it replaces the marking, and Undo takes it back.
 */
import { type DecodedAudio, decodeAudio } from '../../src/audio/decode';
import { encodeWav, mixTracks } from '../../src/audio/wav';
import { featureConfig, PEOPLE } from '../../src/contracts';
import { trackVoices } from '../../src/motion/life';
import { checkPeople } from '../../src/motion/marking';
import { parseLabels } from '../../src/timeline/labels';
import { persist } from './autosave';
import { onFiles } from './dom';
import { refreshLife } from './motion';
import { openRecording } from './open-audio';
import { client, vad } from './services';
import { state } from './state';
import { clearMessages, errorText, say, setProgress } from './status';
import { timeline } from './timeline-panel';

async function importLabels(f: File): Promise<void> {
  clearMessages();
  if (!state.audio) return void say('Open the recording first, then import its labels.', 'error');
  try {
    const segs = parseLabels(await f.text(), f.name, state.audio.duration);
    // validated before it replaces anything: the editor's lanes and the model are three people's
    checkPeople(segs, PEOPLE, `the model ${client.meta?.name ?? ''}`.trim());
    timeline.setSegments(segs, true);
    say(`Imported ${segs.length} segments from ${f.name} (Undo takes it back).`);
  } catch (e) {
    say(errorText(e), 'error');
  }
}

async function decodeAll(files: File[]): Promise<DecodedAudio[]> {
  const tracks: DecodedAudio[] = [];
  for (const [i, f] of files.entries()) {
    setProgress(i / files.length, `Decoding ${f.name}…`);
    tracks.push(await decodeAudio(await f.arrayBuffer(), f.name));
  }
  return tracks;
}

/** Each person's voice (level, tilt, voicing per frame) from their own recording, on the open recording's frames. */
async function ownVoices(tracks: DecodedAudio[]) {
  const feats = [];
  for (const [i, t] of tracks.entries()) {
    const label = `Reading P${i + 1}'s voice for the mouths…`;
    const progress = (d: number, n: number) => setProgress((i + d / n) / tracks.length, label);
    feats.push(await client.extractFeatures(t.mono16k, progress, state.recording?.gainDb ?? 0)); // the mix's gain
  }
  return trackVoices(feats, state.recording?.frames ?? Math.max(...feats.map((f) => f.frames)));
}

async function markPerPerson(files: File[]): Promise<void> {
  clearMessages();
  if (files.length > PEOPLE)
    return void say(
      `Choose at most ${PEOPLE} recordings, one per interlocutor (P1, P2, P3 in the order of their names); you chose ${files.length}.`,
      'error',
    );
  files.sort((a, b) => a.name.localeCompare(b.name, undefined, { numeric: true }));
  try {
    const tracks = await decodeAll(files);
    if (!state.audio) {
      const mix = mixTracks(tracks.map((t) => t.mono16k));
      const file = { name: 'per-person mix.wav', type: 'audio/wav', bytes: encodeWav(mix, featureConfig.sampleRate) };
      if (!(await openRecording(file, [], false))) return;
      say(`No recording was open: the ${files.length} recordings were mixed into one.`);
    } else if (tracks.some((t) => Math.abs(t.duration - (state.audio?.duration ?? 0)) > 1))
      say(
        'The per-person recordings differ in length from the open recording by more than 1 s; check they belong to it.',
        'warn',
      );
    const t0 = performance.now();
    const label = 'Finding who speaks (voice activity)…';
    setProgress(0, label);
    const segs = await vad.turns(
      tracks.map((t) => t.mono16k),
      (f) => setProgress(f, `${label} ${Math.round(100 * f)}%`),
    );
    const voices = await ownVoices(tracks);
    timeline.setSegments(segs, true);
    state.project.voices = voices;
    persist('audio');
    refreshLife();
    const secs = tracks.reduce((n, t) => n + t.duration, 0);
    const ms = performance.now() - t0;
    setProgress(
      null,
      `Marked ${segs.length} turns by voice activity: ${files.map((f, i) => `${f.name} → P${i + 1}`).join(', ')}; each mouth follows its own recording. Check the turns, then press Generate.`,
      `Silero VAD in ${(ms / 1000).toFixed(1)} s (${(secs / (ms / 1000)).toFixed(0)}× real time).`,
    );
  } catch (e) {
    setProgress(null, '');
    say(`${errorText(e)} Your marking is unchanged.`, 'error');
  }
}

export function installMarkingImport(): void {
  onFiles('labels', ([f]) => importLabels(f));
  onFiles('per-person', markPerPerson);
}
