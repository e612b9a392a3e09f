/**
 * Live mode, page side: MediaStreams in (one per participant, or one mixed stream marked with held keys), motion
 * out, posed on the audio clock. Owns its AudioContext, the capture worklet and live mode's Worker; borrows the
 * generator of a loaded S2MClient (one model load for the whole page).
 *
 * Display: the Worker sends frames a tick at a time; the pose shown is the one `delay` frames behind the audio
 * heard now, `delay` following the recent worst lag (src/live/display-delay.ts) so playback is smooth without
 * waiting longer than the machine needs. Streams that end or are muted are heard as silence (that participant
 * listens), said by `onStatus`; failures reach `onError` with a message, never as exceptions.
 */
import { FPS, MOTION_DIM, PEOPLE } from '../contracts';
import { S2MClient } from '../inference/client';
import { FACE_DIM, type Life } from '../motion/life';
import { type Capture, startCapture } from './capture';
import { DisplayDelay } from './display-delay';
import type { LiveFace } from './faces';
import type { FromLive, ToLive } from './protocol';
import { quantile } from './quantile';

export interface LiveOptions {
  /** One MediaStream per participant (3), or one mixed stream (1) marked with setHeld (keys 1/2/3). */
  streams: MediaStream[];
  /** The client (`await S2MClient.create()`) whose inference Worker serves the live windows. */
  client: S2MClient;
  /** URL stem of live mode's own generator (a causal one, models/manifest.json `live`), loaded in the client's
   * Worker beside its model; without it the client's model serves live mode too. */
  model?: string;
  /** Where vad/ and ort/ are (the page's folder by default). */
  assets?: string;
  /** Frames between generator runs (default 2: 67 ms; the generator takes ~15 ms a window on 2 cores). */
  tick?: number;
  onStatus?: (message: string) => void;
  onError?: (message: string) => void;
  /** Each batch of frames as it arrives (tests and the bench measure latency with it). */
  onFrames?: (f: Extract<FromLive, { type: 'frames' }>) => void;
}

const HISTORY = 30 * FPS; // frames kept for display (a ring)

export class LiveError extends Error {
  override name = 'LiveError';
}

/** Each stream must carry a live audio track; the message names the participant and the fix. */
export function checkStreams(streams: MediaStream[]): void {
  if (streams.length !== 1 && streams.length !== PEOPLE)
    throw new LiveError(
      `Live mode takes one stream per participant (3) or one mixed stream (1), not ${streams.length}.`,
    );
  streams.forEach((s, i) => {
    const who = streams.length === 1 ? 'The mixed stream' : `Participant ${i + 1}'s stream`;
    if (!(s instanceof MediaStream)) throw new LiveError(`${who} is not a MediaStream.`);
    const tracks = s.getAudioTracks();
    if (!tracks.length) throw new LiveError(`${who} has no audio track: pass a stream with a microphone in it.`);
    if (tracks.every((t) => t.readyState === 'ended'))
      throw new LiveError(`${who} has ended: ask for the microphone again (getUserMedia) and pass the new stream.`);
  });
}

export class LiveSession {
  readonly streams: 1 | 3;
  private readonly worker: Worker;
  private readonly ctx: AudioContext;
  private capture: Capture | null = null;
  private readonly motion = new Float32Array(HISTORY * MOTION_DIM);
  private readonly marking = new Float32Array(HISTORY * PEOPLE);
  private generated = 0;
  private t0 = -1;
  private t0Wall = 0;
  private readonly delay = new DisplayDelay();
  private readonly undo: (() => void)[] = [];
  private stopped = false;
  private started = false;
  /** The last 10 s of generator runs, for stats(). */
  private recent: { t: number; gen: number; vad: number; work: number; lag: number }[] = [];
  private dropped = 0;
  private retracted = 0; // turns the energy started and the VAD retracted
  /** Sound onsets in each participant's stream (performance.now() ms of the audio's capture): latency measures. */
  readonly audibleOnsets: { who: number; wall: number }[] = [];
  /** Each warm-up call's time (ms) before the capture started (src/live/warm.ts). */
  warmMs: { generator: number[]; vad: number[] } = { generator: [], vad: [] };

  private constructor(
    private readonly o: LiveOptions,
    private readonly ready: (e?: Error) => void,
  ) {
    this.streams = o.streams.length === 1 ? 1 : 3;
    this.worker = new Worker(new URL('./live.worker.ts', import.meta.url), { type: 'module' });
    this.ctx = new AudioContext({ latencyHint: 'interactive' });
  }

  /** Start live motion; rejects with a LiveError naming the problem (bad streams, no model, assets missing). */
  static async start(o: LiveOptions): Promise<LiveSession> {
    checkStreams(o.streams);
    if (!(o.client instanceof S2MClient))
      throw new LiveError('LiveSession.start needs a client: pass { client: await S2MClient.create() }.');
    let done!: (e?: Error) => void;
    const ready = new Promise<void>((res, rej) => {
      done = (e) => (e ? rej(e) : res());
    });
    const s = new LiveSession(o, done);
    try {
      const assets = o.assets ?? document.baseURI;
      const audio = new MessageChannel();
      const generator = S2MClient.workersOf(o.client).livePort(o.model);
      s.worker.onmessage = (e: MessageEvent<FromLive>) => s.onMessage(e.data);
      s.worker.onerror = (e) => s.fail(`Live mode's Worker failed (${e.message || 'no reason given'}).`);
      s.post(
        {
          type: 'start',
          streams: s.streams,
          tick: o.tick ?? 2,
          sampleRate: s.ctx.sampleRate,
          vadModelUrl: new URL('vad/silero_vad_v5.onnx', assets).href,
          wasmPaths: new URL('ort/', assets).href,
          generator,
          audio: audio.port2,
        },
        [audio.port2, generator],
      );
      await ready;
      s.capture = await startCapture(s.ctx, o.streams, audio.port1);
      s.watchTracks();
      if (s.ctx.state !== 'running') s.awaitGesture();
      return s;
    } catch (e) {
      s.stop();
      throw e instanceof LiveError ? e : new LiveError((e as Error).message ?? String(e));
    }
  }

  /** One mixed stream: participant who (0–2) speaks while their key is held. */
  setHeld(who: number, down: boolean): void {
    if (this.streams === 1) this.post({ type: 'held', who, down });
  }

  /** The frame (fractional) shown now: `delay` frames behind the audio heard. */
  shownFrame(): number {
    if (this.t0 < 0) return -1;
    const heard = (this.ctx.currentTime - this.t0) * FPS;
    return Math.max(0, Math.min(this.generated - 1, heard - this.delay.frames));
  }

  /** performance.now() at which stream frame `frame` was captured (its audio heard). */
  frameWall(frame: number): number {
    return this.t0Wall + (frame / FPS) * 1000;
  }

  /** Pose (132 channels, degrees) and marking (3) at the frame shown now; null before the first frames. */
  pose(
    out = new Float32Array(MOTION_DIM),
    marks = new Float32Array(PEOPLE),
  ): { frame: number; pose: Float32Array; marking: Float32Array } | null {
    const f = this.shownFrame();
    if (f < 0 || this.generated === 0) return null;
    const k = Math.floor(f);
    const k1 = Math.min(this.generated - 1, k + 1);
    const u = f - k;
    const a = (k % HISTORY) * MOTION_DIM;
    const b = (k1 % HISTORY) * MOTION_DIM;
    for (let c = 0; c < MOTION_DIM; c++) out[c] = this.motion[a + c] * (1 - u) + this.motion[b + c] * u;
    marks.set(this.marking.subarray((k % HISTORY) * PEOPLE, ((k % HISTORY) + 1) * PEOPLE));
    return { frame: f, pose: out, marking: marks };
  }

  /**
   * Load and lag over the last 10 s: generator time per window; the generator's and VAD's CPU share (cpuShare) and
   * the live Worker's (workerShare: VAD, resampling, features, faces), each of one core; the display delay.
   */
  stats(): {
    generateMsP50: number;
    generateMsP95: number;
    cpuShare: number;
    workerShare: number;
    lagFramesP95: number;
    delayFrames: number;
    dropped: number;
    generated: number;
    retracted: number;
  } {
    const q = (xs: number[], p: number) => (xs.length ? quantile(xs, p) : 0);
    const r = this.recent;
    const wall = r.length > 1 ? r[r.length - 1].t - r[0].t : 0;
    const busy = r.slice(1).reduce((s, x) => s + x.gen + x.vad, 0);
    const worker = r.slice(1).reduce((s, x) => s + x.vad + x.work, 0);
    return {
      generateMsP50: q(
        r.map((x) => x.gen),
        0.5,
      ),
      generateMsP95: q(
        r.map((x) => x.gen),
        0.95,
      ),
      cpuShare: wall > 0 ? busy / wall : 0,
      workerShare: wall > 0 ? worker / wall : 0,
      lagFramesP95: q(
        r.map((x) => x.lag),
        0.95,
      ),
      delayFrames: this.delay.frames,
      dropped: this.dropped,
      generated: this.generated,
      retracted: this.retracted,
    };
  }

  /** End live mode: the Worker terminated, the capture and its AudioContext closed, track listeners removed. */
  stop(): void {
    if (this.stopped) return;
    this.stopped = true;
    try {
      this.post({ type: 'stop' });
    } catch {
      /* the Worker is already gone */
    }
    this.worker.terminate();
    for (const u of this.undo) u();
    void this.capture?.close();
    void this.ctx.close().catch(() => undefined);
  }

  /** The browser holds the audio until the page is used (see onStatus). */
  get waitingForGesture(): boolean {
    return this.ctx.state !== 'running' && !this.stopped;
  }

  get isStopped(): boolean {
    return this.stopped;
  }

  /** The newest frame of face and idle life heard, as a one-frame Life for the stage (null before any). */
  life(): Life | null {
    return this.faceFrame < 0 ? null : this.faceNow;
  }

  private readonly faceNow: Life = {
    frames: 1,
    face: new Float32Array(PEOPLE * FACE_DIM),
    breath: new Float32Array(PEOPLE),
    saccade: new Float32Array(PEOPLE * 2),
  };
  private faceFrame = -1;

  /** When (performance.now() ms) each person's mouth was known to open (crossing 0.3): the mouth latency measure. */
  readonly mouthOpened: { who: number; wall: number }[] = [];
  private readonly wasOpen = [false, false, false];

  private onFace(m: LiveFace): void {
    if (!m.count) return;
    const now = performance.now();
    for (let j = 0; j < m.count; j++)
      for (let p = 0; p < PEOPLE; p++) {
        const open = m.face[(j * PEOPLE + p) * FACE_DIM] > 0.3;
        if (open && !this.wasOpen[p] && this.mouthOpened.length < 10_000) this.mouthOpened.push({ who: p, wall: now });
        this.wasOpen[p] = open;
      }
    const j = m.count - 1;
    this.faceNow.face.set(m.face.subarray(j * PEOPLE * FACE_DIM, (j + 1) * PEOPLE * FACE_DIM));
    this.faceNow.breath.set(m.breath.subarray(j * PEOPLE, (j + 1) * PEOPLE));
    this.faceNow.saccade.set(m.saccade.subarray(j * PEOPLE * 2, (j + 1) * PEOPLE * 2));
    this.faceFrame = m.first + j;
  }

  private onMessage(m: FromLive): void {
    if (m.type === 'ready') {
      this.started = true;
      this.warmMs = m.warmMs;
      this.ready();
    } else if (m.type === 'error') this.fail(m.message);
    else if (m.type === 'face') this.onFace(m);
    else {
      this.t0 = m.t0;
      this.t0Wall = performance.now() - (this.ctx.currentTime - m.t0) * 1000;
      for (const o of m.onsets)
        if (this.audibleOnsets.length < 10_000) this.audibleOnsets.push({ who: o.who, wall: this.frameWall(o.frame) });
      for (let j = 0; j < m.count; j++) {
        const k = (m.first + j) % HISTORY;
        this.motion.set(m.motion.subarray(j * MOTION_DIM, (j + 1) * MOTION_DIM), k * MOTION_DIM);
        this.marking.set(m.marking.subarray(j * PEOPLE, (j + 1) * PEOPLE), k * PEOPLE);
      }
      if (m.first > this.generated) this.dropped += m.first - this.generated;
      this.retracted = m.retracted;
      this.generated = m.first + m.count;
      // the lag of the newest frame behind the audio heard now, in frames; delay follows its recent maximum
      const lag = (this.ctx.currentTime - this.t0) * FPS - this.generated;
      const now = performance.now();
      this.recent.push({ t: now, gen: m.generateMs, vad: m.vadMs, work: m.workMs, lag });
      while (this.recent.length && this.recent[0].t < now - 10_000) this.recent.shift();
      this.delay.update(lag, now);
      this.o.onFrames?.(m);
    }
  }

  private fail(message: string): void {
    if (!this.started) this.ready(new LiveError(message));
    else this.o.onError?.(message);
  }

  /** The browser holds audio until the page is used: say so, and resume on the first click or key. */
  private awaitGesture(): void {
    this.o.onStatus?.(
      'The browser holds audio until the page is clicked or a key is pressed: live motion starts then.',
    );
    const go = () => {
      void this.ctx.resume().then(() => this.o.onStatus?.('Live.'));
      for (const t of ['pointerdown', 'keydown']) document.removeEventListener(t, go, true);
    };
    for (const t of ['pointerdown', 'keydown']) document.addEventListener(t, go, true);
    this.undo.push(() => {
      for (const t of ['pointerdown', 'keydown']) document.removeEventListener(t, go, true);
    });
  }

  /** Track events, and a poll: a track stopped by its page ends without an event. */
  private watchTracks(): void {
    const seen = new Map<MediaStreamTrack, string>();
    const check = () => {
      let live = false;
      this.o.streams.forEach((s, i) => {
        const who = this.streams === 1 ? 'The mixed stream' : `Participant ${i + 1}`;
        for (const t of s.getAudioTracks()) {
          const state = t.readyState === 'ended' ? 'ended' : t.muted || !t.enabled ? 'muted' : 'live';
          if (state !== 'ended') live = true;
          const was = seen.get(t) ?? 'live';
          seen.set(t, state);
          if (state === was || this.stopped) continue;
          if (state === 'ended')
            this.o.onStatus?.(`${who}'s stream ended: heard as silence from now on (their avatar listens).`);
          else if (state === 'muted') this.o.onStatus?.(`${who} is muted: heard as silence until unmuted.`);
          else this.o.onStatus?.(`${who} is heard again.`);
        }
      });
      if (!live && !this.stopped) {
        this.o.onStatus?.('Every stream has ended: live motion stopped.');
        this.stop();
      }
    };
    for (const s of this.o.streams)
      for (const t of s.getAudioTracks())
        for (const type of ['ended', 'mute', 'unmute']) {
          t.addEventListener(type, check);
          this.undo.push(() => t.removeEventListener(type, check));
        }
    const timer = setInterval(check, 500);
    this.undo.push(() => clearInterval(timer));
  }

  private post(m: ToLive, transfer: Transferable[] = []): void {
    this.worker.postMessage(m, transfer);
  }
}
