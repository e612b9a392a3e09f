/**
 * The editor on a first visit: the sample conversation generated and playing,
 * listeners looking at the speaker; playback speed, loops, zoom, overlapping
 * speakers; exports before there is motion. Screenshots: test-output/browser/editor-*.png.
 */
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { app, S, type Seg, shot, useFreshApp, waitText } from './app-helpers';
import { dragOnLane, OUT, speechLike, wavBytes } from './harness';

useFreshApp();

function corr(a: number[], b: number[]): number {
  const n = a.length;
  const ma = a.reduce((s, v) => s + v, 0) / n;
  const mb = b.reduce((s, v) => s + v, 0) / n;
  let sab = 0;
  let saa = 0;
  let sbb = 0;
  for (let i = 0; i < n; i++) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) ** 2;
    sbb += (b[i] - mb) ** 2;
  }
  return sab / Math.sqrt(saa * sbb);
}

/** RMS per 30 fps frame of each recording (a URL the page fetches, or the file's bytes), decoded by the browser. */
const envelopes = (sources: (string | { base64: string })[]) =>
  app.page.evaluate(async (us) => {
    const ctx = new OfflineAudioContext(1, 16000, 16000);
    const out: number[][] = [];
    for (const u of us) {
      const bytes =
        typeof u === 'string'
          ? await (await fetch(u)).arrayBuffer()
          : Uint8Array.from(atob(u.base64), (c) => c.charCodeAt(0)).buffer;
      const b = await ctx.decodeAudioData(bytes);
      const x = b.getChannelData(0);
      const hop = b.sampleRate / 30;
      const e: number[] = [];
      for (let k = 0; k * hop < x.length; k++) {
        let s = 0;
        const a = Math.floor(k * hop);
        const z = Math.min(x.length, Math.floor((k + 1) * hop));
        for (let i = a; i < z; i++) s += x[i] * x[i];
        e.push(Math.sqrt(s / Math.max(1, z - a)));
      }
      out.push(e);
    }
    return out;
  }, sources);

/**
 * Each person's mouth (as the stage shows it) against their own speech envelope over their speaking frames, best
 * lag 0–3 frames; the share of their listening frames with the mouth open; their blinks and the longest.
 */
async function faceMeasures(env: number[][]): Promise<{ r: number; open: number; blinks: number; longest: number }[]> {
  const segs = (await S()).segments;
  const tracks = await app.page.evaluate(() => [0, 1, 2].map((p) => window.__s2m.faceTrack(p)));
  return tracks.map(({ mouth, blink }, p) => {
    const speaking = (k: number) => segs.some((x) => x.who === p && x.start <= k / 30 && k / 30 < x.end);
    const r = Math.max(
      ...[0, 1, 2, 3].map((lag) => {
        const ks = mouth.map((_, k) => k).filter((k) => k >= lag && speaking(k) && k - lag < env[p].length);
        return corr(
          ks.map((k) => mouth[k]),
          ks.map((k) => env[p][k - lag]),
        );
      }),
    );
    const listening = mouth.filter((_, k) => !speaking(k));
    let blinks = 0;
    let run = 0;
    let longest = 0;
    for (const w of blink) {
      if (w > 0.5 && run === 0) blinks++;
      run = w > 0.5 ? run + 1 : 0;
      longest = Math.max(longest, run);
    }
    return {
      r,
      open: listening.filter((m) => m > 0.1).length / listening.length,
      blinks,
      longest: (longest / 30) * 1000,
    };
  });
}

describe('the editor: first visit and playback (headless Chromium)', () => {
  it('a first visit shows the sample conversation, generated and ready to play', async () => {
    await app.page.waitForFunction(() => window.__s2m.state().motionFrames > 0, null, { timeout: 120_000 });
    const s = await S();
    expect(s.audio).toBe('sample conversation.ogg');
    expect(s.segments.map((x) => x.who).sort()).toEqual([0, 1, 1, 2]);
    expect(s.motionFrames).toBe(s.frames);
    expect(await app.page.textContent('#sample-about')).toMatch(/synthesized by the project/);
    expect(await app.page.textContent('#model-about')).toMatch(/trained on/);
    // Paused, the stage stops drawing once it has settled (no CPU or GPU spent on the same picture).
    const draws = async () => (await S()).draws;
    await app.page.waitForTimeout(1500);
    const settled = await draws();
    await app.page.waitForTimeout(700);
    expect(await draws()).toBe(settled);
    await app.page.click('button[data-cam="close0"]'); // a change draws again
    await app.page.waitForFunction((n) => window.__s2m.state().draws > n, settled);
    // once: built-in avatars have no spring bones to settle (drawing on for a second after each change held the
    // main thread while the page loaded)
    await app.page.waitForTimeout(800);
    expect(await draws()).toBeLessThanOrEqual(settled + 2);
    await app.page.click('button[data-cam="overview"]');
    // Play: the audio clock runs and the avatars follow it.
    await app.page.click('#play');
    await app.page.waitForFunction(
      () => (document.getElementById('player') as HTMLAudioElement).currentTime > 0.6,
      null,
      { timeout: 20_000 },
    );
    await app.page.click('#play');
    const t = await app.page.evaluate(() => (document.getElementById('player') as HTMLAudioElement).currentTime);
    expect(t).toBeGreaterThan(0.6);
    expect(await draws()).toBeGreaterThan(settled + 10); // playing: a frame per animation frame
    // Gaze: the listeners look at whoever speaks (world-space rays from the stage's forward kinematics).
    const angles = await app.page.evaluate(() => {
      const h = window.__s2m;
      const out: number[] = [];
      for (const seg of h.state().segments as Seg[])
        for (let t = seg.start + 0.5; t < seg.end - 0.2; t += 0.5) {
          const at = h.gazeAt(seg.who, t)!.origin as number[];
          for (let q = 0; q < 3; q++) {
            if (q === seg.who) continue;
            const g = h.gazeAt(q, t) as { origin: number[]; dir: number[] };
            const v = at.map((x, i) => x - g.origin[i]);
            const cos = v.reduce((n, x, i) => n + x * g.dir[i], 0) / Math.hypot(...v);
            out.push((Math.acos(Math.min(1, cos)) * 180) / Math.PI);
          }
        }
      return out;
    });
    const within = angles.filter((a) => a < 15).length / angles.length;
    writeFileSync(join(OUT, 'gaze-at-speaker.json'), JSON.stringify({ within15: within, n: angles.length }));
    expect(angles.length).toBeGreaterThan(50);
    expect(within).toBeGreaterThan(0.8);
    await app.page.check('#show-gaze');
    await shot('sample');
    expect(app.consoleErrors).toEqual([]);
  });

  it('faces: each speaker’s mouth follows their own voice, listeners’ stay closed, everyone blinks; toggles', async () => {
    const page = app.page;
    const segs = (await S()).segments;
    const m = await faceMeasures(await envelopes(['samples/P1.ogg', 'samples/P2.ogg', 'samples/P3.ogg']));
    const found = m.map(
      (x, p) => `P${p + 1}: r ${x.r.toFixed(2)}, listening open ${(100 * x.open).toFixed(1)} %, ${x.blinks} blinks`,
    );
    for (const x of m) {
      expect(x.r).toBeGreaterThanOrEqual(0.6);
      expect(x.open).toBeLessThan(0.05);
      expect(x.blinks).toBeGreaterThanOrEqual(3); // 34 s at 15–26 a minute: 8–15 expected
      expect(x.longest).toBeLessThanOrEqual(400);
    }
    console.log(`faces on the sample: ${found.join('; ')}`);
    // toggles: mouths off closes every mouth (blinks go on); remembered in the project
    const segs0who = segs[0].who;
    const faceAt = (t: number) => page.evaluate(([p, x]) => window.__s2m.faceAt(p, x), [segs0who, t] as const);
    const opened = async () => {
      let m = 0;
      for (let t = segs[0].start; t < segs[0].end; t += 0.1) m = Math.max(m, (await faceAt(t))[0]);
      return m;
    };
    expect(await opened()).toBeGreaterThan(0.5);
    await page.click('#avatars summary'); // the Avatars panel holds the toggles
    await page.uncheck('#life-mouths');
    expect(await opened()).toBe(0);
    expect((await S()).life).toEqual({ mouths: false, blinks: true, breathing: true });
    await page.check('#life-mouths');
    expect(await opened()).toBeGreaterThan(0.5);
    await page.click('#avatars summary');
    await page.click('button[data-cam="close1"]');
    await page.evaluate((t) => window.__s2m.renderAt(t), 2.0);
    await shot('face-close1');
    await page.click('button[data-cam="overview"]');
    expect(app.consoleErrors).toEqual([]);
  });

  it('faces on a real recording (an AMI meeting excerpt marked from its RTTM): mouths follow the speaker', async () => {
    const page = app.page;
    const bytes = readFileSync('assets/realspeech/ami_trn04.flac');
    const seats: Record<string, number> = { MEE075: 0, MEE076: 1, MEO074: 2 }; // assets/realspeech/conversations.json
    const csv = ['start,end,speaker'];
    for (const line of readFileSync('assets/realspeech/ami_trn04.rttm', 'utf8').split('\n')) {
      const f = line.split(/\s+/);
      if (f[0] === 'SPEAKER' && f[7] in seats)
        csv.push(`${f[3]},${(Number(f[3]) + Number(f[4])).toFixed(3)},${seats[f[7]]}`);
    }
    await page.setInputFiles('#file', { name: 'ami_trn04.flac', mimeType: 'audio/flac', buffer: bytes });
    await page.waitForFunction(() => window.__s2m.state().audio === 'ami_trn04.flac', null, { timeout: 60_000 });
    await page.setInputFiles('#labels', { name: 'ami.csv', mimeType: 'text/csv', buffer: Buffer.from(csv.join('\n')) });
    await page.waitForFunction((n) => window.__s2m.state().segments.length === n, csv.length - 1);
    await page.click('#generate');
    await page.waitForFunction(() => window.__s2m.state().motionFrames > 0 && !window.__s2m.state().busy, null, {
      timeout: 120_000,
    });
    // one mixed recording: each person's own speech is the mix over the frames they are marked speaking
    const [mix] = await envelopes([{ base64: bytes.toString('base64') }]);
    const m = await faceMeasures([mix, mix, mix]);
    console.log(
      `faces on ami_trn04: ${m.map((x) => `r ${x.r.toFixed(2)}, listening open ${(100 * x.open).toFixed(1)} %`).join('; ')}`,
    );
    for (const x of m) {
      expect(x.r).toBeGreaterThanOrEqual(0.6);
      expect(x.open).toBeLessThan(0.05);
      expect(x.longest).toBeLessThanOrEqual(400);
    }
    await page.click('#sample'); // back to the sample for the tests that follow
    await page.waitForFunction(
      () => window.__s2m.state().audio === 'sample conversation.ogg' && window.__s2m.state().motionFrames > 0,
      null,
      { timeout: 120_000 },
    );
  });

  it('playback at 0.5×, a loop range, zoom, and overlapping speakers warned and resolved', async () => {
    const page = app.page;
    const player = () =>
      page.evaluate(() => {
        const p = document.getElementById('player') as HTMLAudioElement;
        return { t: p.currentTime, paused: p.paused, rate: p.playbackRate };
      });
    await page.selectOption('#speed', '0.5');
    expect((await player()).rate).toBe(0.5);
    // loop 10 %–16 % of the sample (3.5–5.5 s) by Shift+drag on the waveform, then play through its end
    await dragOnLane(page, -1, 0.1, 0.16, true);
    const loop = (await S()).loop!;
    expect(loop[1] - loop[0]).toBeGreaterThan(1.5);
    await page.evaluate(
      (t) => ((document.getElementById('player') as HTMLAudioElement).currentTime = t),
      loop[1] - 0.3,
    );
    await page.evaluate(() => (document.getElementById('player') as HTMLAudioElement).play());
    const t0 = Date.now();
    await page.waitForFunction(
      ([a, b]) => {
        const t = (document.getElementById('player') as HTMLAudioElement).currentTime;
        return t >= a && t < b - 0.5;
      },
      loop,
      { timeout: 15_000 },
    );
    const wall = (Date.now() - t0) / 1000;
    expect(wall).toBeGreaterThan(0.3 / 0.5 - 0.2); // 0.3 s of audio at half speed took ≥ 0.4 s
    await page.evaluate(() => (document.getElementById('player') as HTMLAudioElement).pause());
    await page.focus('#timeline');
    await page.keyboard.press('l');
    expect((await S()).loop).toBeNull();
    // the same by keyboard: [ and ] at the playhead
    await page.evaluate(() => ((document.getElementById('player') as HTMLAudioElement).currentTime = 2));
    await page.keyboard.press('[');
    await page.evaluate(() => ((document.getElementById('player') as HTMLAudioElement).currentTime = 3.5));
    await page.keyboard.press(']');
    expect((await S()).loop).toEqual([2, 3.5]);
    await page.keyboard.press('l');
    await page.selectOption('#speed', '1');
    // zoom with the keyboard, back to all with 0
    await page.keyboard.press('+');
    await page.keyboard.press('+');
    const v = (await S()).view;
    expect(v.zoom).toBeCloseTo((await S()).duration / 4, 1);
    await page.keyboard.press('0');
    expect((await S()).view.zoom).toBe(0);
    // an overlap: P3 marked inside P2's first turn
    await dragOnLane(page, 2, 0.1, 0.2);
    expect((await S()).overlaps).toBe(1);
    await waitText('#messages', /marked for two people at once/);
    expect(await page.isVisible('#resolve')).toBe(true);
    await page.click('#resolve');
    const s = await S();
    expect(s.overlaps).toBe(0);
    expect(s.segments.filter((x) => x.who === 1).length).toBe(3); // P2's turn split around P3's
    await page.click('#undo');
    await page.click('#undo');
    expect((await S()).segments).toHaveLength(4);
  });

  it('exporting before there is motion says what to do', async () => {
    const page = app.page;
    await page.setInputFiles('#file', {
      name: 'fresh.wav',
      mimeType: 'audio/wav',
      buffer: wavBytes([speechLike(5, 16000, 9)], 16000),
    });
    await page.waitForFunction(() => window.__s2m.state().audio === 'fresh.wav', null, { timeout: 60_000 });
    for (const kind of ['bvh', 'glb', 'csv', 'webm']) {
      await page.click('#export-menu summary');
      await page.click(`[data-export="${kind}"]`);
      await waitText('#messages', /generate motion first/);
    }
    expect(app.consoleErrors).toEqual([]);
  });
});
