/**
 * Nothing the user made is lost when what is saved or running cannot be used:
 * saved work that no longer opens is kept (autosave paused) until the user
 * agrees to replace it; a generation under way does not land in the next
 * recording; the overlap warning survives a Generate; a repeat visit shows the saved motion from the cache, with the
 * speech features kept beside its audio when they still fit it.
 */
import { readFileSync } from 'node:fs';
import type { Page } from 'playwright-core';
import { describe, expect, it } from 'vitest';
import { app, useFreshApp, waitText } from './app-helpers';
import { dragOnLane, speechLike, waitReady, wavBytes } from './harness';

useFreshApp();

const state = (page: Page = app.page) => page.evaluate(() => window.__s2m.state());

/**
 * Change one part of the autosave as another build might have left it: `how` is a function body run in the page on
 * the stored value `v` (and `arg`), returning the value to store.
 */
async function editSaved(page: Page, key: string, how: string, arg: unknown = null): Promise<void> {
  await page.evaluate(
    async ([key, body, arg]) => {
      const db = await new Promise<IDBDatabase>((resolve, reject) => {
        const q = indexedDB.open('s2m-net-web', 1);
        q.onsuccess = () => resolve(q.result);
        q.onerror = () => reject(q.error);
      });
      await new Promise<void>((resolve, reject) => {
        const s = db.transaction('autosave', 'readwrite').objectStore('autosave');
        const get = s.get(key as string);
        get.onsuccess = () => {
          const put = s.put(new Function('v', 'arg', body as string)(get.result, arg), key as string);
          put.onsuccess = () => resolve();
          put.onerror = () => reject(put.error);
        };
        get.onerror = () => reject(get.error);
      });
      db.close();
    },
    [key, how, arg] as const,
  );
}

/** Replace the autosaved recording with `bytes` (as an older build might have saved it), keeping the marking. */
const corruptSavedAudio = (page: Page, bytes: number[]) =>
  editSaved(page, 'audio', "return { name: 'cut.wav', type: 'audio/wav', bytes: Uint8Array.from(arg).buffer }", bytes);

/** Change the features kept with the autosaved audio (`how` edits `f` in the page). */
const editSavedFeatures = (page: Page, how: string) => editSaved(page, 'features', `const f = v; ${how}; return f;`);

const marks = (page: Page) => page.evaluate(() => performance.getEntriesByType('mark').map((m) => m.name));

describe('keeping the user’s work (headless Chromium)', () => {
  it('saved work that no longer opens is kept: autosave pauses, and replacing it asks first', async () => {
    const page = app.page;
    await dragOnLane(page, 1, 0.9, 0.95); // the user's marking, autosaved
    await page.evaluate(() => window.__s2m.flushSave());
    const marked = (await state()).segments;
    await corruptSavedAudio(page, [...wavBytes([speechLike(5, 16000, 2)], 16000).subarray(0, 1000)]);
    await page.reload();
    await waitReady(page);
    await waitText('#messages', /saved in this browser could not be opened .*cut off.*It is kept/);
    expect(await page.textContent('#save-state')).toBe('autosave paused');
    // the page goes on (the sample), and what the user does now is not saved over the kept work
    await page.click('[data-cam="close1"]');
    await dragOnLane(page, 0, 0.05, 0.1);
    await page.evaluate(() => window.__s2m.flushSave());
    await page.reload();
    await waitReady(page);
    await waitText('#messages', /could not be opened/); // still there: nothing overwrote it
    // opening a recording asks about the kept work; declining keeps it
    app.acceptDialogs = false;
    const n = app.dialogs.length;
    const file = { name: 'new.wav', mimeType: 'audio/wav', buffer: wavBytes([speechLike(4, 16000, 3)], 16000) };
    await page.setInputFiles('#file', file);
    await expect.poll(() => app.dialogs.length, { timeout: 30_000 }).toBe(n + 1);
    expect(app.dialogs.at(-1)).toMatch(/replaces the work saved in this browser, which could not be opened/);
    expect((await state()).audio).toBe('sample conversation.ogg');
    // agreeing replaces it, and autosave resumes with every part
    app.acceptDialogs = true;
    await page.setInputFiles('#file', file);
    await page.waitForFunction(() => window.__s2m.state().audio === 'new.wav');
    await page.evaluate(() => window.__s2m.flushSave());
    await page.reload();
    await waitReady(page);
    expect((await state()).audio).toBe('new.wav');
    expect(await page.textContent('#messages')).not.toMatch(/could not be opened/);
    expect(marked.length).toBeGreaterThan(0);
  });

  it('a generation under way does not land in the recording opened meanwhile', async () => {
    const page = app.page;
    const long = { name: 'long.wav', mimeType: 'audio/wav', buffer: wavBytes([speechLike(900, 16000, 5)], 16000) };
    await page.setInputFiles('#file', long);
    await page.waitForFunction(() => window.__s2m.state().audio === 'long.wav', null, { timeout: 120_000 });
    await dragOnLane(page, 0, 0.05, 0.9);
    // 15 minutes are 300 windows (seconds of work); the 4 s file is checked and opened while they run
    const short = { name: 'short.wav', mimeType: 'audio/wav', buffer: wavBytes([speechLike(4, 16000, 6)], 16000) };
    await Promise.all([page.click('#generate'), page.setInputFiles('#file', short)]);
    await page.waitForFunction(() => window.__s2m.state().audio === 'short.wav', null, { timeout: 60_000 });
    await page.waitForFunction(() => !window.__s2m.state().busy, null, { timeout: 60_000 });
    await page.waitForTimeout(500);
    const s = await state();
    expect(s.motionFrames).toBe(0);
    expect(await page.textContent('#generate')).toBe('Generate motion');
  });

  it('a repeat visit shows the saved motion without generating it again, its files from the browser cache', async () => {
    const page = app.page;
    await page.evaluate(() => window.__s2m.flushSave());
    // what came over the network on the reload: the Workers' fetches (the model, ORT's WASM) are seen here too
    const bodies = new Map<string, number>();
    const seen = (r: import('playwright-core').Response) =>
      void r
        .request()
        .sizes()
        .then((z) => bodies.set(r.url().split('/').pop()!, z.responseBodySize))
        .catch(() => {});
    page.on('response', seen);
    await page.reload();
    await waitReady(page);
    await page.waitForTimeout(300);
    page.off('response', seen);
    const visit = await page.evaluate(() => ({
      marks: performance.getEntriesByType('mark').map((m) => m.name),
      resources: (performance.getEntriesByType('resource') as PerformanceResourceTiming[]).map((r) => ({
        name: r.name.split('/').pop()!,
        transfer: r.transferSize,
      })),
    }));
    expect(visit.marks).toContain('s2m:restored');
    expect(visit.marks).not.toContain('s2m:first-motion'); // the saved motion is shown, nothing is generated
    expect((await state()).motionFrames).toBeGreaterThan(0);
    // the model and the WASM (revalidated: a 304, no body), and the content-hashed code (not even asked for)
    const model = JSON.parse(readFileSync('public/models/manifest.json', 'utf8')).default as string;
    for (const name of [`${model}.onnx`, 'ort-wasm-simd-threaded.wasm']) {
      expect(bodies.has(name), name).toBe(true);
      expect(bodies.get(name)!, name).toBeLessThanOrEqual(0);
    }
    const code = visit.resources.filter((r) => /^[\w.-]+-[\w-]{8}\.js$/.test(r.name));
    expect(code.length).toBeGreaterThan(3);
    for (const r of code) expect(r.transfer, r.name).toBe(0);
  });

  it('a repeat visit takes the speech features kept with the audio, and extracts them again when they do not fit', async () => {
    const page = app.page;
    await page.evaluate(() => window.__s2m.flushSave());
    const digest = await page.evaluate(() => window.__s2m.featureDigest());
    expect(digest).not.toBe(0);
    await page.reload();
    await waitReady(page);
    expect(await marks(page)).toContain('s2m:features-kept');
    expect(await marks(page)).not.toContain('s2m:features');
    expect(await page.evaluate(() => window.__s2m.featureDigest())).toBe(digest);
    // kept by another feature contract, for other audio (frame count), at another level, or damaged: extracted
    for (const how of [
      "f.fingerprint = 'older'",
      'f.frames += 1',
      'f.gainDb += 0.5',
      'f.data[7] = NaN',
      "f.data = 'not features'",
    ]) {
      await editSavedFeatures(page, how);
      await page.reload();
      await waitReady(page);
      expect(await marks(page), how).toContain('s2m:features');
      expect(await page.evaluate(() => window.__s2m.featureDigest()), how).toBe(digest);
      expect((await state()).motionFrames, how).toBeGreaterThan(0); // the saved work is restored all the same
      await page.waitForFunction(() => window.__s2m.state().saved?.startsWith('saved')); // and its features kept again
      await page.reload();
      await waitReady(page);
      expect(await marks(page), how).toContain('s2m:features-kept');
    }
    // storage too full for the features (only for them): the work is saved without them, and extracted next time
    await page.addInitScript(() => {
      if (sessionStorage.getItem('no-room-for-features') !== '1') return;
      const put = IDBObjectStore.prototype.put;
      IDBObjectStore.prototype.put = function (this: IDBObjectStore, value: unknown, key?: IDBValidKey) {
        if (key === 'features' && value !== null)
          throw new DOMException('The quota has been exceeded.', 'QuotaExceededError');
        return put.call(this, value, key);
      };
    });
    await page.evaluate(() => sessionStorage.setItem('no-room-for-features', '1'));
    await editSavedFeatures(page, "f.fingerprint = 'older'");
    await page.reload();
    await waitReady(page);
    await page.waitForFunction(() => window.__s2m.state().saved?.startsWith('saved'));
    expect(await page.textContent('#messages')).not.toMatch(/Autosave failed|storage for this site is full/);
    await page.evaluate(() => sessionStorage.removeItem('no-room-for-features'));
    await page.reload();
    await waitReady(page);
    expect(await marks(page)).toContain('s2m:features'); // none were kept
    expect(await page.evaluate(() => window.__s2m.featureDigest())).toBe(digest);
  });

  it('the overlap warning stays after Generate', async () => {
    const page = app.page;
    await dragOnLane(page, 2, 0.1, 0.2); // P3 inside P2's first turn
    await waitText('#messages', /marked for two people at once/);
    await page.click('#generate');
    await waitText('#status', /Motion ready/);
    expect(await page.textContent('#messages')).toMatch(/marked for two people at once/);
  });
  it('a recording opened while the sample still loads stays open: the sample does not replace it', async () => {
    const page = app.page;
    let release = () => {};
    const held = new Promise<void>((r) => {
      release = r;
    });
    const sample = '**/samples/conversation.ogg';
    await page.route(sample, async (route) => {
      await held;
      await route.continue();
    });
    try {
      // a first visit whose sample arrives late (a slow network or a busy machine)
      await page.goto(`${app.url}models/manifest.json`);
      await page.evaluate(async () => {
        for (const d of await indexedDB.databases())
          if (d.name)
            await new Promise((resolve) => {
              const q = indexedDB.deleteDatabase(d.name as string);
              q.onsuccess = q.onerror = resolve;
            });
      });
      await page.goto(app.url);
      await page.waitForFunction(() => !!window.__s2m);
      const mine = { name: 'mine.wav', mimeType: 'audio/wav', buffer: wavBytes([speechLike(4, 16000, 7)], 16000) };
      await page.setInputFiles('#file', mine);
      await page.waitForFunction(() => window.__s2m.state().audio === 'mine.wav', null, { timeout: 60_000 });
      release();
      await waitReady(page); // the sample's loading has run to its end
      expect((await state()).audio).toBe('mine.wav');
      await page.evaluate(() => window.__s2m.flushSave());
      await page.reload();
      await waitReady(page);
      expect((await state()).audio).toBe('mine.wav');
    } finally {
      release();
      await page.unroute(sample);
    }
  });
});
