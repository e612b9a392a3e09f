/**
 * <s2m-conversation>: a recording and who speaks when → three avatars conversing, in one custom element.
 *
 *   <s2m-conversation src="talk.ogg" labels="talk.txt" model="models/s2m-small-frames" camera="overview"
 *                     autoplay controls></s2m-conversation>
 *
 * Attributes: src (audio URL), labels (Audacity labels or CSV URL), model (URL stem of <name>.onnx + .json; default
 * the manifest's under models/), camera (a stage preset), autoplay, controls. Methods: generate(), play(), pause(),
 * seek(t), setMarking(segments). Events: ready (model loaded), progress ({stage, done, total}), motion ({frames}),
 * error ({message}) — a failure is an event, never an exception thrown into the host page. CSS parts: stage, audio,
 * status. Every element on a page with the same model shares one client (one model load, one set of Workers); the
 * Workers end when the last such element leaves the DOM.
 */
import { decodeAudio } from '../audio/decode';
import { S2MClient } from '../inference/client';
import { WindowCache } from '../inference/window-cache';
import type { ModelMeta } from '../model/meta';
import type { MotionClip } from '../motion/clip';
import { rasterizeMarking, type Segment } from '../motion/marking';
import { CAMERA_PRESETS, type CameraPreset, Stage } from '../stage/stage';
import { parseLabels } from '../timeline/labels';

interface Shared {
  client: S2MClient;
  meta: Promise<ModelMeta>;
  users: number;
}
const clients = new Map<string, Shared>();
/** Model loads so far, per page (the browser test checks that elements share one). */
export const modelLoads = { count: 0 };
/** Clients alive (each holds its Workers): 0 once every element has left the DOM. */
export const liveClients = (): number => clients.size;

async function modelStem(attr: string | null): Promise<string> {
  if (attr) return new URL(attr, document.baseURI).href;
  const r = await fetch(new URL('models/manifest.json', document.baseURI));
  if (!r.ok) throw new Error('models/manifest.json is missing: give the element a model attribute.');
  const { default: name } = (await r.json()) as { default: string };
  return new URL(`models/${name}`, document.baseURI).href;
}

function acquire(stem: string): Shared {
  let s = clients.get(stem);
  if (!s) {
    const client = new S2MClient();
    modelLoads.count++;
    s = { client, meta: client.load(stem, document.baseURI), users: 0 };
    clients.set(stem, s);
  }
  s.users++;
  return s;
}

function release(stem: string): void {
  const s = clients.get(stem);
  if (s && --s.users === 0) {
    clients.delete(stem);
    s.client.dispose();
  }
}

export class S2MConversation extends HTMLElement {
  static observedAttributes = ['src', 'labels', 'model', 'camera', 'controls'];
  private readonly canvas = document.createElement('canvas');
  private readonly audio = document.createElement('audio');
  private readonly status = document.createElement('div');
  private stage: Stage | null = null;
  private shared: { stem: string; s: Shared } | null = null;
  private features: { frames: number; data: Float32Array } | null = null;
  private cache: WindowCache | null = null;
  private segments: Segment[] = [];
  private clip: MotionClip | null = null;
  private raf = 0;
  private job: number | null = null;
  private loaded = '';
  private connected = false;

  constructor() {
    super();
    const root = this.attachShadow({ mode: 'open' });
    const style = document.createElement('style');
    style.textContent =
      ':host{display:block;position:relative;background:#1d2330;color:#e8ecf4;font:13px system-ui,sans-serif}' +
      'canvas{display:block;width:100%;aspect-ratio:16/9}audio{width:100%}div{padding:2px 6px;min-height:1.2em}';
    this.canvas.part.add('stage');
    this.audio.part.add('audio');
    this.status.part.add('status');
    this.status.setAttribute('role', 'status');
    root.append(style, this.canvas, this.audio, this.status);
  }

  connectedCallback(): void {
    this.connected = true;
    this.stage ??= new Stage(this.canvas);
    this.applyCamera();
    this.audio.controls = this.hasAttribute('controls');
    const frame = () => {
      const w = this.canvas.clientWidth;
      if (w && this.stage && this.canvas.width !== Math.round(w * devicePixelRatio))
        this.stage.resize(w, Math.round((w * 9) / 16));
      this.stage?.render(this.audio.currentTime);
      this.raf = requestAnimationFrame(frame);
    };
    frame();
    if (this.getAttribute('src')) void this.generate();
  }

  disconnectedCallback(): void {
    this.connected = false;
    cancelAnimationFrame(this.raf);
    this.audio.pause();
    if (this.job !== null && this.shared) this.shared.s.client.cancel(this.job);
    this.job = null;
    if (this.shared) release(this.shared.stem);
    this.shared = null;
    this.stage?.dispose();
    this.stage = null;
    this.loaded = '';
  }

  attributeChangedCallback(name: string, old: string | null, value: string | null): void {
    if (old === value || !this.connected) return;
    if (name === 'camera') this.applyCamera();
    else if (name === 'controls') this.audio.controls = value !== null;
    else void this.generate();
  }

  /** Load (once), featurise the audio, mark it, and generate; resolves with the motion, or null after an error event. */
  async generate(): Promise<MotionClip | null> {
    try {
      const src = this.getAttribute('src');
      if (!src) throw new Error('Give the element a src attribute (the recording).');
      const stem = await modelStem(this.getAttribute('model'));
      if (this.shared?.stem !== stem) {
        if (this.shared) release(this.shared.stem);
        this.shared = { stem, s: acquire(stem) };
        this.loaded = '';
      }
      const { client } = this.shared.s;
      const meta = await this.shared.s.meta;
      this.emit('ready', { model: meta.name, variant: meta.variant, threads: client.threads });
      const key = `${stem}|${src}|${this.getAttribute('labels') ?? ''}`;
      if (this.loaded !== key) {
        this.say('Decoding the recording…');
        const r = await fetch(new URL(src, document.baseURI));
        if (!r.ok) throw new Error(`The recording ${src} could not be loaded (HTTP ${r.status}).`);
        const bytes = await r.arrayBuffer();
        const name = src.split('/').pop() ?? src;
        const decoded = await decodeAudio(bytes, name);
        this.audio.src = URL.createObjectURL(new Blob([bytes]));
        const labels = this.getAttribute('labels');
        if (labels) {
          const l = await fetch(new URL(labels, document.baseURI));
          if (!l.ok) throw new Error(`The labels ${labels} could not be loaded (HTTP ${l.status}).`);
          this.segments = parseLabels(await l.text(), labels, decoded.duration);
        }
        this.features = await client.extractFeatures(decoded.mono16k, (done, total) =>
          this.emit('progress', { stage: 'features', done, total }),
        );
        this.cache = new WindowCache(this.features.frames, meta.io.inferenceHop);
        this.loaded = key;
      }
      return await this.run();
    } catch (e) {
      if ((e as Error).name === 'AbortError') return null;
      const message = (e as Error).message ?? String(e);
      this.say(message);
      this.emit('error', { message });
      return null;
    }
  }

  /** Who speaks when (seconds; who 0–2); regenerates only the windows the change touches. */
  async setMarking(segments: Segment[]): Promise<MotionClip | null> {
    this.segments = segments.map((s) => ({ ...s }));
    if (!this.features) return null;
    try {
      return await this.run();
    } catch (e) {
      this.emit('error', { message: (e as Error).message });
      return null;
    }
  }

  play(): Promise<void> {
    return this.audio.play().catch((e) => this.emit('error', { message: `The audio cannot play: ${e.message}` }));
  }

  pause(): void {
    this.audio.pause();
  }

  seek(t: number): void {
    this.audio.currentTime = Math.max(0, Math.min(t, this.audio.duration || t));
  }

  get motion(): MotionClip | null {
    return this.clip;
  }

  private async run(): Promise<MotionClip> {
    const f = this.features!;
    const { client } = this.shared!.s;
    const marking = rasterizeMarking(this.segments, f.frames);
    this.say('Generating motion…');
    const job = client.generate(f.data, marking, f.frames, this.cache!, {
      onPartial: (clip, done, total) => {
        this.stage?.setMotion(clip, marking);
        this.emit('progress', { stage: 'motion', done, total });
      },
      onProgress: (done, total) => this.emit('progress', { stage: 'motion', done, total }),
    });
    this.job = job.id;
    const clip = await job.done;
    this.job = null;
    this.clip = clip;
    this.stage?.setMotion(clip, marking);
    this.say('');
    this.emit('motion', { frames: clip.frames });
    if (this.hasAttribute('autoplay')) void this.play();
    return clip;
  }

  private applyCamera(): void {
    const c = this.getAttribute('camera') as CameraPreset | null;
    if (this.stage && c && (CAMERA_PRESETS as readonly string[]).includes(c)) this.stage.setCamera(c);
  }

  private say(text: string): void {
    this.status.textContent = text;
  }

  private emit(type: string, detail: unknown): void {
    this.dispatchEvent(new CustomEvent(type, { detail }));
  }
}

/** Register the element (once) under its tag. */
export function defineS2MConversation(tag = 's2m-conversation'): void {
  if (!customElements.get(tag)) customElements.define(tag, S2MConversation);
}
