/**
 * Live mode end to end in Node: the committed pipeline case's three turns as three participant streams, Silero
 * VAD and the bundled generator (onnxruntime-web), through LiveEngine as the live Worker runs it. The listeners must
 * turn to each new speaker about as soon as the offline pipeline does; with one slow join time constant for every
 * channel they took 1.8–5 s (src/live/join.ts says why).
 */
import { readFileSync } from 'node:fs';
import { expect, it } from 'vitest';
import { MOTION_DIM, PEOPLE, WINDOW } from '../../src/contracts';
import { normaliseInPlace } from '../../src/inference/handler';
import { createGeneratorSession, createVadSession } from '../../src/inference/ort';
import { LiveEngine, type LiveFrames } from '../../src/live/engine';
import { liveLookahead, validateMeta } from '../../src/model/meta';
import { lookedAt } from '../../src/motion/gaze';
import { bundledModel } from './bundled';
import { readWav } from './wav';

const DIR = 'tests/vectors/pipeline';

it('listeners look at each new speaker within 850 ms of the turn, in live mode (the causal generator)', async () => {
  const stem = `public/models/${bundledModel('live').name}`; // live mode's causal generator
  const meta = validateMeta(JSON.parse(readFileSync(`${stem}.json`, 'utf8')));
  const gen = await createGeneratorSession(new Uint8Array(readFileSync(`${stem}.onnx`)), { numThreads: 1 });
  const vad = await createVadSession(new Uint8Array(readFileSync('public/vad/silero_vad_v5.onnx')), { numThreads: 1 });
  const { samples: mix } = readWav(`${DIR}/audio.wav`);
  const turns = readFileSync(`${DIR}/labels.txt`, 'utf8')
    .trim()
    .split('\n')
    .map((l) => l.split('\t'))
    .map(([a, b, w]) => ({ start: Number(a), end: Number(b), who: Number(w.slice(1)) - 1 }));
  // each participant's stream: the mix during their own turns, silence otherwise (their microphone)
  const tracks = [0, 1, 2].map((p) => {
    const t = new Float32Array(mix.length);
    for (const s of turns.filter((x) => x.who === p))
      t.set(mix.subarray(s.start * 16000, s.end * 16000), s.start * 16000);
    return t;
  });
  const streams = [0, 1, 2].map(() => vad.stream());
  const got: LiveFrames[] = [];
  const engine = new LiveEngine(
    {
      vad: (who, f) => streams[who].step(f),
      generate: async (s, m) => (await gen.run(normaliseInPlace(s, meta), m, 1)).slice(0, WINDOW * MOTION_DIM),
    },
    {
      streams: 3,
      tick: 2,
      lookahead: liveLookahead(meta),
      motionMin: meta.motionRange.min,
      motionMax: meta.motionRange.max,
    },
    (f) => got.push(f),
    (e) => {
      throw e;
    },
  );
  for (let i = 0; i < mix.length; i += 160) {
    engine.push(tracks.map((t) => t.slice(i, i + 160)));
    await (engine as unknown as { pumping: Promise<void> | null }).pumping; // each block heard before the next
  }
  await new Promise((r) => setTimeout(r, 200));
  const frames = got.reduce((k, f) => Math.max(k, f.first + f.count), 0);
  const pose = new Float32Array(frames * MOTION_DIM);
  for (const f of got) pose.set(f.motion, f.first * MOTION_DIM);
  const looks = (k: number, who: number) =>
    [0, 1, 2]
      .filter((q) => q !== who)
      .every((q) => lookedAt(pose.subarray(k * MOTION_DIM, (k + 1) * MOTION_DIM), q) === who);
  const latencies = turns.slice(1).map(({ start, who }) => {
    const k0 = Math.round(start * 30);
    const k = Array.from({ length: 90 }, (_, j) => k0 + j).find((f) => f < frames && looks(f, who));
    return k === undefined ? Number.POSITIVE_INFINITY : ((k - k0) * 1000) / 30;
  });
  console.log(`live: both listeners look at the new speaker after ${latencies.map((x) => x.toFixed(0)).join(', ')} ms`);
  expect(latencies.length).toBe(2);
  // the non-causal offline generator, shown at its windows' edge, took 900 and 967 ms here
  for (const ms of latencies) expect(ms).toBeLessThan(850);
  expect(PEOPLE).toBe(3);
}, 120_000);
