/**
 * The editor on a first visit: the sample conversation generated and playing,
 * listeners looking at the speaker; playback speed, loops, zoom, overlapping
 * speakers; exports before there is motion. Screenshots: test-output/browser/editor-*.png.
 */
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { app, S, type Seg, shot, useFreshApp, waitText } from './app-helpers';
import { dragOnLane, OUT, speechLike, wavBytes } from './harness';

useFreshApp();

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
    // each person's own track, decoded by the browser: RMS per 30 fps frame
    const env = await page.evaluate(async () => {
      const ctx = new OfflineAudioContext(1, 16000, 16000);
      const out: number[][] = [];
      for (const n of [1, 2, 3]) {
        const b = await ctx.decodeAudioData(await (await fetch(`samples/P${n}.ogg`)).arrayBuffer());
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
    });
    const segs = (await S()).segments;
    const tracks = await page.evaluate(() => [0, 1, 2].map((p) => window.__s2m.faceTrack(p)));
    const corr = (a: number[], b: number[]) => {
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
    };
    const found: string[] = [];
    for (let p = 0; p < 3; p++) {
      const speaking = (k: number) => segs.some((x) => x.who === p && x.start <= k / 30 && k / 30 < x.end);
      const { mouth, blink } = tracks[p];
      const best = Math.max(
        ...[0, 1, 2, 3].map((lag) => {
          const ks = mouth.map((_, k) => k).filter((k) => k >= lag && speaking(k) && k - lag < env[p].length);
          return corr(
            ks.map((k) => mouth[k]),
            ks.map((k) => env[p][k - lag]),
          );
        }),
      );
      const listening = mouth.filter((_, k) => !speaking(k));
      const open = listening.filter((m) => m > 0.1).length / listening.length;
      let blinks = 0;
      let run = 0;
      let longest = 0;
      for (const w of blink) {
        if (w > 0.5 && run === 0) blinks++;
        run = w > 0.5 ? run + 1 : 0;
        longest = Math.max(longest, run);
      }
      found.push(`P${p + 1}: r ${best.toFixed(2)}, listening open ${(100 * open).toFixed(1)} %, ${blinks} blinks`);
      expect(best).toBeGreaterThanOrEqual(0.6);
      expect(open).toBeLessThan(0.05);
      expect(blinks).toBeGreaterThanOrEqual(3); // 34 s at 15–26 a minute: 8–15 expected
      expect((longest / 30) * 1000).toBeLessThanOrEqual(400);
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
