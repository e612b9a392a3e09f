/**
 * The editor's other inputs: VRM avatars, label files, per-person recordings
 * (Silero VAD), the microphone; and what must not lose work: a full disk, a
 * bad project file, a new recording over marked work.
 */
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { parseLabels } from '../../src/timeline/labels';
import {
  app,
  bytesOf,
  exportItem,
  messages,
  movedBones,
  rotations,
  S,
  type Seg,
  shot,
  useFreshApp,
  waitText,
} from './app-helpers';
import { dragOnLane, OUT, speechLike, waitReady, wavBytes } from './harness';
import { buildVrm } from './vrm-fixture';

useFreshApp();

describe('the editor: avatars, labels, VAD, microphone, storage (headless Chromium)', () => {
  it('VRM 1.0 and 0.x avatars load per seat and move; unreadable or incomplete VRMs are refused and the seat keeps its avatar', async () => {
    const page = app.page;
    await page.click('#avatars summary');
    const withSome = buildVrm('1.0', { expressions: ['aa', 'blink'] });
    await page.setInputFiles('#vrm-0', { name: 'one.vrm', mimeType: 'model/gltf-binary', buffer: withSome });
    await waitText('#seat-label-0', /Test VRM 1.0 \(one.vrm, VRM 1.0\)/);
    // the expressions it lacks are named once; the ones it has are driven
    await waitText('#messages', /one.vrm has no ih, ou, ee, oh expressions: the face skips them/);
    const weights = await page.evaluate(() => {
      const h = window.__s2m;
      const p1 = h.state().segments.find((x) => x.who === 0)!; // P1 (this seat) speaks
      let aa = 0;
      for (let t = p1.start; t < Math.min(p1.end, p1.start + 3); t += 0.25) {
        h.renderAt(t);
        aa = Math.max(aa, h.stage.avatars[0].expressionWeights?.().aa ?? 0);
      }
      return { aa, keys: Object.keys(h.stage.avatars[0].expressionWeights?.() ?? {}) };
    });
    expect(weights.keys).toEqual(['aa', 'blink']);
    expect(weights.aa).toBeGreaterThan(0.3); // its mouth moves with P1's speech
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
        window.__s2m.renderAt(t);
        return (document.getElementById('stage') as HTMLCanvasElement).toDataURL();
      }, t);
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
    await waitText('#messages', /broken.vrm could not be read as a VRM avatar.*unchanged/);
    await page.setInputFiles('#vrm-1', {
      name: 'nohand.vrm',
      mimeType: 'model/gltf-binary',
      buffer: buildVrm('1.0', { drop: ['leftHand'] }),
    });
    await waitText('#messages', /nohand.vrm is missing humanoid bones every VRM must have: leftHand.*unchanged/);
    expect((await S()).avatars[1]).toBe('built-in');
    // survives a reload
    await page.evaluate(() => window.__s2m.flushSave());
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
      () => window.__s2m.state().audio === 'sample conversation.ogg' && window.__s2m.state().motionFrames > 0,
      null,
      { timeout: 120_000 },
    );
    const dir = join(process.cwd(), 'public', 'samples');
    await page.setInputFiles(
      '#per-person',
      ['P1.ogg', 'P2.ogg', 'P3.ogg'].map((f) => join(dir, f)),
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
    // each mouth follows its own recording: P3 marked over one of P1's turns keeps a closed mouth (its own track
    // is silent there), where the mix would open it; P1's opens
    expect((await S()).voices).toBe('own');
    const turn = truth.find((s) => s.who === 0 && s.end - s.start > 1.5)!;
    const { duration } = await S();
    await dragOnLane(page, 2, (turn.start + 0.2) / duration, (turn.end - 0.2) / duration);
    await page.click('#generate');
    await page.waitForFunction(
      () => !window.__s2m.state().busy && document.querySelector('#generate')?.textContent?.includes('up to date'),
      null,
      { timeout: 120_000 },
    );
    const widest = (p: number) =>
      page.evaluate(
        ([p, a, b]) => {
          let m = 0;
          for (let t = a; t < b; t += 1 / 30) m = Math.max(m, window.__s2m.faceAt(p, t)[0]);
          return m;
        },
        [p, turn.start + 0.3, turn.end - 0.3] as const,
      );
    expect(await widest(0)).toBeGreaterThan(0.5);
    expect(await widest(2)).toBeLessThan(0.15);
  });

  it('when storage is full, autosave says so and the work goes on; bad project files are refused', async () => {
    const page = app.page;
    await page.evaluate(() => {
      const put = IDBObjectStore.prototype.put;
      window.__realPut = put;
      IDBObjectStore.prototype.put = () => {
        throw new DOMException('The quota has been exceeded.', 'QuotaExceededError');
      };
    });
    await page.waitForFunction(() => !window.__s2m.state().busy); // the sample's generation has ended
    const n = (await S()).segments.length;
    await dragOnLane(page, 1, 0.9, 0.97);
    await waitText('#messages', /storage for this site is full.*Export ▸ Project/);
    expect((await S()).segments).toHaveLength(n + 1);
    expect(await page.textContent('#save-state')).toBe('not saved');
    await page.evaluate(() => (IDBObjectStore.prototype.put = window.__realPut!));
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
    await dragOnLane(page, 1, 0.9, 0.95); // the user's own marking: now there is work to lose
    const before = await S();
    expect(before.segments.length).toBe(5);
    app.acceptDialogs = false;
    const n = app.dialogs.length;
    await page.setInputFiles('#file', {
      name: 'other.wav',
      mimeType: 'audio/wav',
      buffer: wavBytes([speechLike(3, 16000, 2)], 16000),
    });
    // the file is checked first (decoded, features extracted), then the user is asked
    await expect.poll(() => app.dialogs.length, { timeout: 30_000 }).toBe(n + 1);
    await waitText('#status', /other.wav was not opened; your project is unchanged/);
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
    await page.waitForFunction(() => /^recording /.test(window.__s2m.state().audio ?? ''), null, {
      timeout: 30_000,
    });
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
});
