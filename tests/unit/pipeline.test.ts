/**
 * The whole TypeScript generation pipeline (level → features → onnxruntime-web →
 * Algorithm 1 → Savitzky–Golay → denormalise) equals the Python reference
 * (python -m s2m.shared.generate, onnxruntime) on the committed case in
 * tests/vectors/pipeline, within 1e-4 of each channel's range.
 */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { MOTION_DIM, PEOPLE } from '../../src/contracts';
import { extractFeatures } from '../../src/features/extract';
import { atTargetLevel } from '../../src/features/level';
import { createInferenceHandler } from '../../src/inference/handler';
import type { FromInference } from '../../src/inference/protocol';
import { validateMeta } from '../../src/model/meta';
import { rasterizeMarking } from '../../src/motion/marking';
import { assembleMotion } from '../../src/post/assemble';
import { TOLERANCES } from './tolerances';
import { readWav } from './wav';

const DIR = 'tests/vectors/pipeline';

describe('TypeScript pipeline equals the Python reference', () => {
  it('on the committed case', async () => {
    const c = JSON.parse(readFileSync(`${DIR}/case.json`, 'utf8')) as {
      model: string;
      frames: number;
      segments: [number, number, number][];
    };
    const { samples } = readWav(`${DIR}/audio.wav`);
    const feats = extractFeatures(atTargetLevel(samples).samples);
    expect(feats.frames).toBe(c.frames);
    const labels = readFileSync(`${DIR}/labels.txt`, 'utf8')
      .trim()
      .split('\n')
      .map((l) => l.split('\t'));
    const segs = labels.map(([a, b, w]) => ({ start: Number(a), end: Number(b), who: Number(w.slice(1)) - 1 }));
    const marking = rasterizeMarking(segs, feats.frames);
    const stem = `public/models/${c.model}`;
    const meta = validateMeta(JSON.parse(readFileSync(`${stem}.json`, 'utf8')));
    const msgs: FromInference[] = [];
    const fetcher = async (url: string) => {
      const b = readFileSync(url);
      return {
        ok: true,
        status: 200,
        arrayBuffer: async () => b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength) as ArrayBuffer,
        text: async () => b.toString('utf8'),
      };
    };
    const handle = createInferenceHandler((m) => msgs.push(m), fetcher);
    await handle({ type: 'load', modelUrl: `${stem}.onnx`, metaUrl: `${stem}.json`, numThreads: 1 });
    await handle({ type: 'generate', id: 1, features: feats.data, frames: feats.frames, marking });
    const wins = msgs.filter((m): m is Extract<FromInference, { type: 'windows' }> => m.type === 'windows');
    const n = wins.reduce((k, w) => k + w.count, 0);
    const all = new Float32Array(n * 120 * MOTION_DIM);
    let o = 0;
    for (const w of wins) {
      all.set(w.data, o);
      o += w.data.length;
    }
    const clip = assembleMotion(all, n, feats.frames, meta);
    const b = readFileSync(`${DIR}/expected.f32`);
    const want = new Float32Array(b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength));
    expect(clip.data.length).toBe(want.length);
    let worst = 0;
    for (let i = 0; i < want.length; i++) {
      const ch = i % MOTION_DIM;
      const range = meta.motionRange.max[ch] - meta.motionRange.min[ch];
      worst = Math.max(worst, Math.abs(clip.data[i] - want[i]) / range);
    }
    console.log(
      `pipeline: ${clip.frames} frames × ${PEOPLE} interlocutors; max |TS − Python| / range = ${worst.toExponential(2)}`,
    );
    expect(worst).toBeLessThanOrEqual(TOLERANCES.pipeline.rangeFraction);
  });
});
