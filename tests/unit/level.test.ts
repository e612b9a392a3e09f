/**
 * Speech level normalisation (src/features/level.ts) against its Python twin (s2m.shared.level, the speechLevel
 * cases of tests/vectors/contracts.json), and the live tracker against the whole-recording level.
 */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { speechLevel } from '../../src/contracts';
import { extractFeatures } from '../../src/features/extract';
import { atTargetLevel, blockLevels, gainDb, LevelTracker, levelDb } from '../../src/features/level';
import { TOLERANCES } from './tolerances';
import { readWav } from './wav';

const vec = JSON.parse(readFileSync('tests/vectors/contracts.json', 'utf8')) as {
  speechLevel: { case: string; levelDb: number | null; gainDb: number }[];
};
const TOL = TOLERANCES.contracts;
const close = (a: number, b: number) => Math.abs(a - b) <= TOL.absolute + TOL.relative * Math.abs(b);

describe('speech level', () => {
  it.each(vec.speechLevel.map((c) => [c.case, c]))('%s: the level and gain Python computed', (name, c) => {
    const { samples } = readWav(`tests/vectors/features/${name}.wav`);
    const lv = levelDb(blockLevels(samples));
    if (c.levelDb === null) expect(lv).toBeNull();
    else expect(close(lv as number, c.levelDb)).toBe(true);
    expect(close(gainDb(lv), c.gainDb)).toBe(true);
  });

  it('a recording 20 dB too quiet gets the features of the same recording at the target level', () => {
    const { samples } = readWav('tests/vectors/features/espeak_male.wav');
    const quiet = samples.map((v) => v * 10 ** (-20 / 20));
    const a = atTargetLevel(samples);
    const b = atTargetLevel(quiet);
    expect(b.gainDb - a.gainDb).toBeCloseTo(20, 4);
    const fa = extractFeatures(a.samples).data;
    const fb = extractFeatures(b.samples).data;
    const raw = extractFeatures(quiet).data;
    let dNorm = 0;
    let dRaw = 0;
    for (let i = 0; i < fa.length; i++) {
      if (i % 33 === 0) continue; // F0 is level-free except at the voicing gate
      dNorm = Math.max(dNorm, Math.abs(fa[i] - fb[i]));
      dRaw = Math.max(dRaw, Math.abs(fa[i] - raw[i]));
    }
    expect(dNorm).toBeLessThan(1e-3);
    expect(dRaw).toBeGreaterThan(10); // without the scaling the quiet copy's MFCCs are far off
  });

  it('silence, a lone sample and a recording shorter than a block are left as they are', () => {
    expect(atTargetLevel(new Float32Array(16000)).gainDb).toBe(0);
    expect(atTargetLevel(new Float32Array([0.5])).gainDb).toBe(0);
    expect(atTargetLevel(new Float32Array(speechLevel.blockSamples - 1).fill(0.001)).gainDb).toBe(0);
  });

  it('the gain stays within the contract: a whisper is lifted at most maxGainDb, a clipping file lowered at most minGainDb', () => {
    const n = 16000;
    const whisper = Float32Array.from({ length: n }, (_, i) => 1e-3 * Math.sin(i / 7));
    const loud = Float32Array.from({ length: n }, (_, i) => (i % 2 ? 1 : -1));
    expect(atTargetLevel(whisper).gainDb).toBe(speechLevel.maxGainDb);
    expect(atTargetLevel(loud).gainDb).toBeCloseTo(speechLevel.targetDb, 6); // 0 dB full scale → the target
  });

  it('live: after a long silence the first words are not lifted past the headroom', () => {
    const sr = 16000;
    const t = new LevelTracker(sr);
    let seed = 1;
    const noise = Float32Array.from({ length: 20 * sr }, () => {
      seed = (seed * 16807) % 2147483647;
      return 0.0017 * ((seed / 2147483647) * 2 - 1);
    });
    t.push(noise);
    expect(t.gain()).toBe(speechLevel.maxGainDb); // 20 s of room noise at −60 dBFS asks for the full gain
    const word = Float32Array.from({ length: 1600 }, (_, i) => 0.1 * Math.sin(i / 3)); // −23 dBFS
    const g = t.gainFor(word);
    expect(g).toBeLessThan(speechLevel.maxGainDb);
    expect(blockLevels(word.map((v) => v * 10 ** (g / 20)))[0]).toBeLessThanOrEqual(
      speechLevel.targetDb + speechLevel.live.headroomDb + 1e-6,
    );
    expect(t.gainFor(noise.subarray(0, 1600))).toBe(speechLevel.maxGainDb); // the noise itself is not capped
  });

  it('live: gain 0 until minSeconds have arrived, then the level of the history', () => {
    const sr = 16000;
    const { samples } = readWav('tests/vectors/features/espeak_male.wav');
    const quiet = samples.map((v) => v * 0.05);
    const t = new LevelTracker(sr);
    t.push(quiet.subarray(0, Math.floor(0.5 * sr)));
    expect(t.gain()).toBe(0);
    for (let i = Math.floor(0.5 * sr); i < quiet.length; i += 160) t.push(quiet.subarray(i, i + 160));
    expect(t.gain()).toBeCloseTo(atTargetLevel(quiet).gainDb, 6); // the whole file is shorter than the history
  });
});
