/** The editor page: load audio, mark speakers, generate, watch three avatars. */
import { Stage, PERSON_COLORS, type CameraPreset } from '../src/stage/stage';
import { Timeline } from '../src/timeline/timeline';
import { S2MClient } from '../src/inference/client';
import { decodeAudio, type DecodedAudio } from '../src/audio/decode';
import { checkSegments, overlapSeconds, rasterizeMarking, type Segment } from '../src/motion/marking';
import { frameCount } from '../src/features/framing';
import { describeModel } from '../src/model/meta';
import { FPS, WINDOW, featureConfig } from '../src/contracts';
import type { MotionClip } from '../src/motion/clip';
import { WindowCache } from '../src/inference/window-cache';

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
const stageCanvas = $<HTMLCanvasElement>('stage');
const player = $<HTMLAudioElement>('player');
const fileInput = $<HTMLInputElement>('file');
const genBtn = $<HTMLButtonElement>('generate');
const cancelBtn = $<HTMLButtonElement>('cancel');
const progress = $<HTMLProgressElement>('progress');
const statusEl = $('status');
const messages = $('messages');
const badge = $('model-badge');

const stage = new Stage(stageCanvas);
const client = new S2MClient();
let audio: DecodedAudio | null = null;
let features: { frames: number; data: Float32Array } | null = null;
let clip: MotionClip | null = null;
let segments: Segment[] = [];
let running: number | null = null;
let cache: WindowCache | null = null;

function say(text: string, kind: 'error' | 'warn' | 'info' = 'info'): void {
  const p = document.createElement('p');
  p.className = kind;
  p.textContent = text;
  messages.append(p);
}
function clearMessages(): void {
  messages.replaceChildren();
}
function setProgress(v: number | null, label = ''): void {
  progress.hidden = v === null;
  if (v !== null) progress.value = v;
  statusEl.textContent = label;
}

const timeline = new Timeline($<HTMLCanvasElement>('timeline'), {
  colors: PERSON_COLORS,
  onChange: (s) => {
    segments = s;
    if (audio) {
      const over = overlapSeconds(s, frameCount(audio.mono16k.length, featureConfig.sampleRate));
      if (over > 0) say(`${over.toFixed(2)} s are marked for two people at once. The model assumes one speaker at a time; overlapping frames are passed on as marked.`, 'warn');
    }
    refreshButtons();
  },
  onSeek: (t) => {
    player.currentTime = t;
  },
});

function refreshButtons(): void {
  genBtn.disabled = !audio || !features || !client.meta || running !== null;
}

function resize(): void {
  const r = stageCanvas.getBoundingClientRect();
  stage.resize(Math.max(320, Math.round(r.width)), Math.max(180, Math.round(r.height)));
  const tl = $<HTMLCanvasElement>('timeline');
  tl.width = Math.max(600, Math.round(tl.getBoundingClientRect().width));
  if (audio) timeline.setAudio(audio.mono16k, audio.duration);
  else timeline.draw();
}
window.addEventListener('resize', resize);
document.querySelectorAll<HTMLButtonElement>('.cams button').forEach((b) => b.addEventListener('click', () => stage.setCamera(b.dataset.cam as CameraPreset)));

async function loadModel(): Promise<void> {
  try {
    const manifest = (await (await fetch('models/manifest.json')).json()) as { default: string };
    const meta = await client.load(`models/${manifest.default}`, document.baseURI);
    badge.textContent = meta.trained ? `model: ${meta.name}` : `untrained model: ${meta.name}`;
    badge.classList.toggle('untrained', !meta.trained);
    $('model-about').textContent = `${describeModel(meta)}. Inference runs in your browser (onnxruntime-web, WASM, ${client.threads} thread${client.threads === 1 ? '' : 's'}).`;
  } catch (e) {
    badge.textContent = 'model failed to load';
    say(`The model could not be loaded: ${(e as Error).message}`, 'error');
  }
  refreshButtons();
}

fileInput.addEventListener('change', async () => {
  const file = fileInput.files?.[0];
  if (!file) return;
  clearMessages();
  setProgress(0, `Decoding ${file.name}…`);
  try {
    const decoded = await decodeAudio(await file.arrayBuffer(), file.name);
    setProgress(0, 'Extracting speech features…');
    const f = await client.extractFeatures(decoded.mono16k, (d, t) => setProgress(d / t, `Extracting speech features… ${Math.round((100 * d) / t)}%`));
    audio = decoded;
    features = f;
    cache = null;
    clip = null;
    stage.setMotion(null, null);
    if (player.src) URL.revokeObjectURL(player.src);
    player.src = URL.createObjectURL(file);
    timeline.setAudio(decoded.mono16k, decoded.duration);
    timeline.setSegments([]);
    segments = [];
    setProgress(null, `${file.name}: ${decoded.duration.toFixed(1)} s, ${f.frames} frames; features in ${f.ms.toFixed(0)} ms.`);
    if (decoded.peak < 1e-3) say('The recording is silent (its peak is below −60 dBFS). The avatars can only listen; check the file or the microphone.', 'warn');
    if (f.frames < WINDOW) say(`The recording is ${decoded.duration.toFixed(1)} s, shorter than one generator window (${(WINDOW / FPS).toFixed(0)} s); it is padded with silence and the motion trimmed to its length.`, 'warn');
    say('Now mark who speaks when: drag on the lane of each speaker in the timeline, then press Generate.');
  } catch (e) {
    setProgress(null, '');
    say((e as Error).message, 'error');
  }
  refreshButtons();
});

genBtn.addEventListener('click', async () => {
  if (!audio || !features) return;
  clearMessages();
  if (segments.length === 0) {
    say('No speaker is marked yet. Drag on a lane of the timeline to mark when each person speaks, then press Generate again.', 'error');
    return;
  }
  try {
    checkSegments(segments, audio.duration);
  } catch (e) {
    say((e as Error).message, 'error');
    return;
  }
  const marking = rasterizeMarking(segments, features.frames);
  const t0 = performance.now();
  let first = 0;
  setProgress(0, 'Generating motion…');
  cache ??= new WindowCache(features.frames, client.meta!.io.inferenceHop);
  const job = client.generate(features.data, marking, features.frames, cache, {
    onPartial: (c, done, total) => {
      if (!first) first = performance.now() - t0;
      clip = c;
      stage.setMotion(c, marking);
      setProgress(done / total, `Generating motion… window ${done} of ${total}`);
    },
    onProgress: (done, total) => setProgress(done / total, `Generating motion… window ${done} of ${total}`),
  });
  running = job.id;
  cancelBtn.hidden = false;
  refreshButtons();
  try {
    clip = await job.done;
    stage.setMotion(clip, marking);
    const which = job.computed === job.total ? `${job.total} windows` : `${job.computed} of ${job.total} windows regenerated (the rest unchanged)`;
    setProgress(null, `Motion ready: ${clip.frames} frames, ${which}, in ${(performance.now() - t0).toFixed(0)} ms (first window playable after ${first.toFixed(0)} ms).`);
  } catch (e) {
    setProgress(null, (e as Error).name === 'AbortError' ? 'Generation cancelled.' : '');
    if ((e as Error).name !== 'AbortError') say((e as Error).message, 'error');
  } finally {
    running = null;
    cancelBtn.hidden = true;
    refreshButtons();
  }
});
cancelBtn.addEventListener('click', () => running !== null && client.cancel(running));

window.addEventListener('error', (e) => say(`Unexpected error: ${e.message}`, 'error'));
window.addEventListener('unhandledrejection', (e) => say(`Unexpected error: ${(e.reason as Error)?.message ?? e.reason}`, 'error'));

let lastT = -1;
function frame(): void {
  const t = player.currentTime;
  stage.render(t);
  if (t !== lastT) timeline.setPlayhead(t);
  lastT = t;
  requestAnimationFrame(frame);
}

/** A small read-only hook for the browser tests and for embedding developers. */
(window as unknown as { __s2m: unknown }).__s2m = {
  state: () => ({ model: client.meta?.name ?? null, trained: client.meta?.trained ?? null, frames: features?.frames ?? 0, motionFrames: clip?.frames ?? 0, segments: segments.length, threads: client.threads, isolated: globalThis.crossOriginIsolated }),
  boneRotations: (p: number) => [...stage.avatars[p].bones.entries()].map(([n, b]) => [n, b.quaternion.toArray()]),
  renderAt: (t: number) => stage.render(t),
};

resize();
requestAnimationFrame(frame);
void loadModel();
