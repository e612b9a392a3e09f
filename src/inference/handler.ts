/**
 * The inference Worker's logic, independent of the Worker global so that tests
 * drive it directly: load a model + metadata, warm up, then turn normalised
 * features + marking into generator windows, streamed to the page batch by
 * batch (the first batch is a single window, so motion is playable early).
 */
import { generatorIO, MOTION_DIM, PEOPLE, SPEECH_DIM, WINDOW } from '../contracts';
import { checkModelFile, type ModelMeta, validateMeta } from '../model/meta';
import { createGeneratorSession, type GeneratorSession } from './ort';
import type { FromInference, LiveWindowReply, LiveWindowRequest, ToInference } from './protocol';
import { planWindows, sliceWindow } from './windows';

export type Post = (msg: FromInference, transfer?: Transferable[]) => void;
export type Fetcher = (
  url: string,
) => Promise<{ ok: boolean; status: number; arrayBuffer(): Promise<ArrayBuffer>; text(): Promise<string> }>;

/** Windows per run after the first (one window, for an early first frame): contracts/generator-io.json says why. */
const BATCH = generatorIO.inferenceBatch;

/** Raw features [frames × 33] → z-scores with the model's training statistics, in place. */
function normaliseInPlace(x: Float32Array, m: ModelMeta): Float32Array {
  const { mean, std } = m.featureStats;
  for (let i = 0; i < x.length; i++) x[i] = (x[i] - mean[i % SPEECH_DIM]) / std[i % SPEECH_DIM];
  return x;
}

export function createInferenceHandler(post: Post, fetcher: Fetcher) {
  let session: GeneratorSession | null = null;
  let meta: ModelMeta | null = null;
  const cancelled = new Set<number>();
  /** The current recording's normalised features (one recording at a time: memory stays bounded). */
  let held: { recording: number | undefined; frames: number; norm: Float32Array } | null = null;
  /** One generator run at a time: live windows take turns with a recording's batches. */
  let turn: Promise<unknown> = Promise.resolve();
  const run = (speech: Float32Array, marking: Float32Array, b: number): Promise<Float32Array> => {
    const s = session;
    if (!s) return Promise.reject(new Error('The model is not loaded yet.'));
    const r = turn.then(() => s.run(speech, marking, b));
    turn = r.catch(() => undefined);
    return r;
  };

  /** Live mode: one window of raw features, normalised here, run between a recording's batches. */
  async function liveWindow(m: LiveWindowRequest): Promise<Float32Array> {
    if (!meta) throw new Error('The model is not loaded yet.');
    return (await run(normaliseInPlace(m.speech, meta), m.marking, 1)).slice(0, WINDOW * MOTION_DIM);
  }

  function attach(port: MessagePort): void {
    port.onmessage = async (e: MessageEvent<LiveWindowRequest>) => {
      try {
        const motion = await liveWindow(e.data);
        port.postMessage({ id: e.data.id, motion } satisfies LiveWindowReply, [motion.buffer]);
      } catch (err) {
        port.postMessage({ id: e.data.id, error: (err as Error).message ?? String(err) } satisfies LiveWindowReply);
      }
    };
  }

  function normalised(msg: Extract<ToInference, { type: 'generate' }>, m: ModelMeta): Float32Array {
    if (msg.features) {
      const norm = normaliseInPlace(msg.features, m); // transferred to this Worker: no copy
      held = { recording: msg.recording, frames: msg.frames, norm };
      return norm;
    }
    if (!held || held.recording !== msg.recording || held.frames !== msg.frames)
      throw new Error('The speech features of this recording were not sent to the inference Worker; generate again.');
    return held.norm;
  }

  async function load(msg: Extract<ToInference, { type: 'load' }>): Promise<void> {
    const metaRes = await fetcher(msg.metaUrl);
    if (!metaRes.ok)
      throw new Error(
        `The model metadata ${msg.metaUrl} is missing (HTTP ${metaRes.status}). Every .onnx needs its .json beside it; re-export with \`python -m s2m.model.export\`.`,
      );
    let raw: unknown;
    const text = await metaRes.text();
    if (/^\s*</.test(text))
      throw new Error(
        `The model metadata ${msg.metaUrl} is missing: the server answered with an HTML page (as servers that answer every path with their index page do). Check the model attribute or put <name>.json and <name>.onnx there.`,
      );
    try {
      raw = JSON.parse(text);
    } catch {
      throw new Error(
        `The model metadata ${msg.metaUrl} is not valid JSON; re-export with \`python -m s2m.model.export\`.`,
      );
    }
    meta = validateMeta(raw, msg.metaUrl);
    const res = await fetcher(msg.modelUrl);
    if (!res.ok)
      throw new Error(
        `The ${meta.variant} model ${msg.modelUrl} is missing (HTTP ${res.status}); its metadata is there. Put the .onnx beside its .json.`,
      );
    const bytes = new Uint8Array(await res.arrayBuffer());
    await checkModelFile(meta, bytes, msg.modelUrl);
    session = await createGeneratorSession(bytes, {
      numThreads: msg.numThreads,
      wasmPaths: msg.wasmPaths,
    });
    const t0 = performance.now();
    await session.run(new Float32Array(WINDOW * SPEECH_DIM), new Float32Array(WINDOW * PEOPLE), 1);
    post({ type: 'ready', meta, threads: session.threads, warmupMs: performance.now() - t0 });
  }

  async function generate(msg: Extract<ToInference, { type: 'generate' }>): Promise<void> {
    if (!session || !meta) throw new Error('The model is not loaded yet.');
    const t0 = performance.now();
    const norm = normalised(msg, meta);
    // All windows, or only those the page asks for (the rest are cached there).
    const starts = msg.starts ?? planWindows(msg.frames, WINDOW, meta.io.inferenceHop);
    let w = 0;
    while (w < starts.length) {
      if (cancelled.delete(msg.id)) {
        post({ type: 'cancelled', id: msg.id });
        return;
      }
      const b = Math.min(w === 0 ? 1 : BATCH, starts.length - w);
      const speech = new Float32Array(b * WINDOW * SPEECH_DIM);
      const marking = new Float32Array(b * WINDOW * PEOPLE);
      for (let i = 0; i < b; i++) {
        sliceWindow(norm, msg.frames, SPEECH_DIM, starts[w + i], WINDOW, speech, i * WINDOW * SPEECH_DIM);
        sliceWindow(msg.marking, msg.frames, PEOPLE, starts[w + i], WINDOW, marking, i * WINDOW * PEOPLE);
      }
      const out = (await run(speech, marking, b)).slice(0, b * WINDOW * MOTION_DIM);
      post(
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
    post({ type: 'done', id: msg.id, ms: performance.now() - t0, windows: starts.length });
  }

  return async function handle(msg: ToInference): Promise<void> {
    try {
      if (msg.type === 'load') await load(msg);
      else if (msg.type === 'generate') await generate(msg);
      else if (msg.type === 'cancel') cancelled.add(msg.id);
      else if (msg.type === 'attach') attach(msg.port);
    } catch (e) {
      post({ type: 'error', id: 'id' in msg ? msg.id : undefined, message: (e as Error).message ?? String(e) });
    }
  };
}
