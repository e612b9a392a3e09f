/**
 * The page's promises to a user who is not a developer: nothing covers the
 * timeline, no jargon outside "details", the avatars rest when there is no
 * motion, every export says what it wrote, every control is reachable and
 * leavable by keyboard. Screenshots go to test-output/browser/page-*.png.
 */
import { join } from 'node:path';
import type { Page } from 'playwright-core';
import { describe, expect, it } from 'vitest';
import { app, useFreshApp } from './app-helpers';
import { OUT, speechLike, timelinePoint, wavBytes } from './harness';

useFreshApp();

const state = (page: Page = app.page) => page.evaluate(() => window.__s2m.state());
const waitText = (sel: string, re: RegExp, page: Page = app.page, timeout = 60_000) =>
  page.waitForFunction(
    ([s, src]) => new RegExp(src).test(document.querySelector(s)?.textContent ?? ''),
    [sel, re.source] as const,
    { timeout },
  );
const rect = (page: Page, sel: string) =>
  page.evaluate((s) => {
    const r = document.querySelector(s)!.getBoundingClientRect();
    return { top: r.top, bottom: r.bottom, left: r.left, right: r.right };
  }, sel);

describe('the page (headless Chromium)', () => {
  it('after opening a new file, Play before Generate leaves the avatars at rest and says there is no motion yet', async () => {
    const page = app.page;
    expect((await state()).motionFrames).toBeGreaterThan(0); // the sample's motion is on the stage
    await page.setInputFiles('#file', {
      name: 'new.wav',
      mimeType: 'audio/wav',
      buffer: wavBytes([speechLike(6, 16000, 4)], 16000),
    });
    await page.waitForFunction(() => window.__s2m.state().audio === 'new.wav');
    await page.click('#play');
    await waitText('#status', /No motion yet/);
    await page.click('#play');
    const rest = await page.evaluate(() => {
      window.__s2m.renderAt(1);
      return [0, 1, 2].flatMap((p) => window.__s2m.boneRotations(p).map(([, q]) => q));
    });
    for (const q of rest) if (q) expect(Math.abs(q[3])).toBeCloseTo(1, 6); // identity: the rest pose
    expect(await page.textContent('#generate')).toBe('Generate motion');
  });

  it('after generating, the status speaks plainly (numbers behind "details") and Generate says the motion is up to date', async () => {
    const page = app.page;
    expect(await page.textContent('#generate')).toMatch(/up to date/);
    await page.click('#generate');
    await waitText('#status', /Motion ready/);
    const status = (await page.textContent('#status'))!;
    expect(status).not.toMatch(/\d+ ms|frames|windows|python/);
    expect(await page.textContent('#status-details')).toMatch(/windows.* ms/);
    // what is rendered (closed disclosures are not) has no commands, module names or timings
    // biome-ignore lint/performance/useDomNodeTextContent: the rendered text (closed disclosures left out) is the point
    expect(await page.evaluate(() => document.body.innerText)).not.toMatch(/python|s2m\.|\d+ ms\b|\bwindows?\b/);
    // what trained the model and how it scores is said plainly, without opening anything
    expect(await page.locator('#model-plain').isVisible()).toBe(true);
    expect(await page.textContent('#model-plain')).toMatch(
      /^The model was trained on the project's synthetic .*arms move/,
    );
    expect(await page.locator('#model-about').isVisible()).toBe(false); // inside the closed "About the model"
    await page.click('#about-model summary');
    expect(await page.locator('#model-about').isVisible()).toBe(true);
  });

  for (const [w, h] of [
    [800, 600],
    [1280, 720],
  ])
    it(`at ${w}×${h} neither the status bar nor a long error covers the lanes or the hint`, async () => {
      const page = await app.fresh({ width: w, height: h });
      const garbage = Buffer.from(Array.from({ length: 3000 }, (_, i) => (i * 37) % 256));
      await page.setInputFiles('#labels', { name: 'binary.txt', mimeType: 'text/plain', buffer: garbage });
      await waitText('#messages', /binary.txt/);
      const text = (await page.textContent('#messages'))!;
      expect(text.length).toBeLessThan(450); // a short, printable excerpt at most
      expect([...text].filter((c) => c < ' ' || c === '\ufffd')).toEqual([]); // printable only
      await page.locator('#timeline').scrollIntoViewIfNeeded();
      for (let lane = 0; lane < 3; lane++) await timelinePoint(page, lane, 0.5); // throws if anything covers a lane
      const hint = await rect(page, 'section:has(> #timeline) .hint');
      const status = await rect(page, '.status');
      expect(status.bottom <= hint.top || status.top >= hint.bottom).toBe(true);
      await page.screenshot({ path: join(OUT, `page-${w}x${h}.png`), fullPage: true });
    });

  it('every export says what it wrote', async () => {
    const page = app.page;
    for (const [kind, re] of [
      ['csv', /Exported .*-motion.csv: \d+ frames/],
      ['json', /Exported .*-motion.json/],
      ['labels', /Exported .*-labels.txt: 4 segments/],
      ['labels-csv', /Exported .*-labels.csv: 4 segments/],
      ['project', /Exported .*\.s2m/],
      ['png', /Exported .*\.png/],
    ] as const) {
      const download = page.waitForEvent('download');
      await page.click('#export-menu summary');
      await page.click(`[data-export="${kind}"]`);
      await download;
      await waitText('#messages', re);
    }
  });

  it('Tab reaches every control in order, and focus leaves the page’s last control (no trap)', async () => {
    const page = app.page;
    await page.evaluate(() => (document.activeElement as HTMLElement | null)?.blur());
    const seen: string[] = [];
    for (let i = 0; i < 80; i++) {
      await page.keyboard.press('Tab');
      const id = await page.evaluate(() => {
        const a = document.activeElement as HTMLElement | null;
        return a && a !== document.body
          ? a.id || a.dataset.cam || a.textContent?.trim().slice(0, 20) || a.tagName
          : null;
      });
      if (id === null || seen.includes(id)) break;
      seen.push(id);
    }
    for (const id of ['file', 'record', 'per-person', 'labels', 'project', 'sample', 'new', 'play', 'speed', 'snap'])
      expect(seen).toContain(id);
    expect(seen).toContain('timeline');
    // in the timeline, Tab and Shift+Tab may step through segments, but focus leaves it within a few presses
    for (const key of ['Tab', 'Shift+Tab']) {
      await page.focus('#timeline');
      let presses = 0;
      while (presses < 10 && (await page.evaluate(() => document.activeElement?.id === 'timeline'))) {
        await page.keyboard.press(key);
        presses++;
      }
      expect(await page.evaluate(() => document.activeElement?.id)).not.toBe('timeline');
      expect(presses).toBeLessThanOrEqual((await state()).segments.length + 1);
    }
  });

  it('S toggles snapping and the Snap checkbox with it', async () => {
    const page = app.page;
    expect(await page.isChecked('#snap')).toBe(true);
    await page.focus('#timeline');
    await page.keyboard.press('s');
    expect(await page.isChecked('#snap')).toBe(false);
    expect((await state()).snapping).toBe(false);
    await page.click('#snap');
    expect((await state()).snapping).toBe(true);
  });
});
