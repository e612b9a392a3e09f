/**
 * <s2m-conversation>: a recording and who speaks when, or live streams → three avatars conversing, in one element.
 *
 *   <s2m-conversation src="talk.ogg" labels="talk.txt" camera="overview" autoplay controls></s2m-conversation>
 *
 * Attributes: src (audio URL), labels (Audacity labels or CSV URL), model (URL stem of <name>.onnx + .json; default
 * the manifest's under <assets>models/), live-model (live mode's generator; default the manifest's `live` one with the
 * default model, else the model itself), take (which sample of the motion a model with a noise input gives, an
 * integer; default 0), assets (where ort/, vad/, models/ are; default the page's folder), avatars
 * (up to three VRM URLs, "-" keeps a seat's built-in one), camera (a stage preset), autoplay, controls. Methods:
 * generate(), play(), pause(), seek(t), setMarking(segments), setStreams(streams), setHeld(who, down). Events:
 * ready, progress, motion, live, status, avatars, error ({message}: a failure is an event, never an exception
 * thrown into the host page). CSS parts: stage, audio, status. Elements with the same model share one client
 * (src/element/shared-clients.ts).
 */
import { MOTION_DIM, PEOPLE } from '../contracts';
import type { Generation, Recording } from '../inference/recording';
import { LiveSession } from '../live/session';
import type { ModelMeta } from '../model/meta';
import type { MotionClip } from '../motion/clip';
import type { Segment } from '../motion/marking';
import { CAMERA_PRESETS, type CameraPreset, Stage } from '../stage/stage';
import { loadSeatAvatars } from './avatars';
import type { Listener, S2MConversationEvents } from './events';
import { fetchRecording } from './recording';
import { acquire, liveModelMeta, liveModelStem, modelStem, release, type Shared } from './shared-clients';

export type { S2MConversationEvents } from './events';

const LIFE = ['mouths', 'blinks', 'breathing'] as const;

export class S2MConversation extends HTMLElement {
  override addEventListener<K extends keyof S2MConversationEvents>(
    type: K,
    listener: Listener<K, S2MConversation>,
    options?: boolean | AddEventListenerOptions,
  ): void;
  override addEventListener(
    type: string,
    listener: EventListenerOrEventListenerObject,
    options?: boolean | AddEventListenerOptions,
  ): void;
  override addEventListener(type: string, listener: unknown, options?: boolean | AddEventListenerOptions): void {
    super.addEventListener(type, listener as EventListenerOrEventListenerObject, options);
  }

  static observedAttributes = [
    'src',
    'labels',
    'model',
    'live-model',
    'take',
    'camera',
    'controls',
    'avatars',
    'assets',
    'mouths',
    'blinks',
    'breathing',
  ];
  private readonly canvas = document.createElement('canvas');
  private readonly audio = document.createElement('audio');
  private readonly status = document.createElement('div');
  private stage: Stage | null = null;
  private shared: { stem: string; s: Shared } | null = null;
  private recording: Recording | null = null;
  private segments: Segment[] = [];
  private clip: MotionClip | null = null;
  private raf = 0;
  private job: Generation | null = null;
  private loaded = '';
  private connected = false;
  private live: LiveSession | null = null;
  private liveCalls = 0;
  private visibility: IntersectionObserver | null = null;
  private onScreen = true;
  private readonly liveMarks = new Float32Array(PEOPLE);
  private readonly livePose: MotionClip & { data: Float32Array<ArrayBuffer> } = {
    frames: 1,
    data: new Float32Array(MOTION_DIM),
    marking: this.liveMarks,
  };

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
    this.applyLife();
    this.audio.controls = this.hasAttribute('controls');
    // Draw only while the stage is on screen: a hidden or scrolled-away element would queue frames nobody sees
    // (with software WebGL, seconds of them: the next page load waited ~25 s for the queue).
    this.visibility ??= new IntersectionObserver((entries) => {
      this.onScreen = entries.some((e) => e.isIntersecting);
    });
    this.visibility.observe(this.canvas);
    const frame = () => {
      this.raf = requestAnimationFrame(frame);
      const w = this.canvas.clientWidth;
      if (!w || !this.onScreen) return;
      if (this.stage && this.canvas.width !== Math.round(w * devicePixelRatio))
        this.stage.resize(w, Math.round((w * 9) / 16));
      const live = this.live?.pose(this.livePose.data, this.liveMarks);
      if (live) {
        this.livePose.life = this.live?.life() ?? undefined;
        this.stage?.setMotion(this.livePose);
        this.stage?.render(0);
      } else this.stage?.render(this.audio.currentTime);
    };
    frame();
    if (this.getAttribute('avatars')) void this.loadAvatars();
    if (this.getAttribute('src')) void this.generate();
  }

  disconnectedCallback(): void {
    this.connected = false;
    cancelAnimationFrame(this.raf);
    this.visibility?.disconnect();
    this.audio.pause();
    this.liveCalls++;
    this.live?.stop();
    this.live = null;
    this.job?.cancel();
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
    else if (LIFE.includes(name as (typeof LIFE)[number])) this.applyLife();
    else if (name === 'controls') this.audio.controls = value !== null;
    else if (name === 'avatars') void this.loadAvatars();
    else if (name === 'live-model')
      return; // the next setStreams uses it
    else if (name !== 'assets' || this.getAttribute('src')) void this.generate();
  }

  /** mouths="off", blinks="off", breathing="off" turn that part of the face and idle life off (all on by default). */
  private applyLife(): void {
    const on = (k: string) => this.getAttribute(k)?.trim().toLowerCase() !== 'off';
    this.stage?.setLifeToggles({ mouths: on('mouths'), blinks: on('blinks'), breathing: on('breathing') });
  }

  /** Load (once), featurise the audio, mark it, and generate; resolves with the motion, or null after an error event. */
  async generate(): Promise<MotionClip | null> {
    try {
      const src = this.getAttribute('src');
      if (!src) throw new Error('Give the element a src attribute (the recording).');
      const client = await (await this.model()).client;
      const key = `${this.shared?.stem}|${src}|${this.getAttribute('labels') ?? ''}`;
      if (this.loaded !== key) {
        this.say('Decoding the recording…');
        const rec = await fetchRecording(src, this.getAttribute('labels'));
        this.audio.src = URL.createObjectURL(new Blob([rec.bytes]));
        if (rec.segments) this.segments = rec.segments;
        const decoded = rec.decoded;
        this.recording = await client.prepare(decoded.mono16k, {
          onProgress: (done, total) => this.emit('progress', { stage: 'features', done, total }),
        });
        this.loaded = key;
      }
      return await this.run();
    } catch (e) {
      if ((e as Error).name !== 'AbortError') this.fail(e);
      return null;
    }
  }

  /**
   * Live mode: one MediaStream per participant (3; their voice activity marks who speaks) or one mixed stream (1;
   * mark with setHeld, e.g. keys 1/2/3 held). null stops it. Resolves true once live motion runs, false after an
   * error event (bad streams, no model, assets missing).
   */
  async setStreams(streams: MediaStream[] | null): Promise<boolean> {
    const call = ++this.liveCalls; // a later call (or leaving the page) supersedes this one
    this.live?.stop();
    this.live = null;
    if (!streams) {
      this.stage?.setMotion(this.clip);
      return true;
    }
    try {
      const shared = await this.model(); // loaded: model() waits for its metadata
      this.audio.pause();
      this.say('Starting live motion…');
      const session = await LiveSession.start({
        streams,
        client: await shared.client,
        model: await liveModelStem(this.getAttribute('live-model'), this.getAttribute('model'), this.assets),
        assets: this.assets,
        onStatus: (message) => {
          this.say(message);
          this.emit('status', { message });
        },
        onError: (message) => this.fail(new Error(message)),
        onFrames: (f) =>
          this.emit('live', { first: f.first, count: f.count, speaking: Array.from(f.marking.subarray(-3)) }),
      });
      if (!this.connected || call !== this.liveCalls) {
        session.stop(); // the element left the page, or a later setStreams came first
        return false;
      }
      this.live = session;
      if (!session.waitingForGesture)
        this.say(streams.length === 1 ? 'Live: hold 1, 2 or 3 while that person speaks.' : 'Live.');
      return true;
    } catch (e) {
      this.fail(e);
      return false;
    }
  }

  /** One mixed stream: participant who (0–2) speaks while held. */
  setHeld(who: number, down: boolean): void {
    this.live?.setHeld(who, down);
  }

  /**
   * The metadata of the generator live mode uses on this element: the live-model attribute's, else (with no model
   * attribute) the manifest's `live` one, else the element's own model. Rejects with the reason, naming the file.
   */
  liveModel(): Promise<ModelMeta> {
    return liveModelMeta(this.getAttribute('live-model'), this.getAttribute('model'), this.assets);
  }

  /** The live session (stats, the shown frame), or null. */
  get liveSession(): LiveSession | null {
    return this.live;
  }

  /** Who speaks when (seconds; who 0–2); regenerates only the windows the change touches. */
  async setMarking(segments: Segment[]): Promise<MotionClip | null> {
    this.segments = segments.map((s) => ({ ...s }));
    if (!this.recording) return null;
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
    this.say('Generating motion…');
    const take = this.getAttribute('take');
    const job = this.recording!.generate(this.segments, {
      take: take === null || take.trim() === '' ? 0 : Number(take),
      onPartial: (clip, done, total) => {
        this.stage?.setMotion(clip);
        this.emit('progress', { stage: 'motion', done, total });
      },
      onProgress: (done, total) => this.emit('progress', { stage: 'motion', done, total }),
    });
    this.job = job;
    const clip = await job.done;
    this.job = null;
    this.clip = clip;
    this.stage?.setMotion(clip);
    this.say('');
    this.emit('motion', { frames: clip.frames });
    if (this.hasAttribute('autoplay')) void this.play();
    return clip;
  }

  /** Where ort/, vad/ and models/ are: the assets attribute (relative to the page), else the page's folder. */
  get assets(): string {
    return new URL(this.getAttribute('assets') ?? './', document.baseURI).href;
  }

  /** The shared client of this element's model (loaded once per page); emits ready. */
  private async model(): Promise<Shared> {
    const stem = await modelStem(this.getAttribute('model'), this.assets);
    if (this.shared?.stem !== stem) {
      if (this.shared) release(this.shared.stem);
      this.shared = { stem, s: acquire(stem, this.assets) };
      this.loaded = '';
    }
    const client = await this.shared.s.client;
    this.emit('ready', { model: client.model.name, variant: client.model.variant, threads: client.threads });
    return this.shared.s;
  }

  /** Each seat's VRM (seats that fail keep their built-in avatar, each failure an error event); then `avatars`. */
  private async loadAvatars(): Promise<void> {
    const seats = await loadSeatAvatars(
      this.getAttribute('avatars'),
      () => this.stage,
      (e) => this.fail(e),
    );
    if (seats) this.emit('avatars', { seats });
  }

  private fail(e: unknown): void {
    const message = (e as Error).message ?? String(e);
    this.say(message);
    this.emit('error', { message });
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

declare global {
  interface HTMLElementTagNameMap {
    's2m-conversation': S2MConversation;
  }
}
