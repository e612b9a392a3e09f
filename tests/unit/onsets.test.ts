/**
 * Live turn onsets on real Silero probabilities (onnxruntime-web in Node, as in the browser): how soon a turn is
 * marked after its speech starts, with the energy onsets (src/live/marker.ts) and without them (the VAD alone),
 * and how many false turns a minute of non-speech noise (clicks, typing, breaths, coughs, knocks over room noise)
 * leaves. Deterministic: fixed audio, fixed seeds, the latency counted in audio time, not wall time.
 */
import { readFileSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import { createVadSession, type VadSession } from '../../src/inference/ort';
import { CONFIRM_SECONDS, LiveMarker } from '../../src/live/marker';
import { StreamResampler } from '../../src/live/resample';
import { readWav } from './wav';

const SR = 16000;
const FRAME = 512;
let vad: VadSession;

beforeAll(async () => {
  vad = await createVadSession(new Uint8Array(readFileSync('public/vad/silero_vad_v5.onnx')), { numThreads: 1 });
});

/** A seeded uniform PRNG (mulberry32). */
function rng(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = Math.imul(a ^ (a >>> 15), 1 | a);
    t = (t + Math.imul(t ^ (t >>> 7), 61 | t)) ^ t;
    return ((t ^ (t >>> 14)) >>> 0) / 2 ** 32;
  };
}

function roomNoise(n: number, rms: number, seed: number): Float32Array {
  const r = rng(seed);
  const out = new Float32Array(n);
  let lp = 0;
  for (let i = 0; i < n; i++) {
    lp = 0.7 * lp + 0.3 * (r() * 2 - 1); // a little low-passed, like a room
    out[i] = lp * rms * 2.2;
  }
  return out;
}

function load16k(path: string): Float32Array {
  const { samples, sampleRate } = readWav(path);
  if (sampleRate === SR) return samples;
  const rs = new StreamResampler(sampleRate, SR);
  return rs.push(samples);
}

function rms(x: Float32Array, a: number, b: number): number {
  let s = 0;
  for (let i = a; i < b; i++) s += x[i] * x[i];
  return Math.sqrt(s / Math.max(1, b - a));
}

/** Utterances at the given levels (dBFS at their loud blocks), each after `gap` s of room noise; their onsets (s). */
function speechStream(clips: Float32Array[], gap: number) {
  const parts: Float32Array[] = [];
  const onsets: number[] = [];
  let t = 0;
  for (const c of clips) {
    t += gap;
    parts.push(new Float32Array(Math.round(gap * SR)));
    const blocks = Array.from({ length: Math.floor(c.length / FRAME) }, (_, b) => rms(c, b * FRAME, (b + 1) * FRAME));
    const loud = [...blocks].sort((x, y) => x - y)[Math.floor(0.95 * (blocks.length - 1))];
    const first = blocks.findIndex((v) => v >= 0.1 * loud); // the first block within 20 dB of the loud ones
    let s = first * FRAME;
    while (s < c.length && Math.abs(c[s]) < 0.1 * loud) s++;
    onsets.push(t + s / SR);
    parts.push(c);
    t += c.length / SR;
  }
  parts.push(new Float32Array(Math.round(gap * SR)));
  const n = parts.reduce((k, p) => k + p.length, 0);
  const x = roomNoise(n, 10 ** (-62 / 20), 7);
  let o = 0;
  for (const p of parts) {
    for (let i = 0; i < p.length; i++) x[o + i] += p[i];
    o += p.length;
  }
  return { x, onsets };
}

const scaled = (x: Float32Array, db: number) => {
  const blocks = Array.from({ length: Math.floor(x.length / FRAME) }, (_, b) => rms(x, b * FRAME, (b + 1) * FRAME));
  const loud = [...blocks].sort((a, b) => a - b)[Math.floor(0.95 * (blocks.length - 1))];
  const g = 10 ** (db / 20) / loud;
  return x.map((v) => v * g);
};

/** Each VAD frame through a marker; per frame the marking's state. */
async function mark(x: Float32Array, energyOnsets: boolean) {
  const probs = await vad.probabilities(x);
  const m = new LiveMarker({}, energyOnsets);
  const speakingAt: number[] = []; // per VAD frame: is the turn containing this time marked yet (0/1)
  for (let i = 0; i < probs.length; i++) {
    m.push(probs[i], rms(x, i * FRAME, Math.min(x.length, (i + 1) * FRAME)));
    speakingAt.push(m.isSpeaking ? 1 : 0);
  }
  return { m, speakingAt, probs };
}

/** Seconds from each onset until the marker is speaking, counted at the end of the VAD frame that made it so. */
function latencies(speakingAt: number[], onsets: number[]): number[] {
  return onsets.map((t) => {
    const i0 = Math.floor((t * SR) / FRAME);
    const k = speakingAt.findIndex((v, i) => i >= i0 && v === 1);
    return k < 0 ? Number.POSITIVE_INFINITY : ((k + 1) * FRAME) / SR - t;
  });
}

function noiseMinute(seed: number): Float32Array {
  const n = 60 * SR;
  const x = roomNoise(n, 10 ** (-62 / 20), seed);
  const r = rng(seed + 1);
  const burst = (at: number, len: number, amp: number, decay: number, lowpass: number) => {
    let lp = 0;
    for (let i = 0; i < len && at + i < n; i++) {
      lp = lowpass * lp + (1 - lowpass) * (r() * 2 - 1);
      x[at + i] += amp * lp * Math.exp(-i / decay);
    }
  };
  let t = 1.0;
  let kind = 0;
  while (t < 58) {
    const at = Math.round(t * SR);
    switch (kind++ % 5) {
      case 0: // a mouse click
        burst(at, 200, 0.4, 30, 0);
        break;
      case 1: // typing: 12 keys
        for (let k = 0; k < 12; k++) burst(at + Math.round((k * 0.12 + r() * 0.04) * SR), 400, 0.15, 60, 0.2);
        break;
      case 2: // a breath: 0.6 s of soft, raised-cosine noise
        for (let i = 0; i < 0.6 * SR; i++)
          x[at + i] += 0.02 * (r() * 2 - 1) * Math.sin((Math.PI * i) / (0.6 * SR)) ** 2;
        break;
      case 3: // a cough: a loud, low-passed burst with a fast attack
        burst(at, Math.round(0.25 * SR), 0.35, 0.08 * SR, 0.85);
        break;
      default: // three knocks on a desk
        for (let k = 0; k < 3; k++) burst(at + Math.round(k * 0.18 * SR), 800, 0.3, 150, 0.95);
    }
    t += 1.8 + r() * 1.5;
  }
  return x;
}

const pct = (v: number[], q: number) => [...v].sort((a, b) => a - b)[Math.floor(q * (v.length - 1))];

describe('live onsets on Silero', () => {
  it('mark a turn sooner from the energy than from the VAD alone, on real and synthesised speech at three levels', async () => {
    const clips = [
      load16k('assets/realspeech/ljspeech_LJ050-0131.wav'),
      load16k('tests/vectors/features/espeak_male.wav'),
      load16k('tests/vectors/features/espeak_female.wav'),
    ];
    const levelled = [-16, -28, -40].flatMap((db) => clips.map((c) => scaled(c, db)));
    const { x, onsets } = speechStream(levelled, 1.5);
    const withEnergy = latencies((await mark(x, true)).speakingAt, onsets);
    const vadOnly = latencies((await mark(x, false)).speakingAt, onsets);
    const fmt = (v: number[]) => `p50 ${(1000 * pct(v, 0.5)).toFixed(0)} / p95 ${(1000 * pct(v, 0.95)).toFixed(0)} ms`;
    console.log(`onset → marked (n ${onsets.length}): energy + VAD ${fmt(withEnergy)}; VAD alone ${fmt(vadOnly)}`);
    expect(withEnergy.every(Number.isFinite)).toBe(true);
    expect(pct(withEnergy, 0.95)).toBeLessThanOrEqual(0.1); // within ~3 VAD frames of the onset
    expect(pct(withEnergy, 0.95)).toBeLessThan(pct(vadOnly, 0.95));
  });

  it('hear a turn after earlier turns and seconds of silence as a fresh stream hears it (the VAD re-armed)', async () => {
    // the sample's P2 turn onset (its first second) three times, 6 s of silence between: without the re-arm
    // (contracts/vad-io.json) the third's first 8 frames scored at most 0.09–0.19 where a fresh stream reaches 0.49
    const { samples } = readWav('tests/vectors/vad/p2-onset.wav');
    const clip = samples.subarray(0, Math.floor(samples.length / FRAME) * FRAME);
    const gap = new Float32Array(Math.round((6 * SR) / FRAME) * FRAME);
    const x = new Float32Array(3 * clip.length + 2 * gap.length);
    for (let k = 0; k < 3; k++) x.set(clip, k * (clip.length + gap.length));
    const n = clip.length / FRAME;
    const again = (await vad.probabilities(x)).slice(-n);
    const fresh = await vad.probabilities(clip);
    const first = (p: Float32Array) => Math.max(...p.slice(0, 8));
    console.log(
      `third onset's first 8 frames: peak p ${first(again).toFixed(2)}, a fresh stream's ${first(fresh).toFixed(2)}`,
    );
    expect(first(fresh)).toBeGreaterThan(0.4);
    for (let i = 0; i < n; i++) expect(Math.abs(again[i] - fresh[i])).toBeLessThan(0.15);
  });

  it('leave at most one false turn in a minute of clicks, typing, breaths, coughs and knocks', async () => {
    const rows: string[] = [];
    const falseTurns: number[] = [];
    const retracted: number[] = [];
    for (const seed of [11, 12]) {
      const x = noiseMinute(seed);
      for (const energy of [true, false]) {
        const { m } = await mark(x, energy);
        let turns = 0;
        let marked = 0;
        for (let k = 0; k < m.frames; k++) {
          if (m.at(k) === 1 && (k === 0 || m.at(k - 1) === 0)) turns++;
          marked += m.at(k);
        }
        rows.push(
          `seed ${seed} ${energy ? 'energy + VAD' : 'VAD alone'}: ${turns} false turns, ${m.retracted} retracted, ${(marked / 30).toFixed(1)} s marked`,
        );
        if (energy) {
          falseTurns.push(turns);
          retracted.push(m.retracted);
        }
      }
    }
    console.log(rows.join('\n'));
    for (const t of falseTurns) expect(t).toBeLessThanOrEqual(1);
    // tentative turns (each a brief twitch before its retraction): 6 and 3 a minute with ONSET_MIN_P 0.1 and the
    // re-armed VAD, 1 and 1 with 0.2
    for (const r of retracted) expect(r).toBeLessThanOrEqual(2);
    expect(CONFIRM_SECONDS).toBeLessThanOrEqual(0.5);
  });
});
