/**
 * The page side of the feature and inference Workers: extract features, stream generator windows, assemble the
 * motion clip as windows arrive. Internal: the package's S2MClient (client.ts) wraps one; the app and the element
 * use it directly (warm-ups, per-person tracks at the mix's gain, live mode's port).
 */

import { disposedError } from '../api/usage-error';
import { featureConfig, MOTION_DIM, PEOPLE, SPEECH_DIM, WINDOW } from '../contracts';
import { frameCount, sampleRange } from '../features/framing';
import { gainFactor, recordingGainDb } from '../features/level';
import type { FromFeatures, ToFeatures } from '../features/protocol';
import { speechLikeSignal } from '../features/warm-signal';
import type { ModelMeta } from '../model/meta';
import type { MotionClip } from '../motion/clip';
import { assembleMotion } from '../post/assemble';
import { IdleWatch } from './idle';
import { DISPOSED, DISPOSED_ID, InferencePool } from './pool';
import type { FromInference } from './protocol';
import { type GenerateOptions, type Generation, type PrepareOptions, Recording, type WindowRunner } from './recording';
import { savedFor } from './saved-features';
import type { WindowCache } from './window-cache';

/** What a feature Worker's answers to one request go to. */
type FeatureRequest = (m: FromFeatures) => void;

/** One generation in the inference Worker: what it asked for, where its windows go, who is told. */
interface Job {
  id: number;
  cache: WindowCache;
  keys: Map<number, string>;
  missing: number[];
  marking: Float32Array;
  cb: GenerateOptions;
  /** The motion of the leading windows cached so far, and how many they are. */
  partial: () => { clip: MotionClip; count: number };
}

/** The motion of the leading windows the cache holds, with the face and idle life on top. */
function assemblePartial(
  recording: Recording,
  cache: WindowCache,
  starts: number[],
  keys: Map<number, string>,
  marking: Float32Array,
  meta: ModelMeta,
): { clip: MotionClip; count: number } {
  const { windows, count } = cache.leading(starts, keys);
  const covered = Math.min(recording.frames, (count - 1) * meta.io.inferenceHop + WINDOW);
  const clip = assembleMotion(windows, count, covered, meta);
  clip.life = recording.lifeFor(clip, marking); // the face and idle life on top
  clip.marking = marking.subarray(0, clip.frames * PEOPLE); // a partial clip's frames only
  return { clip, count };
}

/** Caches a batch of windows from the Worker. */
function storeWindows(job: Job, m: Extract<FromInference, { type: 'windows' }>): void {
  m.starts.forEach((s, i) => {
    // views into the transferred batch, not copies
    job.cache.put(s, job.keys.get(s)!, m.data.subarray(i * WINDOW * MOTION_DIM, (i + 1) * WINDOW * MOTION_DIM));
  });
}

/** Calls `stop` once `signal` aborts (a generation's `done` then rejects with an AbortError). */
function onAbort(signal: AbortSignal | undefined, stop: () => void): void {
  signal?.addEventListener('abort', stop, { once: true });
}

const abortError = () => new DOMException('Generation cancelled', 'AbortError');

export class WorkerClient implements WindowRunner {
  private loaded: ModelMeta | null = null;
  private threadCount = 0;
  private readonly inference = new InferencePool();
  private readonly features: Worker[];
  private nextId = 1;
  private nextRecording = 1;
  private readonly idle = new IdleWatch();
  private idleWarm: Promise<void> | null = null;
  private disposed = false;
  /** The feature requests in flight, by id, per feature Worker (several calls may overlap). */
  private readonly featureRequests: Map<number, FeatureRequest>[];

  constructor() {
    // Features are computed by one Worker per core (up to 2), each on its share of the frames.
    const n = Math.max(1, Math.min(2, globalThis.navigator?.hardwareConcurrency ?? 1));
    this.features = Array.from(
      { length: n },
      () => new Worker(new URL('../features/features.worker.ts', import.meta.url), { type: 'module' }),
    );
    this.featureRequests = this.features.map((w) => {
      const pending = new Map<number, FeatureRequest>();
      w.onmessage = (e: MessageEvent<FromFeatures>) => pending.get(e.data.id)?.(e.data);
      w.onerror = (e: ErrorEvent) => {
        const message = `The feature Worker failed (${e.message || 'no reason given'}). Reload the page and try again.`;
        for (const request of [...pending.values()]) request({ type: 'error', id: -1, message });
      };
      return pending;
    });
  }

  /**
   * Load a model (URL stem without extension, e.g. 'models/s2m-small') into every inference Worker; `threads` is then
   * the generator threads of all of them together (one per Worker, src/inference/pool.ts).
   */
  async load(stem: string, baseUrl: string): Promise<ModelMeta> {
    const abs = (p: string) => new URL(p, baseUrl).href;
    const { meta, threads } = await this.inference.load({
      modelUrl: abs(`${stem}.onnx`),
      metaUrl: abs(`${stem}.json`),
      wasmPaths: abs('ort/'),
    });
    this.loaded = meta;
    this.threadCount = threads;
    return meta;
  }

  /** The loaded model's metadata, or null before load(). */
  get meta(): ModelMeta | null {
    return this.loaded;
  }

  /** The generator threads of every inference Worker together (one per Worker). */
  get threads(): number {
    return this.threadCount;
  }

  get isDisposed(): boolean {
    return this.disposed;
  }

  /** Settles once every inference Worker has the model (load resolves with the first; the others follow it). */
  allWorkersLoaded(): Promise<void> {
    return this.inference.allLoaded;
  }

  /**
   * Start the feature Workers and let their code get compiled on a second of tone, so that the user's first
   * recording is featurised at full speed (the page calls it while the model loads).
   */
  async warmUp(): Promise<void> {
    const sr = featureConfig.sampleRate;
    await this.extractFeatures(
      Float32Array.from({ length: sr }, (_, i) => 0.1 * Math.sin((2 * Math.PI * 150 * i) / sr)),
    );
  }

  /**
   * Once the client has had no feature or generation work for a second (counted from this call, so that the page's
   * next step gets its turn first): the feature Workers on 30 s of speech-like sound (src/features/warm-signal.ts),
   * in three pieces with a quiet second before each, so that a recording opened meanwhile waits for one piece at
   * most (~20 ms a Worker). V8 has then optimised every path of the feature code before the user's recording;
   * without it a Worker's first ~800 frames of real speech run 2–7× slower than the rest (a second of tone compiles
   * the code but reaches few paths). The page calls it once the model has loaded. Resolves when done (or failed, or
   * the client disposed: it is only a warm-up).
   */
  warmUpWhenIdle(): Promise<void> {
    this.idle.touch();
    this.idleWarm ??= (async () => {
      const sr = featureConfig.sampleRate;
      const x = speechLikeSignal(30, sr);
      for (let s = 0; s < 30; s += 10) {
        await this.idle.quiet(1000);
        if (this.disposed) return;
        await this.extractFeatures(x.subarray(s * sr, (s + 10) * sr));
      }
    })().catch(() => {});
    return this.idleWarm;
  }

  /** Make `samples` (mono, 16 kHz) ready to generate motion for: its features, computed in the Workers. */
  async prepare(samples: Float32Array, opts: PrepareOptions = {}): Promise<Recording> {
    if (this.disposed) throw disposedError('S2MClient.prepare');
    opts.signal?.throwIfAborted();
    const features =
      savedFor(opts.saved, samples) ?? (await this.extractFeatures(samples, opts.onProgress, undefined, opts.signal));
    return new Recording(this, this.nextRecording++, features, samples.length / featureConfig.sampleRate);
  }

  /**
   * The features of a recording (mono, 16 kHz), computed in the Workers after scaling it to the level the model
   * was trained at (contracts/speech-level.json); `gainDb` is the scaling applied. `useGainDb`: scale by this
   * instead (one person's track of a conversation takes the conversation's gain: a track that is mostly silence
   * would otherwise be lifted by its room noise).
   */
  extractFeatures(
    samples: Float32Array,
    onProgress?: (done: number, total: number) => void,
    useGainDb?: number,
    /** Aborting rejects with an AbortError at once; the Workers' answers are dropped. */
    signal?: AbortSignal,
  ): Promise<{ frames: number; data: Float32Array; ms: number; gainDb: number }> {
    const work = this.idle.track(this.extractInWorkers(samples, onProgress, useGainDb));
    if (!signal) return work;
    return new Promise((resolve, reject) => {
      if (signal.aborted) return reject(signal.reason);
      onAbort(signal, () => reject(signal.reason));
      work.then(resolve, reject);
    });
  }

  private async extractInWorkers(
    samples: Float32Array,
    onProgress?: (done: number, total: number) => void,
    useGainDb?: number,
  ): Promise<{ frames: number; data: Float32Array; ms: number; gainDb: number }> {
    const t0 = performance.now();
    if (this.disposed) throw disposedError('S2MClient.prepare');
    if (samples.length === 0)
      throw new Error('The audio is empty (0 samples). Choose a recording that has sound in it.');
    const gain = useGainDb ?? recordingGainDb(samples);
    const frames = frameCount(samples.length, featureConfig.sampleRate);
    const per = Math.ceil(frames / this.features.length);
    const done = new Array(this.features.length).fill(0);
    const parts = await Promise.all(
      this.features.map((w, i) => {
        const k0 = i * per;
        const k1 = Math.min(frames, k0 + per);
        const id = this.nextId++;
        const [a, b] = sampleRange(samples.length, k0, k1);
        const pending = this.featureRequests[i];
        return new Promise<Float32Array>((resolve, reject) => {
          pending.set(id, (m) => {
            if (m.type === 'progress') {
              done[i] = m.done;
              onProgress?.(
                done.reduce((x, y) => x + y, 0),
                frames,
              );
              return;
            }
            pending.delete(id);
            if (m.type === 'features') resolve(m.data);
            else reject(new Error(m.message));
          });
          // Shared audio (decodeAudio's, on a cross-origin isolated page) is read in place; else each Worker gets
          // its own range, transferred.
          const shared = typeof SharedArrayBuffer !== 'undefined' && samples.buffer instanceof SharedArrayBuffer;
          const range = shared ? samples.subarray(a, b) : samples.slice(a, b);
          const msg: ToFeatures = {
            type: 'extract',
            id,
            samples: range,
            gain: gainFactor(gain),
            offset: a,
            total: samples.length,
            k0,
            k1,
          };
          w.postMessage(msg, shared ? [] : [range.buffer]);
        });
      }),
    );
    const data = new Float32Array(frames * SPEECH_DIM);
    let o = 0;
    for (const p of parts) {
      data.set(p, o);
      o += p.length;
    }
    return { frames, data, ms: performance.now() - t0, gainDb: gain };
  }

  /** Recording.generate's work: the windows its cache lacks, in the inference Worker, assembled as they arrive. */
  run(recording: Recording, cache: WindowCache, marking: Float32Array, cb: GenerateOptions): Generation {
    const meta = this.loaded;
    if (this.disposed) throw disposedError('Recording.generate');
    if (!meta) throw new Error('Load a model first.');
    cb.signal?.throwIfAborted();
    const id = this.nextId++;
    const { starts, missing, keys } = cache.plan(marking);
    const partial = () => assemblePartial(recording, cache, starts, keys, marking, meta);
    if (missing.length === 0) {
      const { clip } = partial();
      cb.onPartial?.(clip, starts.length, starts.length);
      return { id, marking, computed: 0, total: starts.length, done: Promise.resolve(clip), cancel: () => {} };
    }
    const done = this.idle.track(this.windowsDone({ id, cache, keys, missing, marking, cb, partial }));
    onAbort(cb.signal, () => this.cancel(id));
    this.inference.generate({
      id,
      recording: recording.id,
      frames: recording.frames,
      features: recording.features.data,
      marking,
      missing,
      take: cb.take ?? 0,
    });
    return { id, marking, computed: missing.length, total: starts.length, done, cancel: () => this.cancel(id) };
  }

  /** Resolves with the motion once the Worker has sent every missing window, showing it as it grows on the way. */
  private windowsDone(job: Job): Promise<MotionClip> {
    const { id, missing, cb } = job;
    let received = 0;
    let lastPartial = -Infinity;
    let receivedAtPartial = 0;
    return new Promise<MotionClip>((resolve, reject) => {
      const l = (m: FromInference) => {
        if (!('id' in m) || (m.id !== id && !(m.type === 'error' && m.id === DISPOSED_ID))) return;
        if (m.type === 'windows') {
          storeWindows(job, m);
          received += m.count;
          const last = received === missing.length;
          // Re-assemble for playback at most every 250 ms, once the playable part has doubled, and at the end:
          // each assembly is O(length), so a long recording costs O(length · log windows) of copies, not O(length²).
          if (last || (performance.now() - lastPartial > 250 && received >= 2 * receivedAtPartial)) {
            const { clip, count } = job.partial();
            lastPartial = performance.now();
            receivedAtPartial = received;
            if (count > 0) cb.onPartial?.(clip, received, missing.length);
            if (last) {
              this.inference.unlisten(l);
              resolve(clip);
            }
          } else cb.onProgress?.(received, missing.length);
        } else if (m.type === 'cancelled') {
          this.inference.unlisten(l);
          reject(abortError());
        } else if (m.type === 'error') {
          this.inference.unlisten(l);
          if (m.id === id) this.cancel(id); // the other Workers' shares are of no use now
          reject(new Error(m.message));
        }
      };
      this.inference.listen(l);
    });
  }

  /**
   * A port on which live mode's Worker asks for single windows (src/live/live.worker.ts): from the loaded model, or
   * from `live`, a model URL stem of its own (live mode's causal generator), loaded beside it in the same Worker.
   */
  livePort(live?: string): MessagePort {
    if (this.disposed) throw disposedError('LiveSession.start');
    const { port1, port2 } = new MessageChannel();
    const urls = live ? { modelUrl: `${live}.onnx`, metaUrl: `${live}.json` } : undefined;
    this.inference.attach(port2, urls);
    return port1;
  }

  /** End the Workers (every request in flight is answered with an error); the client is unusable afterwards. */
  dispose(): void {
    this.disposed = true;
    this.inference.dispose();
    for (const w of this.features) w.terminate();
    for (const pending of this.featureRequests)
      for (const request of [...pending.values()]) request({ type: 'error', id: -1, message: DISPOSED });
  }

  cancel(id: number): void {
    this.inference.cancel(id);
  }
}
