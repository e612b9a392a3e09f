/**
 * WorkerClient.extractFeatures against fake feature Workers that answer when the
 * test says so: overlapping calls each get their own answer (request ids), in
 * whatever order the Workers reply.
 */
import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import { SPEECH_DIM } from '../../src/contracts';
import type { FromFeatures, ToFeatures } from '../../src/features/protocol';
import { WorkerClient } from '../../src/inference/workers';

/** A Worker stand-in: records what it is sent; `reply` delivers a message as the real Worker would. */
class FakeWorker {
  static all: FakeWorker[] = [];
  onmessage: ((e: MessageEvent) => void) | null = null;
  onerror: ((e: ErrorEvent) => void) | null = null;
  readonly received: ToFeatures[] = [];
  readonly url: string;
  constructor(url: URL | string) {
    this.url = String(url);
    FakeWorker.all.push(this);
  }
  postMessage(m: ToFeatures): void {
    this.received.push(m);
  }
  reply(m: FromFeatures): void {
    this.onmessage?.({ data: m } as MessageEvent);
  }
  terminate(): void {}
}

const realWorker = globalThis.Worker;
const realNavigator = Object.getOwnPropertyDescriptor(globalThis, 'navigator');

beforeEach(() => {
  FakeWorker.all = [];
  (globalThis as { Worker: unknown }).Worker = FakeWorker;
  // one feature Worker, so that both calls go to the same one
  Object.defineProperty(globalThis, 'navigator', { value: { hardwareConcurrency: 1 }, configurable: true });
});
afterEach(() => {
  (globalThis as { Worker: unknown }).Worker = realWorker;
  if (realNavigator) Object.defineProperty(globalThis, 'navigator', realNavigator);
});

/** Answer an extract request with features whose every value is `fill`. */
function answer(w: FakeWorker, req: ToFeatures, fill: number): void {
  const frames = req.k1 - req.k0;
  w.reply({ type: 'progress', id: req.id, done: frames, total: frames });
  const data = new Float32Array(frames * SPEECH_DIM).fill(fill);
  w.reply({ type: 'features', id: req.id, frames, dim: SPEECH_DIM, data, ms: 1 });
}

const within = <T>(p: Promise<T>, ms: number): Promise<T> =>
  Promise.race([p, new Promise<T>((_, reject) => setTimeout(() => reject(new Error(`no answer in ${ms} ms`)), ms))]);

describe('WorkerClient.extractFeatures', () => {
  it('two overlapping calls each resolve with their own features, answered in reverse order', async () => {
    const client = new WorkerClient();
    const w = FakeWorker.all.find((x) => x.url.includes('features'));
    if (!w) throw new Error('no feature Worker was created');
    const progress: number[][] = [];
    const first = client.extractFeatures(new Float32Array(16000), (d, t) => progress.push([1, d, t]));
    const second = client.extractFeatures(new Float32Array(8000), (d, t) => progress.push([2, d, t]));
    expect(w.received).toHaveLength(2);
    const [r1, r2] = w.received;
    expect(r1.id).not.toBe(r2.id);
    answer(w, r2, 2);
    answer(w, r1, 1);
    const [a, b] = await within(Promise.all([first, second]), 1000);
    expect(a.frames).toBe(31);
    expect(b.frames).toBe(16);
    expect(a.data.every((v) => v === 1)).toBe(true);
    expect(b.data.every((v) => v === 2)).toBe(true);
    expect(progress).toEqual([
      [2, 16, 16],
      [1, 31, 31],
    ]);
  });

  it('an error rejects only its own call', async () => {
    const client = new WorkerClient();
    const w = FakeWorker.all.find((x) => x.url.includes('features'));
    if (!w) throw new Error('no feature Worker was created');
    const first = client.extractFeatures(new Float32Array(16000));
    const second = client.extractFeatures(new Float32Array(16000));
    const [r1, r2] = w.received;
    w.reply({ type: 'error', id: r1.id, message: 'broken slice' });
    answer(w, r2, 3);
    await expect(within(first, 1000)).rejects.toThrow('broken slice');
    expect((await within(second, 1000)).data[0]).toBe(3);
  });

  it('a Worker that fails to run rejects what it was asked', async () => {
    const client = new WorkerClient();
    const w = FakeWorker.all.find((x) => x.url.includes('features'));
    if (!w) throw new Error('no feature Worker was created');
    const call = client.extractFeatures(new Float32Array(16000));
    w.onerror?.({ message: 'SyntaxError: unexpected token' } as ErrorEvent);
    await expect(within(call, 1000)).rejects.toThrow(/feature Worker failed.*unexpected token/);
  });
});

describe('WorkerClient.warmUpWhenIdle', () => {
  afterEach(() => vi.useRealTimers());

  const featureWorker = () => {
    const w = FakeWorker.all.find((x) => x.url.includes('features'));
    if (!w) throw new Error('no feature Worker was created');
    return w;
  };

  it('waits until the client has had no work for a second, then runs the feature Workers on 30 s in three pieces', async () => {
    vi.useFakeTimers({ toFake: ['setTimeout', 'performance'] });
    const client = new WorkerClient();
    const w = featureWorker();
    const users = client.extractFeatures(new Float32Array(16000 * 5)); // the sample's features, still running
    let warmed = false;
    const warm = client.warmUpWhenIdle().then(() => (warmed = true));
    await vi.advanceTimersByTimeAsync(5000);
    expect(w.received).toHaveLength(1); // nothing else while the user's work runs
    answer(w, w.received[0], 1);
    await users;
    await vi.advanceTimersByTimeAsync(900);
    expect(w.received).toHaveLength(1); // not within a second of it
    for (let piece = 0; piece < 3; piece++) {
      await vi.advanceTimersByTimeAsync(1100);
      expect(w.received).toHaveLength(2 + piece);
      const req = w.received[1 + piece];
      expect(req.samples.length).toBe(16000 * 10);
      expect(warmed).toBe(false);
      answer(w, req, 0);
    }
    await warm;
    expect(warmed).toBe(true);
    await client.warmUpWhenIdle(); // once per client
    await vi.advanceTimersByTimeAsync(5000);
    expect(w.received).toHaveLength(4);
  });

  it("counts its quiet second from the call: the page's next step (a generation) goes first", async () => {
    vi.useFakeTimers({ toFake: ['setTimeout', 'performance'] });
    const client = new WorkerClient();
    const w = featureWorker();
    await vi.advanceTimersByTimeAsync(5000); // the model loading, untracked
    void client.warmUpWhenIdle();
    await vi.advanceTimersByTimeAsync(500);
    const users = client.extractFeatures(new Float32Array(16000)); // within the second after the call
    await vi.advanceTimersByTimeAsync(3000);
    expect(w.received).toHaveLength(1);
    answer(w, w.received[0], 1);
    await users;
    await vi.advanceTimersByTimeAsync(1100);
    expect(w.received).toHaveLength(2); // the warm-up's first piece, after the user's work
  });

  it('a warm-up that fails, or whose client is disposed, resolves all the same (it is only a warm-up)', async () => {
    vi.useFakeTimers({ toFake: ['setTimeout', 'performance'] });
    const client = new WorkerClient();
    const w = featureWorker();
    const warm = client.warmUpWhenIdle();
    await vi.advanceTimersByTimeAsync(1100);
    expect(w.received).toHaveLength(1);
    w.reply({ type: 'error', id: w.received[0].id, message: 'out of memory' });
    await expect(warm).resolves.toBeUndefined();

    const other = new WorkerClient();
    const w2 = FakeWorker.all.filter((x) => x.url.includes('features')).at(-1)!;
    const warm2 = other.warmUpWhenIdle();
    other.dispose();
    await vi.advanceTimersByTimeAsync(2000);
    await expect(warm2).resolves.toBeUndefined();
    expect(w2.received).toHaveLength(0); // nothing sent to a disposed client's Workers
    await expect(other.extractFeatures(new Float32Array(16000))).rejects.toThrow(/disposed/);
  });
});
