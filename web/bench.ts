/** Benchmark hooks for scripts/bench-*.mjs (headless Chromium). */

import { decodeAudio } from '../src/audio/decode';
import { featureConfig } from '../src/contracts';
import { extractFeatures } from '../src/features/extract';
import { frameCentre, frameCount, windowAt } from '../src/features/framing';
import { mfccInto } from '../src/features/meyda-mfcc';
import { Mfcc } from '../src/features/mfcc';
import { Yin, YinReference } from '../src/features/yin';

async function fetchF32(url: string): Promise<Float32Array> {
  return new Float32Array(await (await fetch(url)).arrayBuffer());
}

/** One client (its feature Workers) for every features() call. */
let client: import('../src/inference/workers').WorkerClient | undefined;

/**
 * Whole-file feature extraction of the audio at url: total, and the F0 and
 * MFCC parts measured separately, for the fast paths the app uses (Yin, Mfcc)
 * and for the references they are tested against (YinReference, meyda).
 */
async function features(url: string, repeats = 3) {
  const x = await fetchF32(url);
  extractFeatures(x.subarray(0, 16000 * 5)); // warm-up (JIT)
  const times: number[] = [];
  for (let r = 0; r < repeats; r++) {
    const t0 = performance.now();
    extractFeatures(x);
    times.push(performance.now() - t0);
  }
  const frames = frameCount(x.length, featureConfig.sampleRate);
  const w1 = new Float32Array(featureConfig.f0.bufferSize);
  const w2 = new Float32Array(featureConfig.mfcc.bufferSize);
  const out = new Float32Array(40);
  const best = (run: () => void, n: number) => {
    let b = Number.POSITIVE_INFINITY;
    for (let r = 0; r < n; r++) {
      const t0 = performance.now();
      run();
      b = Math.min(b, performance.now() - t0);
    }
    return b;
  };
  const yin = new Yin(featureConfig);
  const f0Ms = best(() => {
    for (let k = 0; k < frames; k++) yin.f0(windowAt(x, frameCentre(k, 16000), w1));
  }, repeats);
  const mfcc = new Mfcc(featureConfig);
  const mfccMs = best(() => {
    for (let k = 0; k < frames; k++) mfcc.compute(windowAt(x, frameCentre(k, 16000), w2), out, 0);
  }, repeats);
  const yinRef = new YinReference(featureConfig);
  const f0RefMs = best(() => {
    for (let k = 0; k < frames; k++) yinRef.f0(windowAt(x, frameCentre(k, 16000), w1));
  }, 1);
  const meydaMs = best(() => {
    for (let k = 0; k < frames; k++) mfccInto(featureConfig, windowAt(x, frameCentre(k, 16000), w2), out, 0);
  }, 1);
  // As the app runs it: the frames split over the feature Workers (≤ 2), audio transferred to each.
  const { WorkerClient } = await import('../src/inference/workers');
  client ??= new WorkerClient();
  const c = client;
  await c.extractFeatures(x.slice(0, 16000 * 5)); // warm-up (Worker start, JIT)
  const workersMs = [];
  for (let r = 0; r < repeats; r++) workersMs.push((await c.extractFeatures(x.slice())).ms);
  return {
    seconds: x.length / 16000,
    frames,
    ms: Math.min(...times),
    workersMs: Math.min(...workersMs),
    workers: navigator.hardwareConcurrency >= 2 ? 2 : 1,
    f0Ms,
    mfccMs,
    f0RefMs,
    meydaMs,
    yinFallbacks: yin.fallbacks / repeats,
  };
}

/** Decode a file as the app does and extract its features (browser tests of decoding, rates, channels). */
async function decodeAndExtract(url: string, name: string) {
  const bytes = await (await fetch(url)).arrayBuffer();
  try {
    const d = await decodeAudio(bytes, name);
    const f = extractFeatures(d.mono16k);
    return {
      ok: true,
      channels: d.channels,
      sampleRate: d.sourceRate,
      samples16k: d.mono16k.length,
      frames: f.frames,
      features: Array.from(f.data),
    };
  } catch (e) {
    return { ok: false, error: (e as Error).message };
  }
}

/** decodeAudio (WAVs in pieces) against one whole-file decodeAudioData of the same bytes: length and max |Δ|. */
async function piecesVsWhole(url: string) {
  const bytes = await (await fetch(url)).arrayBuffer();
  const d = await decodeAudio(bytes, 'pieces.wav', { piecesOverSeconds: 0 }); // in pieces whatever the length
  const whole = await new OfflineAudioContext(1, 1, featureConfig.sampleRate).decodeAudioData(bytes.slice(0));
  const c = whole.numberOfChannels;
  const ref = new Float32Array(whole.length);
  for (let ch = 0; ch < c; ch++) {
    const x = whole.getChannelData(ch);
    for (let i = 0; i < x.length; i++) ref[i] += x[i];
  }
  if (c > 1) for (let i = 0; i < ref.length; i++) ref[i] /= c;
  let maxAbs = 0;
  for (let i = 0; i < Math.min(ref.length, d.mono16k.length); i++)
    maxAbs = Math.max(maxAbs, Math.abs(ref[i] - d.mono16k[i]));
  return { pieces: d.mono16k.length, whole: ref.length, maxAbs, shared: d.mono16k.buffer instanceof SharedArrayBuffer };
}

/** decodeAudio on a WAV it reads directly (16 kHz PCM) against the browser's decoder on the same bytes. */
async function directVsDecoder(url: string) {
  const bytes = await (await fetch(url)).arrayBuffer();
  const t0 = performance.now();
  const direct = await decodeAudio(bytes, 'direct.wav');
  const t1 = performance.now();
  const viaDecoder = await decodeAudio(bytes, 'decoder.wav', { viaDecoder: true, piecesOverSeconds: Infinity });
  const t2 = performance.now();
  let maxAbs = 0;
  for (let i = 0; i < Math.min(direct.mono16k.length, viaDecoder.mono16k.length); i++)
    maxAbs = Math.max(maxAbs, Math.abs(direct.mono16k[i] - viaDecoder.mono16k[i]));
  return {
    direct: direct.mono16k.length,
    decoder: viaDecoder.mono16k.length,
    channels: [direct.channels, viaDecoder.channels],
    via: [direct.via, viaDecoder.via],
    peaks: [direct.peak, viaDecoder.peak],
    maxAbs,
    directMs: t1 - t0,
    decoderMs: t2 - t1,
  };
}

(window as unknown as { __bench: unknown }).__bench = { features, decodeAndExtract, piecesVsWhole, directVsDecoder };

/** The whole pipeline as the app runs it (Workers), stage by stage, for the audio at url. */
async function pipeline(audioUrl: string, modelStem: string) {
  const { WorkerClient } = await import('../src/inference/workers');
  const client = new WorkerClient();
  const meta = await client.load(modelStem, document.baseURI);
  await client.warmUp(); // as the page does while the model loads
  await client.allWorkersLoaded(); // the second inference Worker loads after the first, before a user's recording
  await client.warmUpWhenIdle(); // as the page does once the model has loaded, before a user's recording
  const mark = (stage: string) => console.info(`bench-stage ${stage}`); // scripts/bench.mjs times memory by these
  mark('loaded');
  await new Promise((r) => setTimeout(r, 500)); // the bench reads the page's idle memory now (untimed)
  const bytes = await (await fetch(audioUrl)).arrayBuffer();
  mark('fetched');
  const t0 = performance.now();
  const audio = await decodeAudio(bytes, 'bench.wav');
  const t1 = performance.now();
  mark('decoded');
  const recording = await client.prepare(audio.mono16k);
  const t2 = performance.now();
  mark('features');
  const segs = [];
  for (let s = 0, w = 0; s < audio.duration; s += 5, w = (w + 1) % 3)
    segs.push({ start: s, end: Math.min(audio.duration, s + 4.7), who: w });
  let first = 0;
  const job = recording.generate(segs, { onPartial: () => (first ||= performance.now()) });
  const clip = await job.done;
  const t3 = performance.now();
  mark('generated');
  // once more with every window cached: one whole assembly (Algorithm 1, Savitzky–Golay) and the face life
  const p0 = performance.now();
  await recording.generate(segs).done;
  const postMs = performance.now() - p0;
  let memory: number | null = null;
  const m = performance as unknown as { measureUserAgentSpecificMemory?: () => Promise<{ bytes: number }> };
  if (m.measureUserAgentSpecificMemory) {
    memory = await Promise.race([
      m.measureUserAgentSpecificMemory().then((r) => r.bytes),
      new Promise<null>((r) => setTimeout(() => r(null), 30000)),
    ]);
  }
  return {
    seconds: audio.duration,
    frames: clip.frames,
    windows: job.total,
    threads: client.threads,
    decodeMs: t1 - t0,
    featuresMs: t2 - t1,
    inferenceMs: t3 - t2 - postMs,
    postMs,
    firstPlayableMs: first - t2,
    totalMs: t3 - t0,
    memoryBytes: memory,
    model: meta.name,
  };
}

(window as unknown as { __bench: Record<string, unknown> }).__bench.pipeline = pipeline;

/**
 * Would overlapping the stages help? One recording's features and another marking's inference of it, each alone
 * and then both at once (the features of the next block while the last one's windows run, as a streamed pipeline
 * would run them). On 2 cores the features (2 Workers) and the inference (2 Workers) each use both cores already.
 */
async function overlap(audioUrl: string, modelStem: string) {
  const { WorkerClient } = await import('../src/inference/workers');
  const client = new WorkerClient();
  await client.load(modelStem, document.baseURI);
  await client.warmUp();
  await client.allWorkersLoaded();
  const audio = await decodeAudio(await (await fetch(audioUrl)).arrayBuffer(), 'bench.wav');
  // two markings with no window in common, so that the second generation computes every window again
  const turns = (shift: number) => {
    const segs = [];
    for (let s = shift, w = 0; s < audio.duration; s += 5, w = (w + 1) % 3)
      segs.push({ start: s, end: Math.min(audio.duration, s + 4.7), who: w });
    return segs;
  };
  const recording = await client.prepare(audio.mono16k);
  await recording.generate(turns(2)).done; // the generator warm too (client.warmUp warms the feature Workers)
  let t = performance.now();
  await client.extractFeatures(audio.mono16k.slice());
  const featuresMs = performance.now() - t;
  t = performance.now();
  await recording.generate(turns(0)).done;
  const inferenceMs = performance.now() - t;
  t = performance.now();
  await Promise.all([recording.generate(turns(1)).done, client.extractFeatures(audio.mono16k.slice())]);
  const togetherMs = performance.now() - t;
  client.dispose();
  return { featuresMs, inferenceMs, togetherMs };
}
(window as unknown as { __bench: Record<string, unknown> }).__bench.overlap = overlap;
