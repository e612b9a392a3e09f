/**
 * Whole projects: restore the autosaved one, open a .s2m file, start a new
 * one, open the sample. A project is checked completely (its format, its
 * recording decoded) before it replaces the open one.
 */
import { PEOPLE } from '../../src/contracts';
import { rasterizeMarking } from '../../src/motion/marking';
import { decodeProject, emptyProject, type Project } from '../../src/project/project';
import { parseLabels } from '../../src/timeline/labels';
import { persist, releaseKeptSave } from './autosave';
import { $, els, onFiles } from './dom';
import { generate } from './generate';
import { refreshButtons, setClip } from './motion';
import { type CheckedAudio, checkAudio, clearAudio, freshProject, useAudio } from './open-audio';
import { setSpeed } from './playback';
import { mayReplace, rememberSampleSegments, SAMPLE_NAME, sampleLabels, sampleMissing } from './replace';
import { resetSeats, setAvatar } from './seats';
import { client, savedWork, store } from './services';
import { restoreCamera, setGaze, setLife } from './stage-panel';
import { state } from './state';
import { clearMessages, errorText, say, setProgress } from './status';
import { markingChanged, showLoop, timeline } from './timeline-panel';

/** Replace the open project with `p` (its recording already checked). Not autosaved while it is applied. */
async function applyProject(p: Project, checked: CheckedAudio | null, how: string): Promise<void> {
  const wasRestoring = state.restoring;
  state.restoring = true;
  try {
    resetSeats();
    state.project = { ...p, view: { ...p.view } };
    if (checked) useAudio(checked);
    else clearAudio();
    timeline.setSegments(p.segments, false);
    if (p.motion && state.recording)
      setClip({ frames: p.motion.frames, data: p.motion.data }, rasterizeMarking(p.segments, p.motion.frames));
    else setClip(null, null);
    for (let i = 0; i < PEOPLE; i++) if (p.avatars[i].kind === 'vrm') await setAvatar(i, p.avatars[i]);
    restoreCamera(p.view.camera, p.view.orbit);
    timeline.setView(p.view.zoom, p.view.scroll);
    setGaze(!!p.view.gaze);
    setLife(p.view.life);
    setSpeed(p.view.speed);
    showLoop();
    if (state.audio) els.player.currentTime = Math.min(p.view.time, state.audio.duration);
    timeline.setPlayhead(els.player.currentTime);
    markingChanged();
    setProgress(null, how);
    performance.mark('s2m:restored');
  } finally {
    state.restoring = wasRestoring;
  }
}

/** Check a project's recording (null when it has none); `features`: those the autosave kept with it. */
const checkProjectAudio = (p: Project, features?: unknown) =>
  p.audio ? checkAudio(p.audio, features) : Promise.resolve(null);

async function openProjectFile(f: File): Promise<void> {
  clearMessages();
  let p: Project;
  let checked: CheckedAudio | null;
  try {
    p = decodeProject(await f.arrayBuffer(), f.name);
    checked = await checkProjectAudio(p);
  } catch (e) {
    setProgress(null, '');
    return void say(`${errorText(e)} Your current project is unchanged.`, 'error');
  }
  if (!mayReplace(`Opening ${f.name}`)) return;
  await applyProject(p, checked, `Opened ${f.name}.`);
  els.sampleAbout.hidden = true;
  persist('audio', 'motion', 'avatars', 'doc');
}

async function newProject(): Promise<void> {
  if (
    !confirm(
      'Start a new project? The open recording, marking and motion are removed from this browser (export a project file first to keep them).',
    )
  )
    return;
  await store.clear().catch(() => {});
  releaseKeptSave(); // the saved work that could not be opened is gone now, as the question said
  resetSeats();
  state.project = emptyProject();
  clearAudio();
  timeline.setSegments([], false);
  setClip(null, null);
  showLoop();
  clearMessages();
  els.sampleAbout.hidden = true;
  setProgress(null, 'New project. Open an audio file (or per-person recordings) to begin.');
  refreshButtons();
  persist('audio', 'motion', 'avatars', 'doc');
}

/**
 * Open the sample conversation (checked first, then — when `ask` — the user is asked) and generate its motion
 * once the model is loaded, unless the user opened something else meanwhile.
 */
export async function openSample(modelReady: Promise<void>, ask = false): Promise<void> {
  clearMessages();
  setProgress(-1, 'Loading the sample conversation…');
  // what is open now: a recording or project the user opens while the sample loads is theirs, not replaced by it
  const project = state.project;
  const opened = project.audio;
  const replacedMeanwhile = () => state.project !== project || state.project.audio !== opened;
  const urls = ['samples/conversation.ogg', 'samples/sample.json'];
  const [audioRes, infoRes] = await Promise.all(urls.map((u) => fetch(u)));
  const labels = await sampleLabels();
  if (!audioRes.ok) throw sampleMissing();
  const info = infoRes.ok ? ((await infoRes.json()) as { what: string }) : null;
  const file = { name: SAMPLE_NAME, type: 'audio/ogg', bytes: await audioRes.arrayBuffer() };
  performance.mark('s2m:sample-fetched');
  const checked = await checkAudio(file);
  if (replacedMeanwhile()) return;
  const segs = parseLabels(labels, 'conversation.txt', checked.decoded.duration);
  if (ask && !mayReplace('Opening the sample')) return void setProgress(null, 'Your project is unchanged.');
  useAudio(checked);
  freshProject(segs);
  rememberSampleSegments(state.project.segments, true); // untouched, it is not the user's work
  els.sampleAbout.hidden = false;
  els.sampleAbout.textContent = `Sample: ${info?.what ?? 'a three-party conversation synthesized by the project.'} Its marking is the true turn plan.`;
  await modelReady;
  if (state.project.audio !== file) return; // the user opened something else while the model loaded
  if (client.meta) await generate();
  persist('audio', 'motion', 'doc');
  say(
    'This is the sample conversation, made by the project. Press Play (or Space) to watch; open your own recording with "Open audio".',
  );
}

/** Restore the autosaved project, or open the sample when there is none (or it cannot be opened: then it is kept). */
export async function restoreOrSample(modelReady: Promise<void>): Promise<void> {
  sampleLabels()
    .then((t) => rememberSampleSegments(parseLabels(t)))
    .catch(() => {}); // without the sample, every marking counts as the user's work
  let saved: Project | null = null;
  let unreadable: string | null = null;
  let featuresToKeep = false;
  try {
    const read = await savedWork;
    saved = read.project;
    performance.mark('s2m:saved-read');
    if (saved) {
      const checked = await checkProjectAudio(saved, read.features);
      const how = `Restored your work${saved.audio ? ` (${saved.audio.name})` : ''} from this browser.`;
      await applyProject(saved, checked, how);
      // features extracted now (none were kept, or they no longer fit): kept for the next visit
      featuresToKeep = !!checked && !checked.featuresKept;
    }
  } catch (e) {
    unreadable = errorText(e);
  }
  state.restoring = false;
  if (featuresToKeep && unreadable === null) persist('features');
  if (unreadable !== null) {
    // kept: nothing is autosaved over it until the user agrees to replace it or starts a new project
    state.keptSaved = unreadable;
    els.saveState.textContent = 'autosave paused';
  }
  try {
    if (!saved || unreadable !== null) await openSample(modelReady);
  } catch (e) {
    setProgress(null, '');
    say(errorText(e), 'error');
  }
  if (unreadable !== null)
    say(
      `Your work saved in this browser could not be opened (${unreadable}). It is kept, and autosave is paused so that nothing overwrites it: Export ▸ Project keeps what you do now; opening something new or New project replaces it (you will be asked).`,
      'warn',
    );
}

export function installProjects(modelReady: Promise<void>): void {
  onFiles('project', ([f]) => openProjectFile(f));
  $('new').addEventListener('click', () => void newProject());
  $('sample').addEventListener(
    'click',
    () => void openSample(modelReady, true).catch((e) => say(errorText(e), 'error')),
  );
}
