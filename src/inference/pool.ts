/**
 * The inference Workers: one per core (up to INFERENCE_WORKERS), each running the generator on one thread, a
 * recording's missing windows dealt out between them in runs of CHUNK (so the playable part grows from both). On 2 cores, two one-thread sessions run
 * the bundled model's windows ~1.2× faster than one two-thread session (measured: 200–230 against 245–280 ms for
 * 214 s; onnxruntime's intra-op threads split each convolution, which at these sizes costs more than it saves), and a
 * page that is not cross-origin isolated, where onnxruntime has no threads, still uses both cores.
 */
import { generatorIO } from '../contracts';
import type { ModelMeta } from '../model/meta';
import type { FromInference, ToInference } from './protocol';

/** Inference Workers at most (each holds the model and onnxruntime's WASM heap: ~30 MB). */
export const INFERENCE_WORKERS = 2;

/** Consecutive windows dealt to one Worker: half a batch, so both Workers' batches fill the leading part together. */
const CHUNK = Math.max(1, generatorIO.inferenceBatch >> 1);

/** The id of the error every job receives when the pool is disposed. */
export const DISPOSED_ID = -1;
/** What a disposed client's pending and later requests are answered with. */
export const DISPOSED = 'The client was disposed.';

type Listener = (m: FromInference) => void;

/** What one generation asks the pool for: its id, the recording and marking, the window starts it lacks. */
export interface PoolRequest {
  id: number;
  recording: number;
  frames: number;
  features: Float32Array;
  marking: Float32Array;
  missing: number[];
  take: number;
}

export class InferencePool {
  readonly workers: Worker[];
  private readonly listeners = new Set<Listener>();
  /** The recording whose features each Worker holds. */
  private readonly sent: number[];
  /** Which Workers have the model loaded. */
  private readonly ready: boolean[];
  /** Settles once every Worker has loaded the model or failed to. */
  allLoaded: Promise<void> = Promise.resolve();
  /** Loads in flight, rejected by dispose(). */
  private readonly pending = new Set<(e: Error) => void>();
  /** Counts load() calls: a Worker's ready answer counts only for the latest. */
  private loads = 0;
  private disposed = false;

  constructor(
    count = Math.max(1, Math.min(INFERENCE_WORKERS, globalThis.navigator?.hardwareConcurrency ?? 1)),
    /** Makes one Worker (tests stand in the handler itself). */
    create: () => Worker = () => new Worker(new URL('./inference.worker.ts', import.meta.url), { type: 'module' }),
  ) {
    this.workers = Array.from({ length: count }, create);
    this.sent = this.workers.map(() => 0);
    this.ready = this.workers.map(() => false);
    for (const w of this.workers)
      w.onmessage = (e: MessageEvent<FromInference>) => {
        for (const l of [...this.listeners]) l(e.data);
      };
  }

  listen(l: Listener): void {
    this.listeners.add(l);
  }

  unlisten(l: Listener): void {
    this.listeners.delete(l);
  }

  /**
   * Loads the model in the first Worker and resolves with its metadata and the threads of all Workers together; the
   * others load after it (two onnxruntime instances compiling at once delayed a first visit by ~250 ms on 2 cores)
   * and take their share of the windows once ready (`allLoaded`). A Worker that fails to load is left out.
   */
  async load(urls: {
    modelUrl: string;
    metaUrl: string;
    wasmPaths: string;
  }): Promise<{ meta: ModelMeta; threads: number }> {
    const load = ++this.loads;
    this.ready.fill(false); // until each Worker has this model
    const first = await this.loadOne(0, urls);
    if (load !== this.loads) throw new Error('Another model was loaded meanwhile.');
    this.ready[0] = true;
    this.allLoaded = Promise.all(
      this.workers.slice(1).map((_, k) =>
        this.loadOne(k + 1, urls).then(
          () => {
            if (load === this.loads) this.ready[k + 1] = true;
          },
          (e: Error) => {
            // left out: the other Workers do its share
            if (!this.disposed) console.warn(`Inference Worker ${k + 2} did not load the model (${e.message}).`);
          },
        ),
      ),
    ).then(() => {});
    return { meta: first.meta, threads: this.workers.length * first.threads };
  }

  private loadOne(i: number, urls: { modelUrl: string; metaUrl: string; wasmPaths: string }) {
    const w = this.workers[i];
    if (this.disposed) return Promise.reject(new Error(DISPOSED));
    return new Promise<{ meta: ModelMeta; threads: number }>((resolve, reject) => {
      const settle = (f: () => void) => {
        w.removeEventListener('message', l);
        this.pending.delete(fail);
        f();
      };
      const fail = (e: Error) => settle(() => reject(e));
      const l = (e: MessageEvent<FromInference>) => {
        const m = e.data;
        if (m.type === 'ready') settle(() => resolve({ meta: m.meta, threads: m.threads }));
        else if (m.type === 'error' && m.id === undefined) fail(new Error(m.message));
      };
      this.pending.add(fail);
      w.addEventListener('message', l);
      w.postMessage({ type: 'load', ...urls, numThreads: 1 } satisfies ToInference);
    });
  }

  /**
   * Sends a generation's missing windows, dealt in runs of CHUNK between the Workers that have the model (Worker 0
   * first: its first run is a single window, for an early first frame); each Worker gets the recording's features
   * once (a transferred copy).
   */
  generate(r: PoolRequest): void {
    const use = this.workers.map((_, i) => i).filter((i) => this.ready[i]);
    const shares = use.map(() => [] as number[]);
    r.missing.forEach((s, j) => {
      shares[Math.floor(j / CHUNK) % use.length].push(s);
    });
    for (let k = 0; k < use.length; k++) {
      const i = use[k];
      const starts = shares[k];
      if (starts.length === 0) continue;
      const marking = r.marking.slice();
      const msg = {
        type: 'generate',
        id: r.id,
        recording: r.recording,
        frames: r.frames,
        marking,
        starts,
        take: r.take,
        quickFirst: k === 0,
      } as const;
      if (this.sent[i] !== r.recording) {
        const features = r.features.slice();
        this.sent[i] = r.recording;
        this.workers[i].postMessage({ ...msg, features } satisfies ToInference, [features.buffer, marking.buffer]);
      } else this.workers[i].postMessage(msg satisfies ToInference, [marking.buffer]);
    }
  }

  cancel(id: number): void {
    for (const w of this.workers) w.postMessage({ type: 'cancel', id } satisfies ToInference);
  }

  /** Live mode's port, answered by Worker 0 (src/inference/handler.ts attach). */
  attach(port: MessagePort, live: { modelUrl: string; metaUrl: string } | undefined): void {
    this.workers[0].postMessage({ type: 'attach', port, live } satisfies ToInference, [port]);
  }

  /** Ends the Workers: every load in flight is rejected, every listener answered with an error (id DISPOSED_ID). */
  dispose(): void {
    this.disposed = true;
    for (const w of this.workers) w.terminate();
    for (const fail of [...this.pending]) fail(new Error(DISPOSED));
    for (const l of [...this.listeners]) l({ type: 'error', id: DISPOSED_ID, message: DISPOSED });
  }
}
