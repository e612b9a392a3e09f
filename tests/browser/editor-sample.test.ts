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
