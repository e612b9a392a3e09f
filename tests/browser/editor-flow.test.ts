/**
 * The editor's full flow as a user meets it: their own recording marked by
 * mouse and keyboard, generation, every export checked in the file's own
 * reader, a reload (and a second tab) that restores everything.
 */
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import * as THREE from 'three';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { describe, expect, it } from 'vitest';
import { CHANNELS, layout, seatPosition } from '../../src/contracts';
import { webmDuration } from '../../src/formats/webm';
import { jointQuaternion } from '../unit/motion-fixture';
import { app, bytesOf, exportItem, S, shot, useFreshApp, waitText } from './app-helpers';
import { dragOnLane, OUT, speechLike, timelinePoint, waitReady, wavBytes } from './harness';

useFreshApp();

describe('the editor: full flow (headless Chromium)', () => {
  it('full flow: load, mark by mouse and keyboard, generate, export BVH/CSV/project/WebM, reload and find it all', async () => {
    const page = app.page;
    const sr = 22050;
    await page.setInputFiles('#file', {
      name: 'mine.wav',
      mimeType: 'audio/wav',
      buffer: wavBytes([speechLike(12, sr, 5)], sr),
    });
    await page.waitForFunction(() => window.__s2m.state().audio === 'mine.wav', null, { timeout: 60_000 });
    expect((await S()).segments).toEqual([]);
    // mouse: drag on P1's lane over 5–35 % (snapped to 0.1 s)
    await dragOnLane(page, 0, 0.05, 0.35);
    let segs = (await S()).segments;
    expect(segs).toHaveLength(1);
    expect(segs[0].who).toBe(0);
    expect(segs[0].start).toBeCloseTo(0.6, 1);
    expect(segs[0].end).toBeCloseTo(4.2, 1);
    // keyboard: seek to 50 %, press 2 while paused → a 1 s segment for P2 at the playhead
    const mid = await timelinePoint(page, -1, 0.5);
    await page.mouse.click(mid.x, mid.y);
    await page.keyboard.press('2');
    segs = (await S()).segments;
    expect(segs).toHaveLength(2);
    expect(segs[1]).toMatchObject({ who: 1 });
    expect(segs[1].start).toBeCloseTo(6, 1);
    expect(segs[1].end - segs[1].start).toBeCloseTo(1, 5);
    // arrows: move it by 0.1 s, Shift+→ lengthens it
    await page.keyboard.press('ArrowRight');
    await page.keyboard.press('Shift+ArrowRight');
    segs = (await S()).segments;
    expect(segs[1].start).toBeCloseTo(6.1, 5);
    expect(segs[1].end).toBeCloseTo(7.2, 5);
    // live marking: hold 3 while it plays
    const at = await timelinePoint(page, -1, 0.75);
    await page.mouse.click(at.x, at.y);
    await page.evaluate(() => (document.getElementById('player') as HTMLAudioElement).play());
    await page.waitForFunction(() => (document.getElementById('player') as HTMLAudioElement).currentTime > 9.05, null, {
      timeout: 10_000,
    });
    await page.keyboard.down('3');
    await page.waitForTimeout(700);
    await page.keyboard.up('3');
    await page.evaluate(() => (document.getElementById('player') as HTMLAudioElement).pause());
    segs = (await S()).segments;
    expect(segs).toHaveLength(3);
    const live = segs.find((s) => s.who === 2)!;
    expect(live.start).toBeGreaterThan(9);
    expect(live.end - live.start).toBeGreaterThan(0.4);
    expect(live.end - live.start).toBeLessThan(1.5);
    // undo / redo
    await page.keyboard.press('Control+z');
    expect((await S()).segments).toHaveLength(2);
    await page.keyboard.press('Control+Shift+z');
    expect((await S()).segments).toEqual(segs);
    await shot('marked');
    // generate
    await page.click('#generate');
    await waitText('#status', /Motion ready/, page, 120_000);
    const s = await S();
    expect(s.motionFrames).toBe(s.frames);

    // BVH: three files; each parses back with three's BVHLoader to the channels within 0.5°
    const bvhs = await exportItem('bvh', 3);
    expect(bvhs.map((d) => d.suggestedFilename()).sort()).toEqual(['mine-P1.bvh', 'mine-P2.bvh', 'mine-P3.bvh']);
    const frames = [0, 45, 200, s.frames - 1];
    const motion = await page.evaluate((ks) => ks.map((k) => window.__s2m.motionAt(k) as number[]), frames);
    // the exports carry the body as shown: the generator's motion with the breathing and eye movements added
    const shown = await page.evaluate((ks) => ks.map((k) => window.__s2m.shownMotionAt(k) as number[]), frames);
    let worst = 0;
    for (const d of bvhs) {
      const p = Number(d.suggestedFilename().match(/P(\d)/)![1]) - 1;
      const bvh = new BVHLoader().parse((await bytesOf(d)).toString('utf8'));
      frames.forEach((k, fi) => {
        let off = p * CHANNELS;
        for (const j of layout.joints) {
          const want = jointQuaternion(j.name, shown[fi].slice(off, off + j.axes.length));
          // the root is turned to face the centre from its seat (writeBvh atSeat)
          if (j.name === 'hips')
            want.premultiply(
              new THREE.Quaternion().setFromAxisAngle(
                new THREE.Vector3(0, 1, 0),
                ((layout.seats.azimuthDeg[p] + 180) * Math.PI) / 180,
              ),
            );
          for (const b of j.bones) {
            const tr = bvh.clip.tracks.find((t) => t.name === `${b}.quaternion`)!;
            worst = Math.max(worst, (new THREE.Quaternion().fromArray(tr.values, 4 * k).angleTo(want) * 180) / Math.PI);
          }
          off += j.axes.length;
        }
      });
    }
    expect(worst).toBeLessThan(0.5);
    const p2 = new BVHLoader().parse(
      (await bytesOf(bvhs.find((d) => d.suggestedFilename() === 'mine-P2.bvh')!)).toString('utf8'),
    );
    const [sx, , sz] = seatPosition(1);
    expect(
      Array.from(p2.clip.tracks.find((t) => t.name === 'hips.position')!.values.slice(0, 3)).map((v) => Math.round(v)),
    ).toEqual([Math.round(sx * 100), 95, Math.round(sz * 100)]);
    // glTF: three skinned avatars and one clip with a key per frame
    const [glbDl] = await exportItem('glb');
    const glbBytes = await bytesOf(glbDl);
    writeFileSync(join(OUT, 'editor-export.glb'), glbBytes);
    const gltf = await new GLTFLoader().parseAsync(
      glbBytes.buffer.slice(glbBytes.byteOffset, glbBytes.byteOffset + glbBytes.length),
      '',
    );
    let skinned = 0;
    gltf.scene.traverse((o) => (skinned += (o as THREE.SkinnedMesh).isSkinnedMesh ? 1 : 0));
    expect(skinned).toBe(3);
    expect(gltf.animations[0].tracks.find((t) => t.name === 'P2_head.quaternion')!.times).toHaveLength(s.frames);
    // CSV
    const [csv] = await exportItem('csv');
    const rows = (await bytesOf(csv)).toString('utf8').trim().split('\n');
    expect(rows).toHaveLength(s.frames + 1);
    expect(rows[0].split(',')).toHaveLength(1 + 132 + 21); // time, the body, the faces
    // WebM of a loop range (Shift+drag on the waveform), with a duration and seekable
    await dragOnLane(page, -1, 0.1, 0.25, true);
    const loop = (await S()).loop!;
    expect(loop[1] - loop[0]).toBeCloseTo(1.8, 0);
    const [webm] = await exportItem('webm');
    const wb = await bytesOf(webm);
    writeFileSync(join(OUT, 'editor-export.webm'), wb);
    const dur = webmDuration(new Uint8Array(wb))!;
    expect(dur).toBeCloseTo(loop[1] - loop[0], 3);
    const video = await page.evaluate(async (b64) => {
      const v = document.createElement('video');
      v.muted = true;
      v.src = URL.createObjectURL(
        new Blob([Uint8Array.from(atob(b64), (c) => c.charCodeAt(0))], { type: 'video/webm' }),
      );
      await new Promise((r, j) => {
        v.onloadedmetadata = r;
        v.onerror = () => j(new Error('video did not load'));
      });
      const duration = v.duration;
      v.currentTime = duration / 2;
      await new Promise((r) => (v.onseeked = r));
      return { duration, at: v.currentTime, w: v.videoWidth, h: v.videoHeight };
    }, wb.toString('base64'));
    expect(video.duration).toBeCloseTo(dur, 1);
    expect(video.at).toBeGreaterThan(0.2);
    expect(video.w).toBeGreaterThan(300);
    // project file; the camera orbited away from its preset
    await page.click('[data-cam="shoulder1"]');
    const preset = (await S()).cameraPosition;
    const box = (await page.locator('#stage').boundingBox())!;
    await page.mouse.move(box.x + box.width * 0.5, box.y + box.height * 0.5);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width * 0.62, box.y + box.height * 0.45, { steps: 5 });
    await page.mouse.up();
    expect((await S()).cameraPosition).not.toEqual(preset);
    const [proj] = await exportItem('project');
    const projPath = join(OUT, 'editor-project.s2m');
    writeFileSync(projPath, await bytesOf(proj));
    await shot('generated');

    // reload: everything restored from IndexedDB
    const before = await S();
    await page.evaluate(() => window.__s2m.flushSave());
    await page.reload();
    await waitReady(page);
    const after = await S();
    expect(after.audio).toBe('mine.wav');
    expect(after.segments).toEqual(before.segments);
    expect(after.motionFrames).toBe(before.motionFrames);
    expect(after.loop).toEqual(before.loop);
    expect(after.camera).toBe('shoulder1');
    expect(after.cameraPosition).toEqual(before.cameraPosition);
    expect(await page.textContent('#status')).toMatch(/Restored your work \(mine.wav\)/);
    expect(await page.evaluate(() => window.__s2m.motionAt(200))).toEqual(motion[2]);
    await shot('restored');

    // the project file reopens in a browser that has never seen it
    const ctx = await app.browser.newContext({ viewport: { width: 1280, height: 720 } });
    const other = await ctx.newPage();
    other.on('pageerror', (e) => app.consoleErrors.push(String(e)));
    await other.goto(app.url);
    await waitReady(other);
    await other.setInputFiles('#project', projPath);
    await waitText('#status', /Opened editor-project.s2m/, other);
    const opened = await S(other);
    expect(opened.audio).toBe('mine.wav');
    expect(opened.segments).toEqual(before.segments);
    expect(opened.motionFrames).toBe(before.motionFrames);
    expect(await other.evaluate(() => window.__s2m.motionAt(200))).toEqual(motion[2]);
    await shot('project-1280x720', other);
    await ctx.close();
    expect(app.consoleErrors).toEqual([]);
  });
});
