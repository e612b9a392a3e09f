/**
 * The package's client API against stand-in Workers that answer as the real ones do (the bundled model's own
 * metadata, windows of rest motion): create() reads the manifest and loads the named model, a clip carries its
 * marking, an AbortSignal stops a generation, and misuse gets an S2MUsageError naming the call and the fix.
 */
import { readFileSync } from 'node:fs';
import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import { S2MUsageError } from '../../src/api/usage-error';
import { MOTION_DIM, PEOPLE, SPEECH_DIM, WINDOW } from '../../src/contracts';
import type { ToFeatures } from '../../src/features/protocol';
import { S2MClient } from '../../src/inference/client';
import type { ToInference } from '../../src/inference/protocol';
import { checkClip } from '../../src/motion/clip';

const MANIFEST = { default: 's2m-conv-gan', live: 's2m-conv-gan-live', lite: 's2m-conv-gan-lite' };
const META = JSON.parse(readFileSync(new URL('../../public/models/s2m-conv-gan.json', import.meta.url), 'utf8'));
const ASSETS = 'http://example.test/app/';

/** A feature or inference Worker stand-in that answers every request at once, as the real one would. */
class FakeWorker {
  static all: FakeWorker[] = [];
  onmessage: ((e: MessageEvent) => void) | null = null;
  onerror: ((e: ErrorEvent) => void) | null = null;
  readonly received: (ToFeatures | ToInference)[] = [];
  readonly listeners = new Set<(e: MessageEvent) => void>();
  terminated = false;
  /** Inference Workers hold generations back while set (a test cancels one in flight). */
  static hold = false;
  readonly url: string;
  constructor(url: URL | string) {
    this.url = String(url);
    FakeWorker.all.push(this);
  }
  addEventListener(_: string, l: (e: MessageEvent) => void): void {
    this.listeners.add(l);
  }
  removeEventListener(_: string, l: (e: MessageEvent) => void): void {
    this.listeners.delete(l);
  }
  private reply(data: unknown): void {
    queueMicrotask(() => {
      for (const l of [...this.listeners]) l({ data } as MessageEvent);
      this.onmessage?.({ data } as MessageEvent);
    });
  }
  postMessage(m: ToFeatures | ToInference): void {
    this.received.push(m);
    if (m.type === 'extract') {
      const frames = m.k1 - m.k0;
      this.reply({ type: 'features', id: m.id, frames, dim: SPEECH_DIM, data: new Float32Array(frames * SPEECH_DIM) });
    } else if (m.type === 'load') this.reply({ type: 'ready', meta: META, threads: 1, warmupMs: 1 });
    else if (m.type === 'generate' && !FakeWorker.hold) {
      const starts = m.starts ?? [];
      for (const s of starts) {
        // one window a message, as a Worker sends its first window alone
        const data = new Float32Array(WINDOW * MOTION_DIM).fill(0.5);
        this.reply({ type: 'windows', id: m.id, first: s, count: 1, total: starts.length, starts: [s], data });
      }
    } else if (m.type === 'cancel') this.reply({ type: 'cancelled', id: m.id });
  }
  terminate(): void {
    this.terminated = true;
  }
}

const inference = () => FakeWorker.all.filter((w) => w.url.includes('inference'));
let fetched: string[] = [];

beforeEach(() => {
  FakeWorker.all = [];
  FakeWorker.hold = false;
  fetched = [];
  vi.stubGlobal('Worker', FakeWorker);
  vi.stubGlobal('navigator', { hardwareConcurrency: 1 });
  vi.stubGlobal('fetch', async (url: string) => {
    fetched.push(url);
    return url.endsWith('models/manifest.json')
      ? new Response(JSON.stringify(MANIFEST))
      : new Response('not here', { status: 404 });
  });
});
afterEach(() => vi.unstubAllGlobals());

/** Five seconds of audio prepared on a client made with create(). */
async function prepared() {
  const client = await S2MClient.create({ assets: ASSETS });
  return { client, recording: await client.prepare(new Float32Array(5 * 16000)) };
}

describe('S2MClient.create', () => {
  it('reads the manifest under assets and loads its default model; the client says which', async () => {
    const client = await S2MClient.create({ assets: ASSETS });
    expect(fetched).toEqual([`${ASSETS}models/manifest.json`]);
    const load = inference()[0].received.find((m) => m.type === 'load') as Extract<ToInference, { type: 'load' }>;
    expect(load.modelUrl).toBe(`${ASSETS}models/s2m-conv-gan.onnx`);
    expect(load.wasmPaths).toBe(`${ASSETS}ort/`);
    expect(client.model.name).toBe(META.name);
    expect(client.threads).toBe(1);
  });

  it('takes a manifest role, a file stem or a URL stem for the model', async () => {
    await S2MClient.create({ assets: ASSETS, model: 'lite' });
    await S2MClient.create({ assets: ASSETS, model: 's2m-conv-gan-live' });
    await S2MClient.create({ assets: ASSETS, model: 'https://models.test/m/mine' });
    const urls = inference().map((w) => (w.received[0] as { modelUrl: string }).modelUrl);
    expect(urls).toEqual([
      `${ASSETS}models/s2m-conv-gan-lite.onnx`,
      `${ASSETS}models/s2m-conv-gan-live.onnx`,
      'https://models.test/m/mine.onnx',
    ]);
  });

  it('a model the manifest lacks is refused by name, listing the ones it has; no Workers are left running', async () => {
    const e = await S2MClient.create({ assets: ASSETS, model: 'nope' }).catch((x) => x);
    expect(e).toBeInstanceOf(S2MUsageError);
    expect(e.call).toBe('S2MClient.create');
    expect(e.message).toMatch(/no model "nope".*"lite"/);
    expect(FakeWorker.all.every((w) => w.terminated)).toBe(true);
  });

  it('missing assets name the manifest URL and the assets command', async () => {
    vi.stubGlobal('fetch', async () => new Response('', { status: 404 }));
    const e = await S2MClient.create({ assets: ASSETS }).catch((x) => x);
    expect(e).toBeInstanceOf(S2MUsageError);
    expect(e.message).toContain(`${ASSETS}models/manifest.json answered 404`);
    expect(e.message).toContain('npx s2m-net-web-assets');
  });

  it('an aborted signal rejects with an AbortError', async () => {
    const a = new AbortController();
    a.abort();
    await expect(S2MClient.create({ assets: ASSETS, signal: a.signal })).rejects.toMatchObject({ name: 'AbortError' });
  });

  it('new S2MClient() is refused: a client exists only with its model loaded', () => {
    expect(() => Reflect.construct(S2MClient, [])).toThrow(S2MUsageError);
    expect(() => Reflect.construct(S2MClient, [])).toThrow(/new S2MClient\(\).*S2MClient\.create/);
  });
});

describe('Recording.generate', () => {
  it('gives a clip that carries the marking it follows, partial clips included', async () => {
    const { recording } = await prepared();
    const partials: number[][] = [];
    const job = recording.generate([{ start: 1, end: 3, who: 1 }], {
      onPartial: (clip, done, total) => {
        checkClip(clip); // a partial clip's marking covers its own frames, as the stage requires
        partials.push([clip.frames, done, total]);
      },
    });
    const clip = await job.done;
    expect(clip.frames).toBe(recording.frames);
    expect(clip.marking?.length).toBe(clip.frames * PEOPLE);
    expect(clip.marking?.[60 * PEOPLE + 1]).toBe(1); // frame 60 (2 s): person 2 speaks
    expect(clip.marking?.[60 * PEOPLE + 0]).toBe(0);
    expect(partials.length).toBeGreaterThan(1); // the first window is shown before the rest
    expect(partials[0][0]).toBeLessThan(clip.frames);
    expect(partials.at(-1)).toEqual([clip.frames, job.computed, job.computed]);
    expect(() => checkClip(clip)).not.toThrow();
  });

  it('an AbortSignal stops it: done rejects with an AbortError and the Worker is told to cancel', async () => {
    const { recording } = await prepared();
    FakeWorker.hold = true;
    const a = new AbortController();
    const job = recording.generate([{ start: 0, end: 2, who: 0 }], { signal: a.signal });
    a.abort();
    await expect(job.done).rejects.toMatchObject({ name: 'AbortError' });
    expect(inference()[0].received.some((m) => m.type === 'cancel')).toBe(true);
  });

  it('on a disposed client, prepare and generate name the call and how to go on', async () => {
    const { client, recording } = await prepared();
    client.dispose();
    expect(client.disposed).toBe(true);
    const p = await client.prepare(new Float32Array(16000)).catch((x) => x);
    expect(p).toBeInstanceOf(S2MUsageError);
    expect(p.message).toMatch(/^S2MClient\.prepare: the client was disposed.*S2MClient\.create\(\)/);
    expect(() => recording.generate([])).toThrow(/^Recording\.generate: the client was disposed/);
  });

  it('prepare refuses what is not mono 16 kHz samples, naming decodeAudio', async () => {
    const client = await S2MClient.create({ assets: ASSETS });
    const e = await client.prepare(new ArrayBuffer(8) as unknown as Float32Array).catch((x) => x);
    expect(e).toBeInstanceOf(S2MUsageError);
    expect(e.message).toMatch(/not a Float32Array.*decodeAudio/);
  });
});

describe('Stage.setMotion checks the clip (checkClip)', () => {
  const clip = (frames: number, markFrames: number) => ({
    frames,
    data: new Float32Array(frames * MOTION_DIM),
    marking: new Float32Array(markFrames * PEOPLE),
  });

  it("a clip with another recording's marking is refused, naming both lengths", () => {
    expect(() => checkClip(clip(300, 150))).toThrow(/Stage\.setMotion: the clip has 300 frames but its marking 150/);
  });

  it('a clip with too little data, or no clip at all, is refused', () => {
    expect(() => checkClip({ frames: 10, data: new Float32Array(MOTION_DIM) })).toThrow(/10 frames but data for 1/);
    expect(() => checkClip({ frames: 10 } as never)).toThrow(S2MUsageError);
    expect(() => checkClip(clip(300, 300))).not.toThrow();
  });
});
