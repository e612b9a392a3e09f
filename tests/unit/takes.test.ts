/**
 * Takes through the inference Worker with the bundled generator, which takes noise (sizes.noise): the same take gives
 * the same windows, another take other windows; its graph and metadata must agree about the noise input.
 */
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { MOTION_DIM, PEOPLE, SPEECH_DIM, WINDOW } from '../../src/contracts';
import { createInferenceHandler } from '../../src/inference/handler';
import type { FromInference } from '../../src/inference/protocol';
import { bundledModel } from './bundled';
import { fileFetcher } from './file-fetcher';

async function loaded(metaUrl = bundledModel().json) {
  const msgs: FromInference[] = [];
  const handle = createInferenceHandler((m) => void msgs.push(m), fileFetcher);
  await handle({ type: 'load', modelUrl: bundledModel().onnx, metaUrl, numThreads: 1 });
  return { msgs, handle };
}

const frames = 390;
const features = () => new Float32Array(frames * SPEECH_DIM).map((_, i) => Math.sin(i * 0.013));
const marking = new Float32Array(frames * PEOPLE).map((_, i) => (i % PEOPLE === (i < 600 ? 0 : 1) ? 1 : 0));

describe('takes in the inference Worker (bundled generator)', () => {
  it('the bundled generator takes noise; the same take gives the same windows and another take others', async () => {
    const meta = JSON.parse(readFileSync(bundledModel().json, 'utf8'));
    expect(meta.sizes.noise).toBeGreaterThan(0);
    const { msgs, handle } = await loaded();
    const motion = (id: number) =>
      msgs
        .filter((m) => m.type === 'windows' && m.id === id)
        .flatMap((m) => Array.from((m as { data: Float32Array }).data));
    await handle({ type: 'generate', id: 1, recording: 1, features: features(), frames, marking, take: 0 });
    await handle({ type: 'generate', id: 2, recording: 1, frames, marking, take: 0 });
    await handle({ type: 'generate', id: 3, recording: 1, frames, marking, take: 7 });
    await handle({ type: 'generate', id: 4, recording: 1, frames, marking }); // no take: take 0
    const first = motion(1);
    expect(first.length).toBe(4 * WINDOW * MOTION_DIM);
    expect(motion(2)).toEqual(first);
    expect(motion(4)).toEqual(first);
    const d = motion(3).reduce((s, v, i) => s + Math.abs(v - first[i]), 0) / first.length;
    expect(d).toBeGreaterThan(1e-3); // normalised units: another sample, not rounding
  });

  it('refuses a model whose metadata does not state its noise input, and metadata that states one it lacks', async () => {
    const dir = mkdtempSync(join(tmpdir(), 's2m-'));
    const meta = JSON.parse(readFileSync(bundledModel().json, 'utf8'));
    const none = join(dir, 'none.json');
    writeFileSync(none, JSON.stringify({ ...meta, sizes: { ...meta.sizes, noise: 0 } }));
    const more = join(dir, 'more.json');
    writeFileSync(more, JSON.stringify({ ...meta, sizes: { ...meta.sizes, noise: 99 } }));
    const a = await loaded(none);
    expect(a.msgs[0]).toMatchObject({ type: 'error' });
    expect((a.msgs[0] as { message: string }).message).toMatch(
      /has a noise input "noise" that its metadata does not state/,
    );
    const b = await loaded(more);
    expect((b.msgs[0] as { message: string }).message).toMatch(/sizes.noise is 99; .*an integer from 0 to 16/);
  });
});
