import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { dragOnLane as drag, openApp, OUT, speechLike, wavBytes, type App } from './harness';

let app: App;
beforeAll(async () => {
  app = await openApp();
});
afterAll(async () => app?.close());

type State = {
  model: string | null;
  trained: boolean | null;
  frames: number;
  motionFrames: number;
  segments: unknown[];
  threads: number;
  isolated: boolean;
};
const state = () => app.page.evaluate(() => (window as unknown as { __s2m: { state(): State } }).__s2m.state());

async function upload(name: string, bytes: Buffer): Promise<void> {
  await app.page.setInputFiles('#file', { name, mimeType: 'audio/wav', buffer: bytes });
}

const dragOnLane = (lane: number, a: number, b: number) => drag(app.page, lane, a, b);

describe('the app end to end (built, served by vite preview, headless Chromium)', () => {
  it('loads the bundled model, labelled as it is, cross-origin isolated with 2 threads', async () => {
    await app.page.waitForFunction(() => (window as any).__s2m?.state().model !== null, null, { timeout: 60_000 });
    const s = await state();
    expect(s.isolated).toBe(true);
    expect(s.threads).toBe(2);
    const badge = await app.page.textContent('#model-badge');
    if (s.trained) {
      expect(badge).not.toMatch(/untrained/);
      const about = await app.page.textContent('#model-about');
      expect(about).toMatch(/ — trained on the project's synthetic three-party corpus/);
      expect(about).toMatch(/held-out test: speakers' arms move [\d.]+× their listeners'/);
      expect(await app.page.locator('#model-about').isVisible()).toBe(true);
    } else expect(badge).toMatch(/untrained model/);
  });

  it('uploads a WAV, marks a speaker, generates, and the avatars move', async () => {
    const sr = 44100;
    const mono = speechLike(12, sr, 7);
    const right = mono.map((v) => v * 0.8);
    await upload('conversation.wav', wavBytes([mono, right], sr));
    await app.page.waitForFunction(
      () => (window as any).__s2m.state().audio === 'conversation.wav' && (window as any).__s2m.state().frames > 0,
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
        (window as any).__s2m.state().motionFrames > 0 &&
        /Motion ready/.test(document.getElementById('status')!.textContent!),
      null,
      { timeout: 120_000 },
    );
    expect((await state()).motionFrames).toBe((await state()).frames);
    const rotAt = (t: number) =>
      app.page.evaluate((t) => {
        const h = (window as any).__s2m;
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
        (window as any).__s2m.renderAt(t);
        return (document.getElementById('stage') as HTMLCanvasElement).toDataURL();
      }, t);
    expect(await pix(1.0)).not.toBe(await pix(8.0));
    // Editing the marking regenerates only the windows it touches.
    await dragOnLane(1, 0.47, 0.49);
    await app.page.click('#generate');
    await app.page.waitForFunction(
      () => /windows regenerated/.test(document.getElementById('status')!.textContent!),
      null,
      { timeout: 60_000 },
    );
    const status = (await app.page.textContent('#status'))!;
    const [, k, n] = status.match(/(\d+) of (\d+) windows regenerated/)!;
    expect(Number(k)).toBeGreaterThan(0);
    expect(Number(k)).toBeLessThan(Number(n));
    expect(app.consoleErrors).toEqual([]);
  });

  it('bad input gets a clear message and no uncaught error', async () => {
    const msg = () => app.page.textContent('#messages');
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
