import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { MOTION_DIM, PEOPLE, SPEECH_DIM, WINDOW } from '../../src/contracts';
import { createInferenceHandler } from '../../src/inference/handler';
import type { FromInference, LiveWindowReply } from '../../src/inference/protocol';
import { bundledModel } from './bundled';
import { fileFetcher } from './file-fetcher';

function harness() {
  const msgs: FromInference[] = [];
  const handle = createInferenceHandler((m) => {
    msgs.push(m);
  }, fileFetcher);
  return { msgs, handle };
}

describe('inference Worker protocol with the bundled model (onnxruntime-web WASM in Node)', () => {
  it('loads, warms up, streams every window, and finishes', async () => {
    const { onnx, json } = bundledModel();
    const { msgs, handle } = harness();
    await handle({ type: 'load', modelUrl: onnx, metaUrl: json, numThreads: 1 });
    const ready = msgs.find((m) => m.type === 'ready');
    expect(ready, JSON.stringify(msgs)).toBeTruthy();
    const frames = 390; // exactly 4 windows: starts 0, 90, 180, 270 (270 + 120 = 390)
    const features = new Float32Array(frames * SPEECH_DIM).map((_, i) => Math.sin(i * 0.01));
    const marking = new Float32Array(frames * PEOPLE);
    for (let k = 0; k < frames; k++) marking[k * PEOPLE + (k < 200 ? 0 : 2)] = 1;
    await handle({ type: 'generate', id: 1, features, frames, marking });
    const wins = msgs.filter((m): m is Extract<FromInference, { type: 'windows' }> => m.type === 'windows');
    expect(wins[0].count).toBe(1); // first window alone: playable early
    expect(wins.reduce((n, w) => n + w.count, 0)).toBe(4);
    for (const w of wins) {
      expect(w.data.length).toBe(w.count * WINDOW * MOTION_DIM);
      for (const v of w.data) expect(v >= 0 && v <= 1).toBe(true);
    }
    expect(msgs.at(-1)?.type).toBe('done');
  });

  it("takes a recording's features once: a later generation sends the marking only and gets the same motion", async () => {
    const { onnx, json } = bundledModel();
    const { msgs, handle } = harness();
    await handle({ type: 'load', modelUrl: onnx, metaUrl: json, numThreads: 1 });
    const frames = 390;
    const raw = new Float32Array(frames * SPEECH_DIM).map((_, i) => Math.sin(i * 0.01));
    const marking = new Float32Array(frames * PEOPLE);
    for (let k = 0; k < frames; k++) marking[k * PEOPLE + (k < 200 ? 0 : 2)] = 1;
    const motion = (id: number) =>
      msgs
        .filter((m): m is Extract<FromInference, { type: 'windows' }> => m.type === 'windows' && m.id === id)
        .flatMap((w) => Array.from(w.data));
    await handle({ type: 'generate', id: 1, recording: 7, features: raw.slice(), frames, marking });
    await handle({ type: 'generate', id: 2, recording: 7, frames, marking }); // no features: reused
    expect(motion(2)).toEqual(motion(1));
    expect(motion(2).length).toBe(4 * WINDOW * MOTION_DIM);
    // another recording's number without its features is refused with a message, not a guess
    await handle({ type: 'generate', id: 3, recording: 8, frames, marking });
    expect(msgs.at(-1)).toMatchObject({ type: 'error', id: 3 });
    expect((msgs.at(-1) as { message: string }).message).toMatch(/features of this recording were not sent/);
  });

  it("answers live mode's port with the loaded model or a live generator of its own, metadata first", async () => {
    const offline = bundledModel();
    const live = bundledModel('live');
    const { msgs, handle } = harness();
    await handle({ type: 'load', modelUrl: offline.onnx, metaUrl: offline.json, numThreads: 1 });
    const ask = async (urls?: { modelUrl: string; metaUrl: string }) => {
      const { port1, port2 } = new MessageChannel();
      const replies: LiveWindowReply[] = [];
      port1.onmessage = (e: MessageEvent<LiveWindowReply>) => replies.push(e.data);
      await handle({ type: 'attach', port: port2, live: urls });
      const speech = new Float32Array(WINDOW * SPEECH_DIM).map((_, i) => Math.sin(i * 0.01));
      port1.postMessage({ id: 7, speech, marking: new Float32Array(WINDOW * PEOPLE).fill(1) });
      for (let i = 0; i < 200 && replies.length < 2; i++) await new Promise((r) => setTimeout(r, 10));
      port1.close();
      return replies;
    };
    const own = await ask();
    expect(own[0]).toMatchObject({ id: 0, meta: { name: offline.name } });
    const causal = await ask({ modelUrl: live.onnx, metaUrl: live.json });
    expect(causal[0]).toMatchObject({ id: 0, meta: { name: live.name, sizes: { causal: true } } });
    const motion = (r: LiveWindowReply) => ('motion' in r ? r.motion : new Float32Array(0));
    for (const r of [own[1], causal[1]]) {
      expect(r.id).toBe(7);
      expect(motion(r).length).toBe(WINDOW * MOTION_DIM);
    }
    expect(motion(own[1]).some((v, i) => v !== motion(causal[1])[i])).toBe(true); // two generators, two answers
    const early = harness(); // a live port before any load: refused (the load sets up onnxruntime for the Worker)
    const { port1, port2 } = new MessageChannel();
    const first = new Promise<LiveWindowReply>((r) => {
      port1.onmessage = (e: MessageEvent<LiveWindowReply>) => r(e.data);
    });
    await early.handle({ type: 'attach', port: port2, live: { modelUrl: live.onnx, metaUrl: live.json } });
    expect(await first).toMatchObject({ id: 0, error: expect.stringContaining('Load the model first') });
    port1.close();
    const missing = await ask({ modelUrl: 'public/models/nope.onnx', metaUrl: 'public/models/nope.json' });
    expect(missing).toHaveLength(1);
    expect(missing[0]).toMatchObject({ id: 0, error: expect.stringContaining('nope.json is missing (HTTP 404)') });
    expect(msgs.filter((m) => m.type === 'error')).toEqual([]);
  });

  it('reports a missing metadata file and a truncated model clearly', async () => {
    const { onnx } = bundledModel();
    const { msgs, handle } = harness();
    await handle({ type: 'load', modelUrl: onnx, metaUrl: 'public/models/nope.json', numThreads: 1 });
    expect(msgs[0]).toMatchObject({ type: 'error' });
    expect((msgs[0] as { message: string }).message).toMatch(/metadata .* is missing/);
    const cut = join(mkdtempSync(join(tmpdir(), 's2m-')), 'cut.onnx');
    writeFileSync(cut, readFileSync(onnx).subarray(0, 100_000));
    await handle({ type: 'load', modelUrl: cut, metaUrl: bundledModel().json, numThreads: 1 });
    expect(msgs[1]).toMatchObject({ type: 'error' });
    expect((msgs[1] as { message: string }).message).toMatch(/is 100000 bytes but its metadata describes .* truncated/);
  });

  it('refuses a model file that is not the variant its metadata describes, and a missing variant file', async () => {
    const { onnx, json } = bundledModel();
    const dir = mkdtempSync(join(tmpdir(), 's2m-'));
    const other = readFileSync(onnx);
    other[other.length - 1] ^= 1; // same size, another file (an int8 file saved under the float32 name reads the same)
    writeFileSync(join(dir, 'swapped.onnx'), other);
    const meta = JSON.parse(readFileSync(json, 'utf8'));
    writeFileSync(join(dir, 'v.json'), JSON.stringify({ ...meta, variant: 'int4' }));
    const { msgs, handle } = harness();
    await handle({ type: 'load', modelUrl: join(dir, 'swapped.onnx'), metaUrl: json, numThreads: 1 });
    await handle({ type: 'load', modelUrl: onnx, metaUrl: join(dir, 'v.json'), numThreads: 1 });
    await handle({ type: 'load', modelUrl: join(dir, 'int8.onnx'), metaUrl: json, numThreads: 1 });
    const text = msgs.map((m) => (m as { message?: string }).message ?? '');
    expect(msgs.map((m) => m.type)).toEqual(['error', 'error', 'error']);
    expect(text[0]).toMatch(/is not the float32 model its metadata describes \(SHA-256 differs/);
    expect(text[1]).toMatch(/variant "int4"; this app runs float32 or int8/);
    expect(text[2]).toMatch(/The float32 model .*int8\.onnx is missing \(HTTP 404\)/);
  });

  it('refuses metadata of an unknown format or another layout', async () => {
    const { onnx, json } = bundledModel();
    const dir = mkdtempSync(join(tmpdir(), 's2m-'));
    const meta = JSON.parse(readFileSync(json, 'utf8'));
    const bad1 = join(dir, 'f.json');
    writeFileSync(bad1, JSON.stringify({ ...meta, format: 's2m-model/99' }));
    const bad2 = join(dir, 'l.json');
    writeFileSync(
      bad2,
      JSON.stringify({ ...meta, layout: { ...meta.layout, channels: [...meta.layout.channels].reverse() } }),
    );
    const { msgs, handle } = harness();
    await handle({ type: 'load', modelUrl: onnx, metaUrl: bad1, numThreads: 1 });
    await handle({ type: 'load', modelUrl: onnx, metaUrl: bad2, numThreads: 1 });
    expect((msgs[0] as { message: string }).message).toMatch(/format "s2m-model\/99"/);
    expect((msgs[1] as { message: string }).message).toMatch(/motion layout differs/);
  });
});
