/**
 * The editor as a user meets it: the sample on a first visit, their own
 * recording marked by mouse and keyboard, generation, every export, a reload
 * that restores everything, VRM avatars, labels, VAD marking, storage failures.
 * Screenshots go to test-output/browser/editor-*.png.
 */
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import * as THREE from 'three';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import type { Download, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { dragOnLane, openApp, OUT, speechLike, timelinePoint, waitReady, wavBytes, type App } from './harness';
import { buildVrm } from './vrm-fixture';
import { jointQuaternion } from '../unit/motion-fixture';
import { webmDuration } from '../../src/formats/webm';
import { parseLabels } from '../../src/timeline/labels';
import { CHANNELS, layout, seatPosition } from '../../src/contracts';

interface Seg {
  start: number;
  end: number;
  who: number;
}
interface State {
  model: string | null;
  frames: number;
  motionFrames: number;
  segments: Seg[];
  audio: string | null;
  duration: number;
  loop: [number, number] | null;
  camera: string;
  avatars: string[];
  saved: string;
  busy: boolean;
  view: { zoom: number; scroll: number };
  overlaps: number;
  cameraPosition: number[];
}

let app: App;
beforeAll(async () => {
  app = await openApp();
});
afterAll(async () => app?.close());

const S = (page: Page = app.page) => page.evaluate(() => (window as any).__s2m.state() as State); // eslint-disable-line @typescript-eslint/no-explicit-any
const shot = (name: string, page: Page = app.page) => page.screenshot({ path: join(OUT, `editor-${name}.png`) });
const messages = (page: Page = app.page) => page.textContent('#messages');
const waitText = (sel: string, re: RegExp, page: Page = app.page, timeout = 60_000) =>
  page.waitForFunction(
    ([s, src]) => new RegExp(src).test(document.querySelector(s)!.textContent ?? ''),
    [sel, re.source] as const,
    { timeout },
  );

async function exportItem(kind: string, count = 1, page: Page = app.page): Promise<Download[]> {
  const got: Download[] = [];
  const done = new Promise<void>((resolve) => {
    const on = (d: Download) => {
      got.push(d);
      if (got.length === count) {
        page.off('download', on);
        resolve();
      }
    };
    page.on('download', on);
  });
  await page.click('#export-menu summary');
  await page.click(`[data-export="${kind}"]`);
  await done;
  return got;
}
const bytesOf = async (d: Download) => readFileSync((await d.path())!);

async function rotations(t: number, raw = false, page: Page = app.page): Promise<[string, number[] | null][][]> {
  return page.evaluate(
    ([t, raw]) => {
      const h = (window as any).__s2m; // eslint-disable-line @typescript-eslint/no-explicit-any
      h.renderAt(t);
      return [0, 1, 2].map((p) => (raw ? h.rawBoneRotations(p) : h.boneRotations(p)));
    },
    [t, raw] as const,
  );
}
function movedBones(a: [string, number[] | null][], b: [string, number[] | null][]): number {
  let n = 0;
  a.forEach(([, qa], i) => {
    const qb = b[i][1];
    if (qa && qb && Math.abs(qa[0] * qb[0] + qa[1] * qb[1] + qa[2] * qb[2] + qa[3] * qb[3]) < 1 - 1e-7) n++;
  });
  return n;
}

describe('the editor (headless Chromium)', () => {
  it('a first visit shows the sample conversation, generated and ready to play', async () => {
    await app.page.waitForFunction(() => (window as any).__s2m.state().motionFrames > 0, null, { timeout: 120_000 }); // eslint-disable-line @typescript-eslint/no-explicit-any
    const s = await S();
    expect(s.audio).toBe('sample conversation.ogg');
    expect(s.segments.map((x) => x.who).sort()).toEqual([0, 1, 1, 2]);
    expect(s.motionFrames).toBe(s.frames);
    expect(await app.page.textContent('#sample-about')).toMatch(/synthesized by the project/);
    expect(await app.page.textContent('#model-about')).toMatch(/trained on/);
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
    // Gaze: the listeners look at whoever speaks (world-space rays from the stage's forward kinematics).
    const angles = await app.page.evaluate(() => {
      const h = (window as any).__s2m; // eslint-disable-line @typescript-eslint/no-explicit-any
      const out: number[] = [];
      for (const seg of h.state().segments as Seg[])
        for (let t = seg.start + 0.5; t < seg.end - 0.2; t += 0.5) {
          const at = h.gazeAt(seg.who, t).origin as number[];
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

  it('full flow: load, mark by mouse and keyboard, generate, export BVH/CSV/project/WebM, reload and find it all', async () => {
    const page = app.page;
    const sr = 22050;
    await page.setInputFiles('#file', {
      name: 'mine.wav',
      mimeType: 'audio/wav',
      buffer: wavBytes([speechLike(12, sr, 5)], sr),
    });
    await page.waitForFunction(() => (window as any).__s2m.state().audio === 'mine.wav', null, { timeout: 60_000 }); // eslint-disable-line @typescript-eslint/no-explicit-any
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
    const motion = await page.evaluate((ks) => ks.map((k) => (window as any).__s2m.motionAt(k) as number[]), frames); // eslint-disable-line @typescript-eslint/no-explicit-any
    let worst = 0;
    for (const d of bvhs) {
      const p = Number(d.suggestedFilename().match(/P(\d)/)![1]) - 1;
      const bvh = new BVHLoader().parse((await bytesOf(d)).toString('utf8'));
      frames.forEach((k, fi) => {
        let off = p * CHANNELS;
        for (const j of layout.joints) {
          const want = jointQuaternion(j.name, motion[fi].slice(off, off + j.axes.length));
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
    expect(rows[0].split(',')).toHaveLength(133);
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
      await new Promise((r, j) => ((v.onloadedmetadata = r), (v.onerror = () => j(new Error('video did not load')))));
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
    await page.evaluate(() => (window as any).__s2m.flushSave()); // eslint-disable-line @typescript-eslint/no-explicit-any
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
    expect(await page.evaluate(() => (window as any).__s2m.motionAt(200))).toEqual(motion[2]); // eslint-disable-line @typescript-eslint/no-explicit-any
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
    expect(await other.evaluate(() => (window as any).__s2m.motionAt(200))).toEqual(motion[2]); // eslint-disable-line @typescript-eslint/no-explicit-any
    await shot('project-1280x720', other);
    await ctx.close();
    expect(app.consoleErrors).toEqual([]);
  });

  it('VRM 1.0 and 0.x avatars load per seat and move; unreadable or incomplete VRMs are refused and the seat keeps its avatar', async () => {
    const page = app.page;
    await page.click('#avatars summary');
    await page.setInputFiles('#vrm-0', { name: 'one.vrm', mimeType: 'model/gltf-binary', buffer: buildVrm('1.0') });
    await waitText('#seat-label-0', /Test VRM 1.0 \(one.vrm, VRM 1.0\)/);
    await page.setInputFiles('#vrm-2', { name: 'zero.vrm', mimeType: 'model/gltf-binary', buffer: buildVrm('0.x') });
    await waitText('#seat-label-2', /VRM 0.x/);
    for (const raw of [false, true]) {
      const a = await rotations(1.0, raw);
      const b = await rotations(7.5, raw);
      expect(movedBones(a[0], b[0])).toBeGreaterThan(8);
      expect(movedBones(a[2], b[2])).toBeGreaterThan(8);
    }
    // a VRM with a skinned mesh is drawn, and the drawing follows the motion
    await page.setInputFiles('#vrm-1', {
      name: 'boxes.vrm',
      mimeType: 'model/gltf-binary',
      buffer: buildVrm('1.0', { mesh: true }),
    });
    await waitText('#seat-label-1', /boxes.vrm/);
    await page.click('[data-cam="close1"]');
    const pix = (t: number) =>
      page.evaluate((t) => {
        (window as any).__s2m.renderAt(t);
        return (document.getElementById('stage') as HTMLCanvasElement).toDataURL();
      }, t); // eslint-disable-line @typescript-eslint/no-explicit-any
    const withMesh = await pix(4.0);
    expect(await pix(9.0)).not.toBe(withMesh);
    await shot('vrm');
    await page.click('#seat-list .seat:nth-child(2) button');
    await waitText('#seat-label-1', /built-in/);
    expect(await pix(4.0)).not.toBe(withMesh);
    await page.click('[data-cam="overview"]');
    // bad files
    await page.setInputFiles('#vrm-1', {
      name: 'broken.vrm',
      mimeType: 'model/gltf-binary',
      buffer: Buffer.from('definitely not a glb'),
    });
    await waitText('#messages', /broken.vrm could not be read as glTF\/VRM.*unchanged/);
    await page.setInputFiles('#vrm-1', {
      name: 'nohand.vrm',
      mimeType: 'model/gltf-binary',
      buffer: buildVrm('1.0', { drop: ['leftHand'] }),
    });
    await waitText('#messages', /nohand.vrm is missing humanoid bones every VRM must have: leftHand.*unchanged/);
    expect((await S()).avatars[1]).toBe('built-in');
    // survives a reload
    await page.evaluate(() => (window as any).__s2m.flushSave()); // eslint-disable-line @typescript-eslint/no-explicit-any
    await page.reload();
    await waitReady(page);
    const s = await S();
    expect(s.avatars[0]).toMatch(/one.vrm/);
    expect(s.avatars[2]).toMatch(/zero.vrm/);
    expect(app.consoleErrors).toEqual([]);
  });

  it('labels round-trip; malformed files and times past the end are refused and the marking is kept', async () => {
    const page = app.page;
    const before = (await S()).segments;
    const [lab] = await exportItem('labels');
    const text = (await bytesOf(lab)).toString('utf8');
    expect(parseLabels(text)).toEqual(
      before.map((s) => ({ start: Number(s.start.toFixed(6)), end: Number(s.end.toFixed(6)), who: s.who })),
    );
    await page.setInputFiles('#labels', {
      name: 'bad.txt',
      mimeType: 'text/plain',
      buffer: Buffer.from('1.0\t2.0\tP1\n3.0\tlater\tP2\n'),
    });
    await waitText('#messages', /bad.txt, line 2: the times "3.0" and "later" must be numbers.*marking is unchanged/);
    await page.setInputFiles('#labels', {
      name: 'long.txt',
      mimeType: 'text/plain',
      buffer: Buffer.from('1.0\t2.0\tP1\n10\t99\tP2\n'),
    });
    await waitText('#messages', /long.txt, line 2: ends at 99.00 s, past the end of the audio/);
    await page.setInputFiles('#labels', {
      name: 'neg.csv',
      mimeType: 'text/csv',
      buffer: Buffer.from('start,end,speaker\n-2,1,0\n'),
    });
    await waitText('#messages', /neg.csv, line 2: starts at -2 s, before the recording begins/);
    expect((await S()).segments).toEqual(before);
    // a good file replaces the marking (and Undo brings the old one back)
    await page.setInputFiles('#labels', {
      name: 'mine.txt',
      mimeType: 'text/plain',
      buffer: Buffer.from(text.replace(/P1/g, 'P3')),
    });
    await waitText('#messages', /Imported \d+ segments from mine.txt/);
    expect((await S()).segments.filter((s) => s.who === 0)).toHaveLength(0);
    await page.click('#undo');
    expect((await S()).segments).toEqual(before);
  });

  it('marks who speaks from per-person recordings (Silero VAD) within 150 ms of the truth', async () => {
    const page = app.page;
    await page.click('#sample');
    await page.waitForFunction(
      () =>
        (window as any).__s2m.state().audio === 'sample conversation.ogg' &&
        (window as any).__s2m.state().motionFrames > 0,
      null,
      { timeout: 120_000 },
    ); // eslint-disable-line @typescript-eslint/no-explicit-any
    const dir = join(process.cwd(), 'public', 'samples');
    await page.setInputFiles(
      '#per-person',
      ['p1.ogg', 'p2.ogg', 'p3.ogg'].map((f) => join(dir, f)),
    );
    await waitText('#status', /Marked \d+ turns by voice activity/, page, 120_000);
    const found = (await S()).segments;
    // the truth: the turn plan, with a speaker's turns less than 0.7 s apart as one (the VAD's minimum silence)
    const truth: Seg[] = [];
    for (const s of parseLabels(readFileSync(join(dir, 'conversation.txt'), 'utf8'))) {
      const prev = truth.filter((t) => t.who === s.who).at(-1);
      if (prev && s.start - prev.end < 0.7) prev.end = s.end;
      else truth.push({ ...s });
    }
    writeFileSync(
      join(OUT, 'vad-marking.json'),
      JSON.stringify({ truth, found, status: await page.textContent('#status') }, null, 1),
    );
    expect(found.map((s) => s.who)).toEqual(truth.map((s) => s.who));
    const err = found.flatMap((s, i) => [Math.abs(s.start - truth[i].start), Math.abs(s.end - truth[i].end)]);
    expect(Math.max(...err)).toBeLessThan(0.15);
    await shot('vad');
  });

  it('when storage is full, autosave says so and the work goes on; bad project files are refused', async () => {
    const page = app.page;
    await page.evaluate(() => {
      const put = IDBObjectStore.prototype.put;
      (window as any).__realPut = put; // eslint-disable-line @typescript-eslint/no-explicit-any
      IDBObjectStore.prototype.put = function () {
        throw new DOMException('The quota has been exceeded.', 'QuotaExceededError');
      };
    });
    const n = (await S()).segments.length;
    await dragOnLane(page, 1, 0.9, 0.97);
    await waitText('#messages', /storage for this site is full.*Export ▸ Project/);
    expect((await S()).segments).toHaveLength(n + 1);
    expect(await page.textContent('#save-state')).toBe('not saved');
    await page.evaluate(() => (IDBObjectStore.prototype.put = (window as any).__realPut)); // eslint-disable-line @typescript-eslint/no-explicit-any
    await page.keyboard.press('Delete');
    await waitText('#messages', /Autosave works again/);
    await page.setInputFiles('#project', {
      name: 'junk.s2m',
      mimeType: 'application/octet-stream',
      buffer: Buffer.from('PK\x03\x04 zip, not ours'),
    });
    await waitText('#messages', /junk.s2m is not a usable S2M-Net project.*current work is unchanged/);
    expect((await S()).audio).toBe('sample conversation.ogg');
  });

  it('opening another recording over marked work asks first, and "no" keeps everything', async () => {
    const page = app.page;
    const before = await S();
    expect(before.segments.length).toBeGreaterThan(0);
    app.acceptDialogs = false;
    const n = app.dialogs.length;
    await page.setInputFiles('#file', {
      name: 'other.wav',
      mimeType: 'audio/wav',
      buffer: wavBytes([speechLike(3, 16000, 2)], 16000),
    });
    await page.waitForTimeout(300);
    expect(app.dialogs.length).toBe(n + 1);
    expect(app.dialogs.at(-1)).toMatch(/replaces the open project \(sample conversation.ogg, \d+ marked segments\)/);
    const after = await S();
    expect(after.audio).toBe(before.audio);
    expect(after.segments).toEqual(before.segments);
    app.acceptDialogs = true;
  });

  it('records from the microphone, marking live with 1/2/3 while recording', async () => {
    const page = app.page;
    await page.click('#record');
    await waitText('#status', /Recording…/);
    await page.waitForTimeout(800);
    await page.keyboard.down('1');
    await page.waitForTimeout(1000);
    await page.keyboard.up('1');
    await page.keyboard.down('3');
    await page.waitForTimeout(700);
    await page.keyboard.up('3');
    await page.waitForTimeout(300);
    await page.click('#record');
    await page.waitForFunction(() => /^recording /.test((window as any).__s2m.state().audio ?? ''), null, {
      timeout: 30_000,
    }); // eslint-disable-line @typescript-eslint/no-explicit-any
    const s = await S();
    expect(s.duration).toBeGreaterThan(2.3);
    expect(s.duration).toBeLessThan(6);
    expect(s.segments.map((x) => x.who)).toEqual([0, 2]);
    expect(s.segments[0].end - s.segments[0].start).toBeGreaterThan(0.7);
    expect(s.segments[1].start).toBeGreaterThan(s.segments[0].end - 0.05);
    expect(s.frames).toBeGreaterThan(60);
    // the fake microphone plays speech-like sound: the recording is not silent
    expect(await messages()).not.toMatch(/silent/);
    // seekable: the duration is in the file
    await page.waitForFunction(() => (document.getElementById('player') as HTMLAudioElement).readyState >= 1, null, {
      timeout: 10_000,
    });
    expect(await page.evaluate(() => (document.getElementById('player') as HTMLAudioElement).duration)).toBeCloseTo(
      s.duration,
      1,
    );
  });

  it('exporting before there is motion says what to do', async () => {
    const page = app.page;
    await page.setInputFiles('#file', {
      name: 'fresh.wav',
      mimeType: 'audio/wav',
      buffer: wavBytes([speechLike(5, 16000, 9)], 16000),
    });
    await page.waitForFunction(() => (window as any).__s2m.state().audio === 'fresh.wav', null, { timeout: 60_000 }); // eslint-disable-line @typescript-eslint/no-explicit-any
    for (const kind of ['bvh', 'glb', 'csv', 'webm']) {
      await page.click('#export-menu summary');
      await page.click(`[data-export="${kind}"]`);
      await waitText('#messages', /generate motion first/);
    }
    expect(app.consoleErrors).toEqual([]);
  });
});
