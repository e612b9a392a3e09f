/**
 * The app end to end as built and served: the bundled model, a trained model's gestures on the sample,
 * an upload marked and generated, partial regeneration, and bad input that neither asks nor replaces.
 */
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { CHANNELS, MOTION_DIM, PEOPLE } from '../../src/contracts';
import { app, useFreshApp } from './app-helpers';
import { dragOnLane as drag, OUT, speechLike, wavBytes } from './harness';

useFreshApp();

const state = () => app.page.evaluate(() => window.__s2m.state());

/** Mean squared frame-to-frame change of p's arm channels (upper arms, forearms, hands: 26–43) over frames [a, b). */
function armSpeed2(motion: number[][], p: number, a: number, b: number): number {
  let sum = 0;
  for (let k = a + 1; k < b; k++)
    for (let c = 26; c < CHANNELS; c++) sum += (motion[k][p * CHANNELS + c] - motion[k - 1][p * CHANNELS + c]) ** 2;
  return sum / Math.max(1, b - a - 1);
}

async function upload(name: string, bytes: Buffer): Promise<void> {
  await app.page.setInputFiles('#file', { name, mimeType: 'audio/wav', buffer: bytes });
}

const dragOnLane = (lane: number, a: number, b: number) => drag(app.page, lane, a, b);

describe('the app end to end (built, served by vite preview, headless Chromium)', () => {
  it('loads the bundled model, labelled as it is, cross-origin isolated with 2 threads', async () => {
    await app.page.waitForFunction(() => window.__s2m?.state().model !== null, null, { timeout: 60_000 });
    const s = await state();
    expect(s.isolated).toBe(true);
    expect(s.threads).toBe(2);
    const badge = await app.page.textContent('#model-badge');
    if (s.trained) {
      expect(badge).not.toMatch(/untrained/);
      const about = await app.page.textContent('#model-about');
      expect(about).toMatch(/\(float32\) — trained on the project's synthetic three-party corpus/);
      expect(badge).toMatch(/^model: .+ \(float32\)$/); // the shipped variant, stated without opening anything
      expect(about).toMatch(/held-out test: speakers' arms move [\d.]+× their listeners'/);
      await app.page.click('#about-model summary'); // behind "About the model"
      expect(await app.page.locator('#model-about').isVisible()).toBe(true);
    } else expect(badge).toMatch(/untrained model/);
  });

  it('the sample conversation: speakers gesture more than listeners (pooled, and in most turns)', async () => {
    // A trained model gestures with whoever speaks (an untrained or marking-blind generator gives ratios near 1;
    // the shipped model's pooled test-split ratio is 3.5). The sample is speech the model did not train on.
    await app.page.waitForFunction(() => window.__s2m.state().motionFrames > 0, null, { timeout: 120_000 });
    const s = await state();
    expect(s.trained).toBe(true);
    const motion = await app.page.evaluate((n) => {
      const out: number[][] = [];
      for (let k = 0; k < n; k++) out.push(window.__s2m.motionAt(k)!);
      return out;
    }, s.motionFrames);
    expect(motion[0]).toHaveLength(MOTION_DIM);
    const turns = s.segments.map((t) => [t.who, Math.ceil(t.start * 30), Math.floor(t.end * 30)] as const);
    const energy = turns.map(([, a, b]) => Array.from({ length: PEOPLE }, (_, p) => armSpeed2(motion, p, a, b)));
    const ratios = turns.map(([who], i) => energy[i][who] / Math.max(...energy[i].filter((_, p) => p !== who)));
    writeFileSync(join(OUT, 'app-speaker-arm-ratios.json'), JSON.stringify({ turns, energy, ratios }, null, 1));
    // pooled over the turns (as the evaluation reports it) and in most turns; on this sample one short P2 turn is
    // at 0.96 (its P3 listener moves as much): per-turn contrast is not met everywhere yet (docs/results).
    const speaker = energy.reduce((n, e, i) => n + e[turns[i][0]], 0);
    const listeners = energy.reduce((n, e, i) => n + (e.reduce((a, b) => a + b, 0) - e[turns[i][0]]) / (PEOPLE - 1), 0);
    expect(speaker / listeners).toBeGreaterThan(2);
    expect(ratios.filter((r) => r > 1.5).length).toBeGreaterThanOrEqual(Math.ceil(0.75 * ratios.length));
  });

  it('uploads a WAV, marks a speaker, generates, and the avatars move', async () => {
    const sr = 44100;
    const mono = speechLike(12, sr, 7);
    const right = mono.map((v) => v * 0.8);
    await upload('conversation.wav', wavBytes([mono, right], sr));
    await app.page.waitForFunction(
      () => window.__s2m.state().audio === 'conversation.wav' && window.__s2m.state().frames > 0,
      null,
      { timeout: 60_000 },
    );
    expect((await state()).frames).toBe(Math.floor((Math.round(12 * 16000) * 30) / 16000) + 1);
    await dragOnLane(0, 0.02, 0.45);
    await dragOnLane(2, 0.5, 0.95);
    expect((await state()).segments).toHaveLength(2);
    await app.page.click('#generate');
    await app.page.waitForFunction(
      () =>
        window.__s2m.state().motionFrames > 0 && /Motion ready/.test(document.getElementById('status')!.textContent!),
      null,
      { timeout: 120_000 },
    );
    expect((await state()).motionFrames).toBe((await state()).frames);
    const rotAt = (t: number) =>
      app.page.evaluate((t) => {
        const h = window.__s2m;
        h.renderAt(t);
        return [0, 1, 2].map((p) => h.boneRotations(p));
      }, t);
    const seekAndShoot = (t: number, file: string) =>
      app.page
        .evaluate(async (t) => {
          const p = document.getElementById('player') as HTMLAudioElement;
          p.currentTime = t;
          await new Promise((r) => p.addEventListener('seeked', r, { once: true }));
          await new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
        }, t)
        .then(() => app.page.screenshot({ path: join(OUT, file) }));
    const a = await rotAt(1.0);
    await seekAndShoot(1.0, 'app-t1.png');
    const b = await rotAt(8.0);
    await seekAndShoot(8.0, 'app-t8.png');
    let moved = 0;
    for (let p = 0; p < 3; p++) {
      for (let i = 0; i < a[p].length; i++) {
        const qa = a[p][i][1] as number[];
        const qb = b[p][i][1] as number[];
        if (Math.abs(qa[0] * qb[0] + qa[1] * qb[1] + qa[2] * qb[2] + qa[3] * qb[3]) < 1 - 1e-9) moved++;
      }
    }
    expect(moved).toBeGreaterThan(10);
    // Pixels differ between the two times too.
    const pix = (t: number) =>
      app.page.evaluate((t) => {
        window.__s2m.renderAt(t);
        return (document.getElementById('stage') as HTMLCanvasElement).toDataURL();
      }, t);
    expect(await pix(1.0)).not.toBe(await pix(8.0));
    // Editing the marking regenerates only the windows it touches.
    await dragOnLane(1, 0.47, 0.49);
    await app.page.click('#generate');
    await app.page.waitForFunction(
      () => /windows regenerated/.test(document.getElementById('status-details')!.textContent!),
      null,
      { timeout: 60_000 },
    );
    const status = (await app.page.textContent('#status-details'))!;
    const [, k, n] = status.match(/(\d+) of (\d+) windows regenerated/)!;
    expect(Number(k)).toBeGreaterThan(0);
    expect(Number(k)).toBeLessThan(Number(n));
    expect(app.consoleErrors).toEqual([]);
  });

  it('bad input gets a clear message and no uncaught error', async () => {
    const msg = () => app.page.textContent('#messages');
    // the user's own work is open: a bad file must neither ask to replace it nor replace it
    await dragOnLane(0, 0.9, 0.95);
    const work = await state();
    const dialogs = app.dialogs.length;
    // a WAV cut off after 1,000 bytes (an interrupted copy) is not a "silent 0.0 s recording"
    await upload('cut.wav', wavBytes([speechLike(5, 16000, 2)], 16000).subarray(0, 1000));
    await app.page.waitForFunction(() => /cut.wav" is cut off/.test(document.getElementById('messages')!.textContent!));
    expect(await msg()).toMatch(/announces 5.0 s of audio but the file holds only 0.0 s.*current project is unchanged/);
    expect(app.dialogs.length).toBe(dialogs);
    expect((await state()).audio).toBe(work.audio);
    expect((await state()).segments).toEqual(work.segments);
    await app.page.evaluate(() => window.__s2m.flushSave());
    await app.page.reload();
    await app.page.waitForFunction(() => document.body.dataset.ready === 'true', null, { timeout: 120_000 });
    expect((await state()).segments).toEqual(work.segments); // the autosave still holds the user's work
    await upload('tiny.wav', wavBytes([speechLike(0.2, 16000, 2)], 16000));
    await app.page.waitForFunction(() =>
      /tiny.wav" is only 0.20 s long/.test(document.getElementById('messages')!.textContent!),
    );
    expect(app.dialogs.length).toBe(dialogs);
    await upload('notes.wav', Buffer.from('this is not audio at all'));
    await app.page.waitForFunction(() =>
      /could not be decoded/.test(document.getElementById('messages')!.textContent!),
    );
    await upload('empty.wav', Buffer.alloc(0));
    await app.page.waitForFunction(() => /is empty/.test(document.getElementById('messages')!.textContent!));
    await upload('silence.wav', wavBytes([new Float32Array(16000 * 6)], 16000));
    await app.page.waitForFunction(() => /silent/.test(document.getElementById('messages')!.textContent!));
    await app.page.click('#generate');
    expect(await msg()).toMatch(/No speaker is marked/);
    await upload('short.wav', wavBytes([speechLike(2, 16000, 3)], 16000));
    await app.page.waitForFunction(() =>
      /shorter than one generator window/.test(document.getElementById('messages')!.textContent!),
    );
    await dragOnLane(1, 0.1, 0.8);
    await app.page.click('#generate');
    await app.page.waitForFunction(() => /Motion ready/.test(document.getElementById('status')!.textContent!), null, {
      timeout: 60_000,
    });
    expect((await state()).motionFrames).toBe(61);
    writeFileSync(join(OUT, 'console-errors.txt'), app.consoleErrors.join('\n'));
    expect(app.consoleErrors).toEqual([]);
  });
});
