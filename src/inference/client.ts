/**
 * The package's client: `await S2MClient.create()` reads the models' manifest, loads the generator into its Workers
 * and resolves once it can generate, in the manner of onnxruntime's `InferenceSession.create`. Its Workers are the
 * internal WorkerClient's (workers.ts); the app and the element reach it through `S2MClient.workersOf`, which the
 * package does not export.
 */
import { S2MUsageError } from '../api/usage-error';
import type { ModelMeta } from '../model/meta';
import type { PrepareOptions, Recording } from './recording';
import { WorkerClient } from './workers';

export interface CreateOptions {
  /**
   * Where `ort/`, `models/` and `vad/` are (copied there by `npx s2m-net-web-assets`): a URL, relative to the page.
   * Default: the page's folder.
   */
  assets?: string | URL;
  /**
   * Which model: a name in `models/manifest.json` (`default`, `live`, `lite` or a file stem such as
   * 's2m-conv-gan-lite'), or a URL stem ending in the model's name ('https://host/m/my-model' for my-model.onnx and
   * my-model.json). Default: the manifest's `default`.
   */
  model?: string;
  /** Aborting it stops the load: `create` rejects with an AbortError and the Workers end. */
  signal?: AbortSignal;
}

/** Only create() and workersOf's wrapping may construct a client. */
const CREATE = Symbol('S2MClient.create');

/** The models' manifest (public/models/manifest.json): role → file stem. */
type Manifest = Record<string, string>;

async function readManifest(assets: URL, signal?: AbortSignal): Promise<Manifest> {
  const url = new URL('models/manifest.json', assets).href;
  const res = await fetch(url, { signal }).catch((e: Error) => {
    if (e.name === 'AbortError') throw e;
    throw new S2MUsageError('S2MClient.create', `${url} could not be fetched (${e.message})`, assetsFix);
  });
  if (!res.ok) throw new S2MUsageError('S2MClient.create', `${url} answered ${res.status}`, assetsFix);
  const manifest = (await res.json().catch(() => null)) as Manifest | null;
  if (!manifest || typeof manifest.default !== 'string')
    throw new S2MUsageError('S2MClient.create', `${url} is not the models' manifest (no "default")`, assetsFix);
  return manifest;
}

const assetsFix =
  'Copy the assets beside the page with `npx s2m-net-web-assets public/`, or pass create({ assets }) the URL of the folder that holds models/, ort/ and vad/.';

/** The URL stem of `model` (a manifest role, a stem in models/, or a URL stem), given the manifest. */
function modelStem(model: string | undefined, assets: URL, manifest: Manifest | null): URL {
  if (model?.includes('/')) return new URL(model, globalThis.document?.baseURI ?? assets);
  const name = manifest?.[model ?? 'default'] ?? model;
  if (!name) throw new S2MUsageError('S2MClient.create', 'no model was named and the manifest names none', assetsFix);
  const known = new Set(Object.values(manifest ?? {}));
  if (manifest && !known.has(name))
    throw new S2MUsageError(
      'S2MClient.create',
      `the manifest has no model ${JSON.stringify(model)}`,
      `Name one of ${[...Object.keys(manifest), ...known].map((k) => JSON.stringify(k)).join(', ')}, or pass a URL stem.`,
    );
  return new URL(`models/${name}`, assets);
}

export class S2MClient {
  readonly #workers: WorkerClient;
  readonly #model: ModelMeta;

  /** Use `await S2MClient.create()`: a client exists only with its model loaded. */
  private constructor(key: symbol, workers: WorkerClient, model: ModelMeta) {
    if (key !== CREATE)
      throw new S2MUsageError('new S2MClient()', 'a client is made by a factory', 'Use await S2MClient.create().');
    this.#workers = workers;
    this.#model = model;
  }

  /**
   * Start the Workers and load the model into them; resolves once it can generate. Rejects with an S2MUsageError
   * naming the file and the fix when the manifest or the model is missing, with a ModelMetaError when the model's
   * metadata or file is bad, and with an AbortError when `signal` aborts.
   */
  static async create(opts: CreateOptions = {}): Promise<S2MClient> {
    opts.signal?.throwIfAborted();
    const assets = new URL(String(opts.assets ?? './'), globalThis.document?.baseURI ?? globalThis.location?.href);
    const manifest = opts.model?.includes('/') ? null : await readManifest(assets, opts.signal);
    const stem = modelStem(opts.model, assets, manifest);
    const workers = new WorkerClient();
    const stop = () => workers.dispose();
    opts.signal?.addEventListener('abort', stop, { once: true });
    try {
      const model = await workers.load(stem.href, assets.href);
      opts.signal?.throwIfAborted();
      void workers.warmUpWhenIdle(); // the feature Workers at full speed by the first long recording
      return new S2MClient(CREATE, workers, model);
    } catch (e) {
      workers.dispose();
      throw opts.signal?.aborted ? opts.signal.reason : e;
    } finally {
      opts.signal?.removeEventListener('abort', stop);
    }
  }

  /** The loaded model's metadata (validated): its name, variant, training data and scores. */
  get model(): ModelMeta {
    return this.#model;
  }

  /** The generator threads of all the inference Workers together (one per Worker, up to 2). */
  get threads(): number {
    return this.#workers.threads;
  }

  /** True once dispose() has ended the Workers. */
  get disposed(): boolean {
    return this.#workers.isDisposed;
  }

  /**
   * Make `audio` (mono, 16 kHz: `decodeAudio(...).mono16k`) ready to generate motion for: its speech features,
   * computed in the Workers. Keep the Recording: generate on it as often as the marking changes.
   */
  prepare(audio: Float32Array, opts: PrepareOptions = {}): Promise<Recording> {
    if (!(audio instanceof Float32Array))
      return Promise.reject(
        new S2MUsageError(
          'S2MClient.prepare',
          `the audio is ${audio === null ? 'null' : typeof audio}, not a Float32Array`,
          'Pass the mono 16 kHz samples: (await decodeAudio(bytes, name)).mono16k.',
        ),
      );
    return this.#workers.prepare(audio, { onProgress: opts.onProgress, signal: opts.signal });
  }

  /** End the Workers (generations in flight reject); the client cannot be used afterwards. */
  dispose(): void {
    this.#workers.dispose();
  }

  /** @internal The Workers behind a client (live mode borrows its inference Worker). */
  static workersOf(client: S2MClient): WorkerClient {
    return client.#workers;
  }

  /** @internal A client over Workers that already hold `model` (the element's shared clients). */
  static wrap(workers: WorkerClient, model: ModelMeta): S2MClient {
    return new S2MClient(CREATE, workers, model);
  }
}
