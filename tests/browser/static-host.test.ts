/**
 * dist/ from any static host: served by a plain file server that sends no COOP/COEP headers, the app still loads
 * the bundled model, generates the sample conversation on one inference Worker per core, and says what isolation
 * would change (the audio shared with the Workers instead of copied).
 */
import { join } from 'node:path';
import type { Browser } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { launchChromium } from './harness';
import { type StaticServer, serveStatic } from './static-server';

let server: StaticServer;
let browser: Browser;
let url = '';

beforeAll(async () => {
  server = await serveStatic(join(process.cwd(), 'dist'));
  url = server.url;
  browser = await launchChromium();
});

afterAll(async () => {
  await browser?.close();
  server?.close();
});

describe('dist/ on a plain static host (no COOP/COEP headers)', () => {
  it('generates the sample on every core all the same and says what isolation would change', async () => {
    const page = await browser.newPage();
    const errors: string[] = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(url);
    await page.waitForFunction(() => (window.__s2m?.state().motionFrames ?? 0) > 0, null, { timeout: 120_000 });
    const s = await page.evaluate(() => window.__s2m.state());
    expect(s.isolated).toBe(false);
    // one inference Worker per core (up to 2), each on one thread: no shared memory needed
    expect(s.threads).toBe(Math.min(2, await page.evaluate(() => navigator.hardwareConcurrency)));
    await expect(page.textContent('#model-plain')).resolves.toMatch(
      /not cross-origin isolated .* its own copy of the audio/,
    );
    expect(await page.isVisible('#model-plain')).toBe(true);
    expect(errors).toEqual([]);
    await page.close();
  }, 150_000);
});
