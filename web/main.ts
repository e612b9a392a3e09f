/**
 * The editor page: load audio, mark speakers, generate, watch, export; autosaved.
 *
 * Over 400 lines, knowingly for now: splitting it into one module per panel with a thin wiring main.ts is
 * issue 12 ("Shape"), which owns that refactor and its browser-test coverage; issue 11 left this page alone
 * apart from the model label so that the gesture change stays reviewable on its own.
 */
import { Stage, PERSON_COLORS, CAMERA_PRESETS, type CameraPreset } from '../src/stage/stage';
import { Timeline } from '../src/timeline/timeline';
import { sameSegments } from '../src/timeline/edit';
import { S2MClient } from '../src/inference/client';
import { decodeAudio, type DecodedAudio } from '../src/audio/decode';
import { encodeWav, mixTracks } from '../src/audio/wav';
import { checkSegments, overlapSeconds, rasterizeMarking, type Segment } from '../src/motion/marking';
import { frameCount } from '../src/features/framing';
import { describeModel } from '../src/model/meta';
import { FPS, PEOPLE, WINDOW, featureConfig } from '../src/contracts';
import { sampleClip, type MotionClip } from '../src/motion/clip';
import { WindowCache } from '../src/inference/window-cache';
import { formatAudacity, formatCsv, parseLabels } from '../src/timeline/labels';
import { writeBvh } from '../src/formats/bvh';
import { channelsCsv, channelsJson } from '../src/formats/channels';
import { decodeProject, emptyProject, encodeProject, type Project, type StoredFile } from '../src/project/project';
import { ProjectStore } from '../src/project/store';
import { proceduralAvatar } from '../src/avatar/avatar';
import { BONES } from '../src/avatar/rig';
import { VadClient } from '../src/vad/client';
import { recordWebm } from './recorder';
import { download } from './download';
import { setWebmDuration } from '../src/formats/webm';
import { MicRecorder } from './mic';

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
const stageCanvas = $<HTMLCanvasElement>('stage');
const player = $<HTMLAudioElement>('player');
const genBtn = $<HTMLButtonElement>('generate');
const cancelBtn = $<HTMLButtonElement>('cancel');
const playBtn = $<HTMLButtonElement>('play');
const progress = $<HTMLProgressElement>('progress');
const statusEl = $('status');
const messages = $('messages');
const badge = $('model-badge');
const saveState = $('save-state');

const stage = new Stage(stageCanvas);
const client = new S2MClient();
const store = new ProjectStore();
const vad = new VadClient(document.baseURI);

/** The open project: what is autosaved and exported. */
let project: Project = emptyProject();
let audio: DecodedAudio | null = null;
let features: { frames: number; data: Float32Array } | null = null;
let clip: MotionClip | null = null;
let running: number | null = null;
let cache: WindowCache | null = null;
let busy: AbortController | null = null;
let restoring = true;
let modelReady: Promise<void>;

// ---------------------------------------------------------------- messages, progress

function say(text: string, kind: 'error' | 'warn' | 'info' = 'info'): void {
  const p = document.createElement('p');
  p.className = kind;
  p.textContent = text;
  messages.append(p);
}
function clearMessages(): void {
  messages.replaceChildren();
}
/** v in [0, 1]; -1 = under way, length unknown; null = idle. */
function setProgress(v: number | null, label = ''): void {
  progress.hidden = v === null;
  if (v !== null && v < 0) progress.removeAttribute('value');
  else if (v !== null) progress.value = v;
  statusEl.textContent = label;
}
const fmtTime = (t: number) => `${Math.floor(t / 60)}:${(t % 60).toFixed(1).padStart(4, '0')}`;

// ---------------------------------------------------------------- autosave

const pending = new Set<'audio' | 'motion' | 'avatars' | 'doc'>();
let saveTimer = 0;
let saveFailed = false;
function persist(...parts: Array<'audio' | 'motion' | 'avatars' | 'doc'>): void {
  if (restoring) return;
  parts.forEach((p) => pending.add(p));
  clearTimeout(saveTimer);
  saveTimer = window.setTimeout(flushSave, 300);
}
async function flushSave(): Promise<void> {
  const parts = [...pending];
  pending.clear();
  if (!parts.length) return;
  project.view = {
    ...project.view,
    time: player.currentTime || 0,
    zoom: timeline.view.zoom,
    scroll: timeline.view.scroll,
  };
  try {
    await store.save(project, parts);
    saveState.textContent = `saved ${new Date().toLocaleTimeString()}`;
    saveState.classList.remove('error');
    if (saveFailed) say('Autosave works again: your work is saved in this browser.', 'info');
    saveFailed = false;
  } catch (e) {
    parts.forEach((p) => pending.add(p)); // retry with the next change
    saveState.textContent = 'not saved';
    saveState.classList.add('error');
    if (!saveFailed) say((e as Error).message, 'error');
    saveFailed = true;
  }
}
window.addEventListener('pagehide', () => void flushSave());

// ---------------------------------------------------------------- timeline

const timeline = new Timeline($<HTMLCanvasElement>('timeline'), {
  colors: PERSON_COLORS,
  onChange: (s) => {
    project.segments = s;
    markingChanged();
    persist('doc');
  },
  onSeek: (t) => {
    player.currentTime = t;
  },
  onLoop: (range) => {
    project.view.loop = range;
    showLoop();
    persist('doc');
  },
  onView: () => persist('doc'),
  clock: () => ({ time: player.currentTime, playing: !player.paused }),
});

function markingChanged(): void {
  const stale = !!clip && !sameSegments(project.motion?.segments, project.segments);
  genBtn.textContent = stale ? 'Update motion (marking changed)' : 'Generate motion';
  genBtn.classList.toggle('stale', stale);
  const over = timeline.editor.overlaps();
  $('resolve').hidden = over.length === 0;
  $<HTMLButtonElement>('undo').disabled = !timeline.editor.canUndo;
  $<HTMLButtonElement>('redo').disabled = !timeline.editor.canRedo;
  const warn = messages.querySelector('.overlap');
  if (over.length && audio) {
    const secs = overlapSeconds(project.segments, frameCount(audio.mono16k.length, featureConfig.sampleRate));
    const text = `${secs.toFixed(2)} s are marked for two people at once (hatched red). The model assumes one speaker at a time: generating passes both flags on as marked; "Resolve overlaps" gives the floor to whoever started later.`;
    if (warn) warn.textContent = text;
    else {
      say(text, 'warn');
      messages.lastElementChild!.classList.add('overlap');
    }
  } else warn?.remove();
  refreshButtons();
}

function showLoop(): void {
  const l = project.view.loop;
  timeline.setLoop(l);
  $('loop-state').textContent = l ? `loop ${fmtTime(l[0])}–${fmtTime(l[1])} (L clears)` : '';
}

function refreshButtons(): void {
  genBtn.disabled = !audio || !features || !client.meta || running !== null;
  playBtn.disabled = !audio;
}

// ---------------------------------------------------------------- layout

function resize(): void {
  const r = stageCanvas.getBoundingClientRect();
  stage.resize(Math.max(320, Math.round(r.width)), Math.max(180, Math.round(r.height)));
  const tl = $<HTMLCanvasElement>('timeline');
  tl.width = Math.max(600, Math.round(tl.getBoundingClientRect().width));
  timeline.draw();
}
window.addEventListener('resize', resize);

stage.controls.addEventListener('end', () => {
  project.view.orbit = {
    position: stage.camera.position.toArray() as [number, number, number],
    target: stage.controls.target.toArray() as [number, number, number],
  };
  persist('doc');
});
function setCamera(c: CameraPreset): void {
  stage.setCamera(c);
  project.view.camera = c;
  project.view.orbit = null;
  document
    .querySelectorAll<HTMLButtonElement>('.cams button')
    .forEach((b) => b.setAttribute('aria-pressed', String(b.dataset.cam === c)));
  persist('doc');
}
document
  .querySelectorAll<HTMLButtonElement>('.cams button')
  .forEach((b) => b.addEventListener('click', () => setCamera(b.dataset.cam as CameraPreset)));
function setGaze(on: boolean): void {
  stage.showGaze = on;
  project.view.gaze = on;
  $<HTMLInputElement>('show-gaze').checked = on;
  persist('doc');
}
$<HTMLInputElement>('show-gaze').addEventListener('change', (e) => setGaze((e.target as HTMLInputElement).checked));

// ---------------------------------------------------------------- model

async function loadModel(): Promise<void> {
  try {
    const manifest = (await (await fetch('models/manifest.json')).json()) as { default: string };
    const meta = await client.load(`models/${manifest.default}`, document.baseURI);
    badge.textContent = meta.trained ? `model: ${meta.name}` : `untrained model: ${meta.name}`;
    badge.title = describeModel(meta);
    badge.classList.toggle('untrained', !meta.trained);
    $('model-about').textContent =
      `${describeModel(meta)}. Inference runs in your browser (onnxruntime-web, WASM, ${client.threads} thread${client.threads === 1 ? '' : 's'}).`;
  } catch (e) {
    badge.textContent = 'model failed to load';
    say(`The model could not be loaded: ${(e as Error).message}`, 'error');
  }
  refreshButtons();
}

// ---------------------------------------------------------------- audio

/** Make `file` the project's recording: decode, features, waveform. Throws with a readable message; nothing changes then. */
async function openAudio(file: StoredFile): Promise<void> {
  setProgress(-1, `Decoding ${file.name}…`);
  const decoded = await decodeAudio(file.bytes, file.name);
  setProgress(0, 'Extracting speech features…');
  const f = await client.extractFeatures(decoded.mono16k, (d, t) =>
    setProgress(d / t, `Extracting speech features… ${Math.round((100 * d) / t)}%`),
  );
  audio = decoded;
  features = f;
  cache = null;
  project.audio = file;
  if (player.src) URL.revokeObjectURL(player.src);
  player.src = URL.createObjectURL(new Blob([file.bytes], { type: file.type || 'audio/*' }));
  timeline.setAudio(decoded.mono16k, decoded.duration);
  setProgress(
    null,
    `${file.name}: ${fmtTime(decoded.duration)}, ${f.frames} frames; features in ${f.ms.toFixed(0)} ms.`,
  );
  if (decoded.peak < 1e-3)
    say(
      'The recording is silent (its peak is below −60 dBFS). The avatars can only listen; check the file or the microphone.',
      'warn',
    );
  if (f.frames < WINDOW)
    say(
      `The recording is ${decoded.duration.toFixed(1)} s, shorter than one generator window (${(WINDOW / FPS).toFixed(0)} s); it is padded with silence and the motion trimmed to its length.`,
      'warn',
    );
  refreshButtons();
}

function setClip(c: MotionClip | null, marking: Float32Array | null): void {
  clip = c;
  stage.setMotion(c, marking);
  markingChanged();
}

/** True when replacing the project would throw away marking the user made (the untouched sample does not count). */
function hasUserWork(): boolean {
  if (!project.audio || project.segments.length === 0) return false;
  return !(project.audio.name === SAMPLE_NAME && sameSegments(sampleSegments, project.segments));
}
function mayReplace(what: string): boolean {
  return (
    !hasUserWork() ||
    confirm(
      `${what} replaces the open project (${project.audio!.name}, ${project.segments.length} marked segments). Export ▸ Project first to keep it. Continue?`,
    )
  );
}

async function fileOf(f: File): Promise<StoredFile> {
  return { name: f.name, type: f.type, bytes: await f.arrayBuffer() };
}

/** Call `use` with the files picked in input #id, then reset the input (so the same file can be picked again). */
function onFiles(id: string, use: (files: File[]) => Promise<void> | void): void {
  $<HTMLInputElement>(id).addEventListener('change', (ev) => {
    const input = ev.target as HTMLInputElement;
    const files = [...(input.files ?? [])];
    input.value = '';
    if (files.length) void use(files);
  });
}

/** A new recording is open: `segments` (or none), no motion, no loop. */
function freshProject(segments: Segment[]): void {
  timeline.setSegments(segments, false);
  setClip(null, null);
  project.motion = null;
  project.view.loop = null;
  showLoop();
  $('sample-about').hidden = true;
  persist('audio', 'motion', 'doc');
}

onFiles('file', async ([f]) => {
  if (!mayReplace(`Opening ${f.name}`)) return;
  clearMessages();
  try {
    await openAudio(await fileOf(f));
    freshProject([]);
    say(
      'Now mark who speaks when (hold 1, 2 or 3 while it plays, or drag on a lane), or import labels, then press Generate.',
    );
  } catch (e) {
    setProgress(null, '');
    say(`${(e as Error).message} Your current project is unchanged.`, 'error');
  }
});

// ---------------------------------------------------------------- recording from the microphone

const mic = new MicRecorder();
const recordBtn = $<HTMLButtonElement>('record');
let micTimer = 0;
recordBtn.addEventListener('click', async () => {
  if (!mic.recording) {
    if (!mayReplace('Recording a new conversation')) return;
    clearMessages();
    try {
      await mic.start();
    } catch (e) {
      return say((e as Error).message, 'error');
    }
    recordBtn.textContent = '■ Stop recording';
    recordBtn.classList.add('recording');
    micTimer = window.setInterval(() => {
      const who = mic.speaking.map((p) => `P${p + 1}`).join(' + ');
      setProgress(
        -1,
        `Recording… ${fmtTime(mic.elapsed)}${who ? ` — marking ${who}` : ' — hold 1, 2 or 3 to mark who speaks'}`,
      );
    }, 200);
    return;
  }
  clearInterval(micTimer);
  recordBtn.textContent = '● Record';
  recordBtn.classList.remove('recording');
  try {
    const r = await mic.stop();
    if (r.type.includes('webm')) {
      // MediaRecorder leaves the duration out; write it so the player can seek (decoded length, not the wall clock)
      const d = await decodeAudio(r.bytes, 'the recording');
      r.bytes = setWebmDuration(new Uint8Array(r.bytes), d.duration).slice().buffer;
    }
    const name = `recording ${new Date().toISOString().slice(0, 19).replace('T', ' ').replace(/:/g, '-')}.${r.type.includes('ogg') ? 'ogg' : r.type.includes('mp4') ? 'm4a' : 'webm'}`;
    await openAudio({ name, type: r.type, bytes: r.bytes });
    freshProject(r.segments);
    say(
      r.segments.length
        ? `Recorded ${r.seconds.toFixed(1)} s with ${r.segments.length} marked segments; check them, then press Generate.`
        : `Recorded ${r.seconds.toFixed(1)} s. Now mark who speaks, then press Generate.`,
    );
  } catch (e) {
    setProgress(null, '');
    say(`The recording could not be opened: ${(e as Error).message}`, 'error');
  }
});

// ---------------------------------------------------------------- marking: labels, VAD

onFiles('labels', async ([f]) => {
  clearMessages();
  if (!audio) return say('Open the recording first, then import its labels.', 'error');
  try {
    const segs = parseLabels(await f.text(), f.name, audio.duration);
    timeline.setSegments(segs, true);
    say(`Imported ${segs.length} segments from ${f.name} (Undo takes it back).`);
  } catch (e) {
    say((e as Error).message, 'error');
  }
});

onFiles('per-person', async (files) => {
  clearMessages();
  if (files.length > PEOPLE)
    return say(
      `Choose at most ${PEOPLE} recordings, one per interlocutor (P1, P2, P3 in the order of their names); you chose ${files.length}.`,
      'error',
    );
  files.sort((a, b) => a.name.localeCompare(b.name, undefined, { numeric: true }));
  try {
    const tracks: DecodedAudio[] = [];
    for (const [i, f] of files.entries()) {
      setProgress(i / files.length, `Decoding ${f.name}…`);
      tracks.push(await decodeAudio(await f.arrayBuffer(), f.name));
    }
    if (!audio) {
      const mix = mixTracks(tracks.map((t) => t.mono16k));
      await openAudio({
        name: 'per-person mix.wav',
        type: 'audio/wav',
        bytes: encodeWav(mix, featureConfig.sampleRate),
      });
      setClip(null, null);
      project.motion = null;
      persist('audio', 'motion');
      say(`No recording was open: the ${files.length} recordings were mixed into one.`);
    } else if (tracks.some((t) => Math.abs(t.duration - audio!.duration) > 1))
      say(
        'The per-person recordings differ in length from the open recording by more than 1 s; check they belong to it.',
        'warn',
      );
    const t0 = performance.now();
    setProgress(0, 'Finding who speaks (Silero VAD)…');
    const segs = await vad.turns(
      tracks.map((t) => t.mono16k),
      (f) => setProgress(f, `Finding who speaks (Silero VAD)… ${Math.round(100 * f)}%`),
    );
    timeline.setSegments(segs, true);
    const secs = tracks.reduce((n, t) => n + t.duration, 0);
    const ms = performance.now() - t0;
    setProgress(
      null,
      `Marked ${segs.length} turns by voice activity in ${(ms / 1000).toFixed(1)} s (${(secs / (ms / 1000)).toFixed(0)}× real time): ${files.map((f, i) => `${f.name} → P${i + 1}`).join(', ')}. Check them, then press Generate.`,
    );
  } catch (e) {
    setProgress(null, '');
    say(`${(e as Error).message} Your marking is unchanged.`, 'error');
  }
});

$('resolve').addEventListener('click', () => {
  const n = timeline.editor.resolveOverlaps();
  say(`Resolved ${n} overlap${n === 1 ? '' : 's'}: the later speaker takes the floor (Undo takes it back).`);
});
$('undo').addEventListener('click', () => timeline.editor.undo());
$('redo').addEventListener('click', () => timeline.editor.redo());
$<HTMLInputElement>('snap').addEventListener('change', (e) => {
  const on = (e.target as HTMLInputElement).checked;
  timeline.editor.snapStep = on ? 0.1 : 0;
  timeline.editor.snapTolerance = on ? 0.08 : 0;
});
$('zoom-in').addEventListener('click', () => timeline.zoomBy(0.5, player.currentTime));
$('zoom-out').addEventListener('click', () => timeline.zoomBy(2, player.currentTime));

// ---------------------------------------------------------------- generate

async function generate(): Promise<void> {
  if (!audio || !features || !client.meta) return;
  clearMessages();
  const segments = project.segments;
  if (segments.length === 0)
    return say(
      'No speaker is marked yet. Hold 1, 2 or 3 while it plays, drag on a lane, or import labels, then press Generate again.',
      'error',
    );
  try {
    checkSegments(segments, audio.duration);
  } catch (e) {
    return say((e as Error).message, 'error');
  }
  const marking = rasterizeMarking(segments, features.frames);
  const t0 = performance.now();
  let first = 0;
  setProgress(0, 'Generating motion…');
  cache ??= new WindowCache(features.frames, client.meta.io.inferenceHop);
  const job = client.generate(features.data, marking, features.frames, cache, {
    onPartial: (c, done, total) => {
      if (!first) first = performance.now() - t0;
      setClip(c, marking);
      setProgress(done / total, `Generating motion… window ${done} of ${total}`);
    },
    onProgress: (done, total) => setProgress(done / total, `Generating motion… window ${done} of ${total}`),
  });
  running = job.id;
  cancelBtn.hidden = false;
  refreshButtons();
  try {
    const c = await job.done;
    setClip(c, marking);
    project.motion = {
      frames: c.frames,
      data: c.data,
      model: client.meta.name,
      trained: client.meta.trained,
      segments,
    };
    markingChanged();
    persist('motion');
    const which =
      job.computed === job.total
        ? `${job.total} windows`
        : `${job.computed} of ${job.total} windows regenerated (the rest unchanged)`;
    setProgress(
      null,
      `Motion ready: ${c.frames} frames, ${which}, in ${(performance.now() - t0).toFixed(0)} ms (first window playable after ${first.toFixed(0)} ms).`,
    );
  } catch (e) {
    setProgress(null, (e as Error).name === 'AbortError' ? 'Generation cancelled.' : '');
    if ((e as Error).name !== 'AbortError') say((e as Error).message, 'error');
  } finally {
    running = null;
    cancelBtn.hidden = true;
    refreshButtons();
  }
}
genBtn.addEventListener('click', () => void generate());
cancelBtn.addEventListener('click', () => running !== null && client.cancel(running));

// ---------------------------------------------------------------- playback

function togglePlay(): void {
  if (!audio) return;
  if (player.paused) void player.play();
  else player.pause();
}
playBtn.addEventListener('click', togglePlay);
player.addEventListener('play', () => (playBtn.textContent = '❚❚ Pause'));
player.addEventListener('pause', () => {
  playBtn.textContent = '▶ Play';
  persist('doc');
});
player.addEventListener('seeked', () => persist('doc'));
$<HTMLSelectElement>('speed').addEventListener('change', (e) => {
  const v = Number((e.target as HTMLSelectElement).value);
  player.playbackRate = v;
  player.preservesPitch = true;
  project.view.speed = v;
  persist('doc');
});
document.addEventListener('keydown', (e) => {
  const t = e.target as HTMLElement;
  if (t.matches('input, select, textarea')) return;
  if (e.key === ' ' && !(t instanceof HTMLButtonElement)) {
    e.preventDefault();
    togglePlay();
  }
});

// ---------------------------------------------------------------- avatars

function seatList(): void {
  const list = $('seat-list');
  list.replaceChildren();
  for (let p = 0; p < PEOPLE; p++) {
    const row = document.createElement('div');
    row.className = 'seat';
    const dot = document.createElement('span');
    dot.className = 'dot';
    dot.style.background = `#${PERSON_COLORS[p].toString(16).padStart(6, '0')}`;
    const name = document.createElement('span');
    name.textContent = `P${p + 1}: ${stage.avatars[p].label}`;
    name.id = `seat-label-${p}`;
    const pick = document.createElement('label');
    pick.className = 'button';
    pick.textContent = 'VRM…';
    const input = document.createElement('input');
    input.type = 'file';
    input.accept = '.vrm,.glb,model/gltf-binary';
    input.id = `vrm-${p}`;
    input.addEventListener('change', async () => {
      const f = input.files?.[0];
      input.value = '';
      if (!f) return;
      clearMessages();
      await setAvatar(p, { kind: 'vrm', file: await fileOf(f) });
    });
    pick.append(input);
    const reset = document.createElement('button');
    reset.textContent = 'Built-in';
    reset.addEventListener('click', () => void setAvatar(p, { kind: 'procedural' }));
    row.append(dot, name, pick, reset);
    list.append(row);
  }
}

async function setAvatar(p: number, choice: Project['avatars'][number]): Promise<void> {
  try {
    if (choice.kind === 'vrm') {
      setProgress(-1, `Loading ${choice.file.name}…`);
      const { loadVrmAvatar } = await import('../src/avatar/vrm'); // three-vrm loads only when a VRM is used
      stage.setAvatar(p, await loadVrmAvatar(choice.file.bytes, choice.file.name));
      setProgress(null, `P${p + 1} is now ${stage.avatars[p].label}.`);
    } else stage.setAvatar(p, proceduralAvatar(PERSON_COLORS[p]));
    project.avatars[p] = choice;
    persist('avatars');
  } catch (e) {
    setProgress(null, '');
    say((e as Error).message, 'error');
  }
  seatList();
}

// ---------------------------------------------------------------- export

const stem = () => (project.audio?.name ?? 's2m').replace(/\.[^.]+$/, '');
function textBlob(s: string, type: string): Blob {
  return new Blob([s], { type });
}

async function exportAs(kind: string): Promise<void> {
  clearMessages();
  try {
    if (kind === 'bvh') {
      for (let p = 0; p < PEOPLE; p++)
        download(textBlob(writeBvh(clip!, p, { atSeat: true }), 'text/plain'), `${stem()}-P${p + 1}.bvh`);
      say(
        'Exported 3 BVH files (centimetres, Y up, each at its seat facing the others). Blender: File ▸ Import ▸ Motion Capture (.bvh), scale 0.01, tick Update Scene FPS.',
      );
    } else if (kind === 'glb') {
      setProgress(-1, 'Writing the glTF scene…');
      const { writeGlb } = await import('../src/formats/gltf');
      const glb = await writeGlb(clip!, PERSON_COLORS);
      download(new Blob([glb], { type: 'model/gltf-binary' }), `${stem()}.glb`);
      setProgress(
        null,
        `Exported ${stem()}.glb: the three built-in avatars at their seats with one animation "conversation" (${(glb.byteLength / 1e6).toFixed(1)} MB).`,
      );
    } else if (kind === 'csv') download(textBlob(channelsCsv(clip), 'text/csv'), `${stem()}-motion.csv`);
    else if (kind === 'json')
      download(
        textBlob(
          channelsJson(clip, { model: project.motion?.model, trained: project.motion?.trained }),
          'application/json',
        ),
        `${stem()}-motion.json`,
      );
    else if (kind === 'labels')
      download(textBlob(formatAudacity(project.segments), 'text/plain'), `${stem()}-labels.txt`);
    else if (kind === 'labels-csv') download(textBlob(formatCsv(project.segments), 'text/csv'), `${stem()}-labels.csv`);
    else if (kind === 'project') {
      project.view = { ...project.view, time: player.currentTime, ...timeline.view };
      download(encodeProject(project), `${stem()}.s2m`);
    } else if (kind === 'png')
      download(await stage.screenshot(), `${stem()}-${fmtTime(player.currentTime).replace(/[:.]/g, '-')}.png`);
    else if (kind === 'webm') await exportVideo();
  } catch (e) {
    say((e as Error).message, 'error');
  }
}
const exportMenu = $('export-menu') as HTMLDetailsElement;
document.addEventListener(
  'keydown',
  (e) =>
    e.key === 'Escape' && exportMenu.open && ((exportMenu.open = false), exportMenu.querySelector('summary')!.focus()),
);
document.addEventListener(
  'pointerdown',
  (e) => exportMenu.open && !exportMenu.contains(e.target as Node) && (exportMenu.open = false),
);
document.querySelectorAll<HTMLButtonElement>('[data-export]').forEach((b) =>
  b.addEventListener('click', () => {
    exportMenu.open = false;
    void exportAs(b.dataset.export!);
  }),
);

async function exportVideo(): Promise<void> {
  if (!clip || !audio)
    throw new Error('There is no motion to record yet: generate motion first (press Generate), then export the video.');
  const [from, to] = project.view.loop ?? [0, audio.duration];
  busy = new AbortController();
  $('stop-job').hidden = false;
  try {
    const blob = await recordWebm(
      stageCanvas,
      player,
      from,
      to,
      (f) => setProgress(f, `Recording video ${fmtTime(from)}–${fmtTime(to)} in real time… ${Math.round(100 * f)}%`),
      busy.signal,
    );
    download(blob, `${stem()}.webm`);
    setProgress(null, `Video exported: ${(to - from).toFixed(1)} s, ${(blob.size / 1e6).toFixed(1)} MB.`);
  } catch (e) {
    setProgress(null, '');
    if ((e as Error).name !== 'AbortError') throw e;
  } finally {
    busy = null;
    $('stop-job').hidden = true;
  }
}
$('stop-job').addEventListener('click', () => busy?.abort());

// ---------------------------------------------------------------- projects: open, restore, new, sample

async function applyProject(p: Project, how: string): Promise<void> {
  const prevRestoring = restoring;
  restoring = true;
  try {
    if (p.audio) await openAudio(p.audio);
    else {
      audio = null;
      features = null;
    }
    project = { ...p, view: { ...p.view } };
    timeline.setSegments(p.segments, false);
    if (p.motion && features) {
      setClip({ frames: p.motion.frames, data: p.motion.data }, rasterizeMarking(p.segments, features.frames));
    } else setClip(null, null);
    for (let i = 0; i < PEOPLE; i++) if (p.avatars[i].kind === 'vrm') await setAvatar(i, p.avatars[i]);
    const orbit = p.view.orbit;
    setCamera(
      (CAMERA_PRESETS as readonly string[]).includes(p.view.camera) ? (p.view.camera as CameraPreset) : 'overview',
    );
    if (orbit) {
      stage.camera.position.fromArray(orbit.position);
      stage.controls.target.fromArray(orbit.target);
      stage.controls.update();
      project.view.orbit = orbit;
    }
    timeline.setView(p.view.zoom, p.view.scroll);
    setGaze(!!p.view.gaze);
    player.playbackRate = p.view.speed;
    $<HTMLSelectElement>('speed').value = String(p.view.speed);
    showLoop();
    if (audio) player.currentTime = Math.min(p.view.time, audio.duration);
    timeline.setPlayhead(player.currentTime);
    markingChanged();
    setProgress(null, how);
  } finally {
    restoring = prevRestoring;
  }
}

onFiles('project', async ([f]) => {
  if (!mayReplace(`Opening ${f.name}`)) return;
  clearMessages();
  try {
    const p = decodeProject(await f.arrayBuffer(), f.name);
    await applyProject(p, `Opened ${f.name}.`);
    $('sample-about').hidden = true;
    persist('audio', 'motion', 'avatars', 'doc');
  } catch (e) {
    setProgress(null, '');
    say((e as Error).message, 'error');
  }
});

$('new').addEventListener('click', async () => {
  if (
    !confirm(
      'Start a new project? The open recording, marking and motion are removed from this browser (export a project file first to keep them).',
    )
  )
    return;
  await store.clear().catch(() => {});
  for (let p = 0; p < PEOPLE; p++)
    if (project.avatars[p].kind !== 'procedural') stage.setAvatar(p, proceduralAvatar(PERSON_COLORS[p]));
  project = emptyProject();
  audio = null;
  features = null;
  cache = null;
  player.removeAttribute('src');
  player.load();
  timeline.setAudio(new Float32Array(0), 0);
  timeline.setSegments([], false);
  setClip(null, null);
  showLoop();
  seatList();
  clearMessages();
  $('sample-about').hidden = true;
  setProgress(null, 'New project. Open an audio file (or per-person recordings) to begin.');
  refreshButtons();
  persist('audio', 'motion', 'avatars', 'doc');
});

const SAMPLE_NAME = 'sample conversation.ogg';
/** The sample's true marking: fetched once, for opening the sample and for telling it apart from the user's work. */
let sampleSegments: Segment[] | null = null;
let sampleLabelsText: Promise<string> | null = null;
const sampleLabels = () =>
  (sampleLabelsText ??= fetch('samples/conversation.txt').then((r) => {
    if (!r.ok)
      throw new Error(
        'The sample conversation is missing from this build (public/samples/); regenerate it with `python -m s2m.sample`.',
      );
    return r.text();
  }));

async function openSample(): Promise<void> {
  clearMessages();
  setProgress(-1, 'Loading the sample conversation…');
  const [audioRes, infoRes] = await Promise.all(
    ['samples/conversation.ogg', 'samples/sample.json'].map((u) => fetch(u)),
  );
  const labels = await sampleLabels();
  if (!audioRes.ok)
    throw new Error(
      'The sample conversation is missing from this build (public/samples/); regenerate it with `python -m s2m.sample`.',
    );
  const info = infoRes.ok ? ((await infoRes.json()) as { what: string }) : null;
  await openAudio({ name: SAMPLE_NAME, type: 'audio/ogg', bytes: await audioRes.arrayBuffer() });
  freshProject(parseLabels(labels, 'conversation.txt', audio!.duration));
  sampleSegments = project.segments; // untouched, it is not the user's work
  const about = $('sample-about');
  about.hidden = false;
  about.textContent = `Sample: ${info?.what ?? 'a three-party conversation synthesized by the project.'} Its marking is the true turn plan.`;
  await modelReady;
  if (client.meta) await generate();
  persist('audio', 'motion', 'doc');
  say(
    'This is the sample conversation, made by the project. Press Play (or Space) to watch; open your own recording with "Open audio".',
  );
}
$('sample').addEventListener(
  'click',
  () => mayReplace('Opening the sample') && void openSample().catch((e) => say((e as Error).message, 'error')),
);

// ---------------------------------------------------------------- frame loop

window.addEventListener('error', (e) => say(`Unexpected error: ${e.message}`, 'error'));
window.addEventListener('unhandledrejection', (e) =>
  say(`Unexpected error: ${(e.reason as Error)?.message ?? e.reason}`, 'error'),
);

let lastT = -1;
const clockEl = $('clock');
function frame(): void {
  let t = player.currentTime;
  const loop = project.view.loop;
  if (loop && !player.paused && !busy && t >= loop[1]) {
    player.currentTime = loop[0];
    t = loop[0];
  }
  stage.render(t);
  if (t !== lastT) timeline.setPlayhead(t);
  const clockText = `${fmtTime(t)} / ${fmtTime(audio?.duration ?? 0)}`;
  if (clockEl.textContent !== clockText) clockEl.textContent = clockText;
  lastT = t;
  requestAnimationFrame(frame);
}

/** A small read-only hook for the browser tests and for embedding developers. */
(window as unknown as { __s2m: unknown }).__s2m = {
  state: () => ({
    model: client.meta?.name ?? null,
    trained: client.meta?.trained ?? null,
    frames: features?.frames ?? 0,
    motionFrames: clip?.frames ?? 0,
    segments: project.segments.map((s) => ({ ...s })),
    threads: client.threads,
    isolated: globalThis.crossOriginIsolated,
    audio: project.audio?.name ?? null,
    duration: audio?.duration ?? 0,
    loop: project.view.loop,
    speed: project.view.speed,
    camera: project.view.camera,
    cameraPosition: stage.camera.position.toArray().map((v) => Math.round(v * 1000) / 1000),
    avatars: stage.avatars.map((a) => a.label),
    saved: saveState.textContent,
    view: timeline.view,
    overlaps: timeline.editor.overlaps().length,
    busy: running !== null || !!busy,
    restoring,
  }),
  boneRotations: (p: number) => BONES.map((b) => [b.name, stage.avatars[p].bone(b.name)?.quaternion.toArray() ?? null]),
  rawBoneRotations: (p: number) =>
    BONES.map((b) => [b.name, stage.avatars[p].rawBone(b.name)?.quaternion.toArray() ?? null]),
  renderAt: (t: number) => stage.render(t),
  /** World-space gaze of p at time t: origin and unit direction. */
  gazeAt: (p: number, t: number) => {
    if (!clip) return null;
    const r = stage.gazeRay(p, sampleClip(clip, p, t));
    return { origin: r.origin.toArray(), dir: r.dir.toArray() };
  },
  motionAt: (k: number) => (clip ? Array.from(clip.data.subarray(k * 132, (k + 1) * 132)) : null),
  flushSave,
};

async function start(): Promise<void> {
  resize();
  seatList();
  requestAnimationFrame(frame);
  modelReady = loadModel();
  sampleLabels()
    .then((t) => (sampleSegments ??= parseLabels(t)))
    .catch(() => {}); // without the sample, every marking counts as the user's work
  let saved: Project | null = null;
  try {
    saved = await store.load();
  } catch (e) {
    say(`Your saved work could not be read (${(e as Error).message}); starting with the sample.`, 'warn');
  }
  try {
    if (saved)
      await applyProject(saved, `Restored your work${saved.audio ? ` (${saved.audio.name})` : ''} from this browser.`);
    restoring = false;
    if (!saved) await openSample();
  } catch (e) {
    setProgress(null, '');
    say((e as Error).message, 'error');
  } finally {
    restoring = false;
    document.body.dataset.ready = 'true';
  }
}
void start();
