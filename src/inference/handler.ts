/**
 * The inference Worker's logic, independent of the Worker global so that tests
 * drive it directly: load a model + metadata, warm up, then turn normalised
 * features + marking into generator windows, streamed to the page batch by
 * batch (the first batch is a single window, so motion is playable early).
 */
import { generatorIO, MOTION_DIM, PEOPLE, SPEECH_DIM, WINDOW } from '../contracts';
import { checkModelFile, type ModelMeta, noiseChannels } from '../model/meta';
import { fetchMeta } from '../model/meta-fetch';
import { noiseFrames } from './noise';
import { createGeneratorSession, type GeneratorSession } from './ort';
import type { FromInference, LiveWindowReply, LiveWindowRequest, ModelUrls, ToInference } from './protocol';
import { planWindows, sliceWindow } from './windows';

export type Post = (msg: FromInference, transfer?: Transferable[]) => void;
export type Fetcher = (
  url: string,
) => Promise<{ ok: boolean; status: number; arrayBuffer(): Promise<ArrayBuffer>; text(): Promise<string> }>;

/** Windows per run after the first (one window, for an early first frame): contracts/generator-io.json says why. */
const BATCH = generatorIO.inferenceBatch;

/** Raw features [frames × 33] → z-scores with the model's training statistics, in place. */
export function normaliseInPlace(x: Float32Array, m: ModelMeta): Float32Array {
  const { mean, std } = m.featureStats;
  for (let i = 0; i < x.length; i++) x[i] = (x[i] - mean[i % SPEECH_DIM]) / std[i % SPEECH_DIM];
  return x;
}

type GenerateRequest = Extract<ToInference, { type: 'generate' }>;
type LoadRequest = Extract<ToInference, { type: 'load' }>;

/** Fetches the model's .onnx and checks it against its metadata. */
async function fetchModel(fetcher: Fetcher, meta: ModelMeta, modelUrl: string): Promise<Uint8Array> {
  const res = await fetcher(modelUrl);
  if (!res.ok)
    throw new Error(
      `The ${meta.variant} model ${modelUrl} is missing (HTTP ${res.status}); its metadata is there. Put the .onnx beside its .json.`,
    );
  const bytes = new Uint8Array(await res.arrayBuffer());
  await checkModelFile(meta, bytes, modelUrl);
  return bytes;
}

/** Runs one window of silence through a new session; returns how long it took (ms). */
async function warmUp(session: GeneratorSession): Promise<number> {
  const t0 = performance.now();
  await session.run(new Float32Array(WINDOW * SPEECH_DIM), new Float32Array(WINDOW * PEOPLE), 1, silentNoise(session));
  return performance.now() - t0;
}

/** Zero noise for a warm-up window, when the session takes noise. */
const silentNoise = (s: GeneratorSession) => (s.noise ? new Float32Array(WINDOW * s.noise) : undefined);

/**
 * Take `take`'s noise for the window whose row 0 is absolute frame `first` (a live window may start before frame 0:
 * those rows, which repeat frame 0's speech, repeat frame 0's noise too), into out from window `i` on.
 */
function windowNoise(take: number, channels: number, first: number, out: Float32Array, i: number): void {
  const before = Math.min(WINDOW, Math.max(0, -first));
  const at = i * WINDOW * channels;
  noiseFrames(take, channels, first + before, WINDOW - before, out, at + before * channels);
  for (let r = 0; r < before; r++)
    out.copyWithin(at + r * channels, at + before * channels, at + (before + 1) * channels);
}

/** The generator's inputs for `b` windows from `starts[w]` on: normalised speech and marking (and the take's noise
 * when the generator takes it), window after window. */
function batchInputs(
  norm: Float32Array,
  msg: GenerateRequest,
  starts: number[],
  w: number,
  b: number,
  channels: number,
): { speech: Float32Array; marking: Float32Array; noise?: Float32Array } {
  const speech = new Float32Array(b * WINDOW * SPEECH_DIM);
  const marking = new Float32Array(b * WINDOW * PEOPLE);
  const noise = channels ? new Float32Array(b * WINDOW * channels) : undefined;
  for (let i = 0; i < b; i++) {
    sliceWindow(norm, msg.frames, SPEECH_DIM, starts[w + i], WINDOW, speech, i * WINDOW * SPEECH_DIM);
    sliceWindow(msg.marking, msg.frames, PEOPLE, starts[w + i], WINDOW, marking, i * WINDOW * PEOPLE);
    if (noise) windowNoise(msg.take ?? 0, channels, starts[w + i], noise, i);
  }
  return { speech, marking, noise };
}

/** The Worker's state (the model, the current recording's features, cancellations) and its answer to each message. */
class InferenceHandler {
  private session: GeneratorSession | null = null;
  private meta: ModelMeta | null = null;
  private readonly cancelled = new Set<number>();
  /** The current recording's normalised features (one recording at a time: memory stays bounded). */
  private held: { recording: number | undefined; frames: number; norm: Float32Array } | null = null;
  /** One generator run at a time: live windows take turns with a recording's batches. */
  private turn: Promise<unknown> = Promise.resolve();
  /** Live generators of their own, by model URL. */
  private readonly liveModels = new Map<string, Promise<{ session: GeneratorSession; meta: ModelMeta }>>();
  private wasmPaths: string | undefined;
  /** The model's load, once asked for (live generators wait for it). */
  private loading: Promise<void> | null = null;
  private readonly post: Post;
  private readonly fetcher: Fetcher;

  constructor(post: Post, fetcher: Fetcher) {
    this.post = post;
    this.fetcher = fetcher;
  }

  /** Handles one message; any failure is posted as an error. */
  async handle(msg: ToInference): Promise<void> {
    try {
      if (msg.type === 'load') await this.load(msg);
      else if (msg.type === 'generate') await this.generate(msg);
      else if (msg.type === 'cancel') this.cancelled.add(msg.id);
      else if (msg.type === 'attach') await this.attach(msg.port, msg.live);
    } catch (e) {
      this.post({ type: 'error', id: 'id' in msg ? msg.id : undefined, message: (e as Error).message ?? String(e) });
    }
  }

  /** Runs a generator (the loaded one by default) on `b` windows once the runs before have ended. */
  private run(
    speech: Float32Array,
    marking: Float32Array,
    b: number,
    s = this.session,
    noise?: Float32Array,
  ): Promise<Float32Array> {
    if (!s) return Promise.reject(new Error('The model is not loaded yet.'));
    const r = this.turn.then(() => s.run(speech, marking, b, noise));
    this.turn = r.catch(() => undefined);
    return r;
  }

  /** Live mode's generator: its own (loaded once per URL, warmed up) or the loaded model. */
  private async liveModel(live: ModelUrls | undefined): Promise<{ session: GeneratorSession; meta: ModelMeta }> {
    // the model's load sets up onnxruntime (threads, WASM paths) for every session of this Worker: it goes first
    if (!this.loading) throw new Error('Load the model first (S2MClient.create loads it), then start live mode.');
    await this.loading.catch(() => undefined);
    if (!live) {
      if (!this.session || !this.meta) throw new Error('The model did not load, so live mode has no generator.');
      return { session: this.session, meta: this.meta };
    }
    let got = this.liveModels.get(live.modelUrl);
    if (!got) {
      got = (async () => {
        const meta = await fetchMeta(this.fetcher, live.metaUrl);
        const bytes = await fetchModel(this.fetcher, meta, live.modelUrl);
        const session = await createGeneratorSession(bytes, {
          numThreads: 1,
          wasmPaths: this.wasmPaths,
          noise: noiseChannels(meta),
        });
        try {
          // warmed in turn with a recording's batches (one generator run at a time)
          const silence = [new Float32Array(WINDOW * SPEECH_DIM), new Float32Array(WINDOW * PEOPLE)] as const;
          await this.run(...silence, 1, session, silentNoise(session));
        } catch (e) {
          await session.release().catch(() => undefined);
          throw e;
        }
        return { session, meta };
      })();
      this.liveModels.set(live.modelUrl, got);
      got.catch(() => this.liveModels.delete(live.modelUrl)); // a failed load is tried again next time
    }
    return got;
  }

  /** Answers live mode's window requests on its port: first the answering generator's metadata (id 0). */
  private async attach(port: MessagePort, live: ModelUrls | undefined): Promise<void> {
    let model: { session: GeneratorSession; meta: ModelMeta };
    try {
      model = await this.liveModel(live);
    } catch (err) {
      port.postMessage({ id: 0, error: (err as Error).message ?? String(err) } satisfies LiveWindowReply);
      return;
    }
    const { session, meta } = model;
    port.onmessage = async (e: MessageEvent<LiveWindowRequest>) => {
      try {
        const { speech, marking, first } = e.data;
        const noise = session.noise ? new Float32Array(WINDOW * session.noise) : undefined;
        if (noise) windowNoise(0, session.noise, first ?? 0, noise, 0); // live mode: take 0
        const out = await this.run(normaliseInPlace(speech, meta), marking, 1, session, noise);
        const motion = out.slice(0, WINDOW * MOTION_DIM);
        port.postMessage({ id: e.data.id, motion } satisfies LiveWindowReply, [motion.buffer]);
      } catch (err) {
        port.postMessage({ id: e.data.id, error: (err as Error).message ?? String(err) } satisfies LiveWindowReply);
      }
    };
    port.postMessage({ id: 0, meta } satisfies LiveWindowReply);
  }

  /** The recording's normalised features: those sent with the message, else those held from its last one. */
  private normalised(msg: GenerateRequest, m: ModelMeta): Float32Array {
    if (msg.features) {
      const norm = normaliseInPlace(msg.features, m); // transferred to this Worker: no copy
      this.held = { recording: msg.recording, frames: msg.frames, norm };
      return norm;
    }
    const held = this.held;
    if (!held || held.recording !== msg.recording || held.frames !== msg.frames)
      throw new Error('The speech features of this recording were not sent to the inference Worker; generate again.');
    return held.norm;
  }

  /** Loads the model and its metadata, warms it up and posts 'ready'. */
  private load(msg: LoadRequest): Promise<void> {
    this.wasmPaths = msg.wasmPaths;
    this.loading = this.loadModel(msg);
    return this.loading;
  }

  private async loadModel(msg: LoadRequest): Promise<void> {
    this.meta = await fetchMeta(this.fetcher, msg.metaUrl);
    const meta = this.meta;
    const bytes = await fetchModel(this.fetcher, meta, msg.modelUrl);
    const session = await createGeneratorSession(bytes, {
      numThreads: msg.numThreads,
      wasmPaths: msg.wasmPaths,
      noise: noiseChannels(meta),
    });
    this.session = session;
    const warmupMs = await warmUp(session);
    this.post({ type: 'ready', meta, threads: session.threads, warmupMs });
  }

  /** Runs the recording's windows batch by batch, posting each; stops early when cancelled. */
  private async generate(msg: GenerateRequest): Promise<void> {
    if (!this.session || !this.meta) throw new Error('The model is not loaded yet.');
    const t0 = performance.now();
    const norm = this.normalised(msg, this.meta);
    // All windows, or only those the page asks for (the rest are cached there).
    const starts = msg.starts ?? planWindows(msg.frames, WINDOW, this.meta.io.inferenceHop);
    let w = 0;
    while (w < starts.length) {
      if (this.cancelled.delete(msg.id)) {
        this.post({ type: 'cancelled', id: msg.id });
        return;
      }
      const b = Math.min(w === 0 && msg.quickFirst !== false ? 1 : BATCH, starts.length - w);
      const { speech, marking, noise } = batchInputs(norm, msg, starts, w, b, this.session.noise);
      const out = (await this.run(speech, marking, b, this.session, noise)).slice(0, b * WINDOW * MOTION_DIM);
      this.post(
        {
          type: 'windows',
          id: msg.id,
          first: w,
          count: b,
          total: starts.length,
          starts: starts.slice(w, w + b),
          data: out,
        },
        [out.buffer],
      );
      w += b;
      // Yield so that a 'cancel' message can be handled between batches.
      await new Promise((r) => setTimeout(r, 0));
    }
    this.post({ type: 'done', id: msg.id, ms: performance.now() - t0, windows: starts.length });
  }
}

/** The Worker's message handler: load a model, generate a recording's windows, cancel, attach a live port. */
export function createInferenceHandler(post: Post, fetcher: Fetcher): (msg: ToInference) => Promise<void> {
  const handler = new InferenceHandler(post, fetcher);
  return async function handle(msg: ToInference): Promise<void> {
    await handler.handle(msg);
  };
}
