/**
 * dist/ from any static host: served by a plain file server that sends no COOP/COEP headers, the app still loads
 * the bundled model, generates the sample conversation on one thread, and says why it is on one thread.
 */
import { readFile } from 'node:fs/promises';
import { createServer, type Server } from 'node:http';
import type { AddressInfo } from 'node:net';
import { extname, join, normalize } from 'node:path';
import type { Browser } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { launchChromium } from './harness';

const TYPES: Record<string, string> = {
  '.html': 'text/html',
  '.js': 'text/javascript',
  '.mjs': 'text/javascript',
  '.css': 'text/css',
  '.json': 'application/json',
  '.wasm': 'application/wasm',
  '.onnx': 'application/octet-stream',
  '.ogg': 'audio/ogg',
  '.txt': 'text/plain',
  '.csv': 'text/csv',
  '.png': 'image/png',
  '.svg': 'image/svg+xml',
};

let server: Server;
let browser: Browser;
let url = '';

beforeAll(async () => {
  const root = join(process.cwd(), 'dist');
  server = createServer(async (req, res) => {
    const path = normalize(decodeURIComponent((req.url ?? '/').split('?')[0])).replace(/^(\.\.[/\\])+/, '');
    const file = join(root, path.endsWith('/') ? `${path}index.html` : path);
    try {
      const body = await readFile(file);
      res.writeHead(200, { 'Content-Type': TYPES[extname(file)] ?? 'application/octet-stream' });
      res.end(body);
    } catch {
      res.writeHead(404).end();
    }
  });
  await new Promise<void>((r) => server.listen(0, '127.0.0.1', r));
  url = `http://127.0.0.1:${(server.address() as AddressInfo).port}/`;
  browser = await launchChromium();
});

afterAll(async () => {
  await browser?.close();
  server?.close();
});

describe('dist/ on a plain static host (no COOP/COEP headers)', () => {
  it('generates the sample on one thread and says why', async () => {
    const page = await browser.newPage();
    const errors: string[] = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(url);
    await page.waitForFunction(() => (window.__s2m?.state().motionFrames ?? 0) > 0, null, { timeout: 120_000 });
    const s = await page.evaluate(() => window.__s2m.state());
    expect(s.isolated).toBe(false);
    expect(s.threads).toBe(1);
    await expect(page.textContent('#model-plain')).resolves.toMatch(/not cross-origin isolated .* one thread/);
    expect(await page.isVisible('#model-plain')).toBe(true);
    expect(errors).toEqual([]);
    await page.close();
  }, 150_000);
});
