/** Benchmark hooks for scripts/bench-*.mjs (headless Chromium). */
import { extractFeatures } from '../src/features/extract';
import { Yin } from '../src/features/yin';
import { featureConfig } from '../src/contracts';
import { frameCentre, frameCount, windowAt } from '../src/features/framing';
import { mfccInto } from '../src/features/meyda-mfcc';
import { decodeAudio } from '../src/audio/decode';

async function fetchF32(url: string): Promise<Float32Array> {
  return new Float32Array(await (await fetch(url)).arrayBuffer());
}

/** Whole-file feature extraction of the audio at url: total, and the MFCC and F0 parts measured separately. */
async function features(url: string, repeats = 3) {
  const x = await fetchF32(url);
  extractFeatures(x.subarray(0, 16000 * 5)); // warm-up (JIT, meyda filterbank)
  const times: number[] = [];
  for (let r = 0; r < repeats; r++) {
    const t0 = performance.now();
    extractFeatures(x);
    times.push(performance.now() - t0);
  }
  const frames = frameCount(x.length, featureConfig.sampleRate);
  const yin = new Yin(featureConfig);
  const w1 = new Float32Array(featureConfig.f0.bufferSize);
  const w2 = new Float32Array(featureConfig.mfcc.bufferSize);
  const out = new Float32Array(40);
  let t0 = performance.now();
  for (let k = 0; k < frames; k++) yin.f0(windowAt(x, frameCentre(k, 16000), w1));
  const f0Ms = performance.now() - t0;
  t0 = performance.now();
  for (let k = 0; k < frames; k++) mfccInto(featureConfig, windowAt(x, frameCentre(k, 16000), w2), out, 0);
  const mfccMs = performance.now() - t0;
  return { seconds: x.length / 16000, frames, ms: Math.min(...times), f0Ms, mfccMs };
}

/** Decode a file as the app does and extract its features (browser tests of decoding, rates, channels). */
async function decodeAndExtract(url: string, name: string) {
  const bytes = await (await fetch(url)).arrayBuffer();
  try {
    const d = await decodeAudio(bytes, name);
    const f = extractFeatures(d.mono16k);
    return { ok: true, channels: d.buffer.numberOfChannels, sampleRate: d.buffer.sampleRate, samples16k: d.mono16k.length, frames: f.frames, features: Array.from(f.data) };
  } catch (e) {
    return { ok: false, error: (e as Error).message };
  }
}

(window as unknown as { __bench: unknown }).__bench = { features, decodeAndExtract };
