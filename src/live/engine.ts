/**
 * The live pipeline's logic, without the Worker global or ORT (tests drive it with stand-ins): audio of one or
 * three participants at 16 kHz in, motion frames out.
 *
 * - voice activity per participant (Silero, 512-sample frames) → LiveMarker → who speaks at each frame; with one
 *   mixed stream the marking comes from held keys instead (setHeld);
 * - speech features of the mix (the conversation the model hears), incrementally (StreamingExtractor);
 * - every `tick` frames (every frame for TURN_FAST_FRAMES after a change of who speaks), once both are known that
 *   far, one generator window over the last WINDOW frames; its newest frames are joined on (LiveJoiner) and sent
 *   out in degrees with the marking they were generated with.
 *
 * A generation still running when the next tick is due is not queued: the next one covers every frame since, so a
 * slow machine drops resolution, never falls behind (`dropped` counts catch-ups).
 */
import { FPS, featureConfig, MOTION_DIM, PEOPLE, SPEECH_DIM, VAD_FRAME, WINDOW } from '../contracts';
import { StreamingExtractor } from '../features/extract';
import { gainFactor, LevelTracker, scaleInPlace } from '../features/level';
import { denormalize } from '../motion/clip';
import { type LiveFace, LiveFaces } from './faces';
import { LiveJoiner, liveTaus } from './join';
import { LiveMarker } from './marker';

/** No mix rows: own streams' faces come from their own extractors (src/live/faces.ts). */
const NO_ROWS = { frames: 0, data: new Float32Array(0) };
const QUIET_RMS = 0.003; // −50 dBFS
const LOUD_ONSET_RMS = 0.01; // −40 dBFS
/**
 * Frames after a change of who speaks during which a window is generated every frame instead of every `tick`: the
 * new speaker's first pose and the listeners' turn to them (0.3–0.5 s in) are shown as soon as they are computed,
 * up to a tick sooner; the rest of the time `tick` keeps the generator's share of a core low.
 */
export const TURN_FAST_FRAMES = 24;

export interface LiveDeps {
  /** Speech probability of participant `who`'s next VAD frame. */
  vad(who: number, frame: Float32Array): Promise<number>;
  /**
   * One generator window: raw features [WINDOW × 33] and marking [WINDOW × 3] → normalised motion [WINDOW × 132].
   * `first`: the absolute frame of row 0 (negative while fewer than WINDOW frames were heard), for a noise input.
   */
  generate(speech: Float32Array, marking: Float32Array, first: number): Promise<Float32Array>;
}

export interface LiveFrames {
  first: number;
  count: number;
  /** [count × 132] degrees. */
  motion: Float32Array;
  /** [count × 3] who speaks, as the generator was told. */
  marking: Float32Array;
  /** Audible onsets since the last frames (a participant's stream turning loud after ≥ 0.3 s quiet): the latency
   * measure's start, at the frame (fractional) where the loud VAD frame began. */
  onsets: { who: number; frame: number }[];
  /** Turns started on the energy and retracted by the VAD so far (all participants). */
  retracted: number;
  generateMs: number;
}

export interface LiveEngineOptions {
  /** 3: one stream per participant (VAD marks); 1: one mixed stream (held keys mark). */
  streams: 1 | 3;
  tick: number;
  /** Frames heard after the newest frame shown: the generator's lookahead (src/model/meta.ts liveLookahead), 0 for
   * a generator that is not causal. */
  lookahead?: number;
  motionMin: ArrayLike<number>;
  motionMax: ArrayLike<number>;
}

export class LiveEngine {
  private readonly markers = Array.from({ length: PEOPLE }, () => new LiveMarker());
  private readonly extractor = new StreamingExtractor();
  private readonly level = new LevelTracker(featureConfig.sampleRate);
  private features = new Float32Array(0); // the last WINDOW frames' raw features
  private featureFrames = 0;
  private readonly vadBuf: Float32Array[] = [];
  private readonly vadFill: number[] = [];
  private readonly joiner = new LiveJoiner(MOTION_DIM, liveTaus());
  private generated = 0; // frames of motion sent
  private busy = false;
  private queue: Float32Array[][] = [];
  private pumping: Promise<void> | null = null;
  private readonly held = [0, 0, 0];
  private heldMarks: number[][] = [[], [], []];
  private readonly vadFrames = [0, 0, 0];
  private readonly quietFor = [0, 0, 0];
  private onsets: { who: number; frame: number }[] = [];
  private readonly faces: LiveFaces | null;
  dropped = 0;
  closed = false;
  /** Time spent mixing, levelling and extracting features (ms, since the owner last reset it; VAD not included). */
  featureMs = 0;

  constructor(
    private readonly deps: LiveDeps,
    private readonly opts: LiveEngineOptions,
    private readonly onFrames: (f: LiveFrames) => void,
    private readonly onError: (e: Error) => void,
    /** The face and idle life of each new frame, as soon as its audio is heard (src/live/faces.ts). */
    private readonly onFace?: (f: LiveFace) => void,
  ) {
    this.faces = onFace ? new LiveFaces(opts.streams) : null;
    for (let p = 0; p < opts.streams; p++) {
      this.vadBuf.push(new Float32Array(VAD_FRAME));
      this.vadFill.push(0);
    }
  }

  /** Hold or release participant who's key (one mixed stream): they speak from the frame being heard now. */
  setHeld(who: number, down: boolean): void {
    this.held[who] = down ? 1 : 0;
  }

  /** Next chunk: one Float32Array per stream, 16 kHz, equal lengths. Processed in order, asynchronously. */
  push(channels: Float32Array[]): void {
    if (this.closed) return;
    // own streams: the faces at once, not behind the VAD's queue (a mouth must lead the body)
    if (this.faces && this.opts.streams === 3) this.face(channels, NO_ROWS);
    this.queue.push(channels);
    this.pumping ??= this.pump().finally(() => {
      this.pumping = null;
    });
  }

  /** Resolves when everything pushed so far is processed (tests). */
  async drain(): Promise<void> {
    while (this.pumping) await this.pumping;
  }

  close(): void {
    this.closed = true;
    this.queue = [];
  }

  private async pump(): Promise<void> {
    try {
      while (this.queue.length && !this.closed) {
        const channels = this.queue.shift()!;
        await this.hear(channels);
        this.maybeGenerate();
      }
    } catch (e) {
      this.closed = true;
      this.onError(e as Error);
    }
  }

  private async hear(channels: Float32Array[]): Promise<void> {
    const n = channels[0].length;
    // The conversation as the model hears it offline: the sum of the tracks (src/audio/wav.ts mixTracks, which
    // scales a clipping mix down by its peak; live cannot see the peak ahead, so it clamps the sum), then at the
    // level the model was trained at (contracts/speech-level.json, as offline scales a whole recording: unclamped,
    // so that loud peaks lifted over full scale reach the features as they do offline).
    const started = performance.now();
    const mix = new Float32Array(n);
    for (const ch of channels) for (let i = 0; i < n; i++) mix[i] += ch[i];
    if (channels.length > 1) for (let i = 0; i < n; i++) mix[i] = Math.max(-1, Math.min(1, mix[i]));
    const factor = gainFactor(this.level.gainFor(mix));
    this.level.push(mix);
    scaleInPlace(mix, factor);
    const f = this.extractor.push(mix);
    if (f.frames) this.appendFeatures(f.data, f.frames);
    this.featureMs += performance.now() - started;
    if (this.opts.streams === 1) {
      for (let p = 0; p < PEOPLE; p++)
        while (this.heldMarks[p].length < this.featureFrames) this.heldMarks[p].push(this.held[p]);
      this.face(channels, f);
      return;
    }
    for (let p = 0; p < this.opts.streams; p++) {
      const ch = channels[p];
      let i = 0;
      while (i < n) {
        const take = Math.min(VAD_FRAME - this.vadFill[p], n - i);
        this.vadBuf[p].set(ch.subarray(i, i + take), this.vadFill[p]);
        this.vadFill[p] += take;
        i += take;
        if (this.vadFill[p] === VAD_FRAME) {
          const buf = this.vadBuf[p];
          const rms = Math.sqrt(buf.reduce((s, v) => s + v * v, 0) / VAD_FRAME);
          this.audible(p, rms);
          const m = this.markers[p];
          const wasTurn = m.isSpeaking && !m.isTentative;
          m.push(await this.deps.vad(p, buf), rms);
          // a turn the VAD confirmed (not an energy onset it may retract) takes the floor from a silent speaker
          if (!wasTurn && m.isSpeaking && !m.isTentative)
            for (let q = 0; q < this.opts.streams; q++) if (q !== p) this.markers[q].yieldFloor();
          this.vadFill[p] = 0;
        }
      }
    }
  }

  private face(channels: Float32Array[], mix: { frames: number; data: Float32Array }): void {
    if (!this.faces) return;
    const face = this.faces.push(channels, mix, this.heldMarks);
    if (face.count) this.onFace?.(face);
  }

  /** Onsets of sound in each participant's stream (for measuring latency, not for marking). */
  private audible(p: number, rms: number): void {
    const i = this.vadFrames[p]++;
    if (rms < QUIET_RMS) this.quietFor[p]++;
    else if (rms >= LOUD_ONSET_RMS) {
      if (this.quietFor[p] * VAD_FRAME >= 0.3 * featureConfig.sampleRate)
        this.onsets.push({ who: p, frame: ((i * VAD_FRAME) / featureConfig.sampleRate) * FPS });
      this.quietFor[p] = 0;
    }
  }

  private appendFeatures(data: Float32Array, frames: number): void {
    const keep = Math.min(WINDOW, this.featureFrames + frames);
    const next = new Float32Array(keep * SPEECH_DIM);
    const all = new Float32Array(this.features.length + data.length);
    all.set(this.features);
    all.set(data, this.features.length);
    next.set(all.subarray(all.length - keep * SPEECH_DIM));
    this.features = next;
    this.featureFrames += frames;
  }

  private mark(p: number, k: number): number {
    return this.opts.streams === 1 ? (this.heldMarks[p][k] ?? 0) : this.markers[p].at(k);
  }

  /** Frames known for both the features and the marking. */
  private known(): number {
    if (this.opts.streams === 1) return this.featureFrames;
    return Math.min(this.featureFrames, ...this.markers.map((m) => m.frames));
  }

  private get ahead(): number {
    return this.opts.lookahead ?? 0;
  }

  private maybeGenerate(): void {
    const n = this.known();
    const shown = n - this.ahead; // the newest frame whose lookahead has been heard
    if (this.busy || shown < 2 || shown - this.generated < this.due(shown)) return;
    this.busy = true;
    void this.generateTo(n)
      .catch((e) => {
        this.closed = true;
        this.onError(e as Error);
      })
      .finally(() => {
        this.busy = false;
      });
  }

  /** Frames to wait for between windows: 1 within TURN_FAST_FRAMES of a change of who speaks, else `tick`. */
  private due(shown: number): number {
    const k = shown - 1;
    const before = Math.max(0, k - TURN_FAST_FRAMES);
    for (let p = 0; p < PEOPLE; p++) if (this.mark(p, k) !== this.mark(p, before)) return 1;
    return this.opts.tick;
  }

  private async generateTo(n: number): Promise<void> {
    const t0 = performance.now();
    // The window ends at frame n; before the first frame it repeats frame 0 (the stream's own start).
    const have = Math.min(WINDOW, this.featureFrames);
    const speech = new Float32Array(WINDOW * SPEECH_DIM);
    const marking = new Float32Array(WINDOW * PEOPLE);
    const lastHeld = this.featureFrames - 1;
    for (let r = 0; r < WINDOW; r++) {
      const k = Math.max(0, n - WINDOW + r);
      const row = Math.max(0, Math.min(have - 1, have - 1 - (lastHeld - k)));
      speech.set(this.features.subarray(row * SPEECH_DIM, (row + 1) * SPEECH_DIM), r * SPEECH_DIM);
      for (let p = 0; p < PEOPLE; p++) marking[r * PEOPLE + p] = this.mark(p, k);
    }
    // the window's last `ahead` frames are speech heard after the frames shown now
    const rows = WINDOW - this.ahead;
    const shown = n - this.ahead;
    let count = shown - this.generated;
    if (count > rows - 2) {
      this.dropped++;
      this.generated = shown - (rows - 2);
      count = rows - 2;
    }
    const told = marking.slice((rows - count) * PEOPLE, rows * PEOPLE); // the generator may take its inputs
    const out = await this.deps.generate(speech, marking, n - WINDOW);
    if (this.closed) return;
    const win = out.subarray(0, rows * MOTION_DIM);
    const motion = denormalize(this.joiner.append(win, count), this.opts.motionMin, this.opts.motionMax, true);
    const first = this.generated;
    this.generated = shown;
    this.onFrames({
      first,
      count,
      motion,
      marking: told,
      onsets: this.onsets.splice(0),
      retracted: this.markers.reduce((k, m) => k + m.retracted, 0),
      generateMs: performance.now() - t0,
    });
    this.maybeGenerate();
  }
}
